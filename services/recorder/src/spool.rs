//! The spool between receipt and the writer: received payloads, copied byte for byte into
//! preallocated slots (one size per topic: its payload's), handed to the writer thread over
//! a bounded `crossbeam` channel and given back to the receiver for reuse once written.
//!
//! The receiving thread does nothing but copy: no encoding, no compression, no file I/O,
//! and no allocation while slots are free. When the writer falls behind (it runs at
//! `SCHED_IDLE`, so on a busy machine it may wait for seconds) the spool grows, bounded:
//!
//! - at most [`SpoolLimits::max_bytes`] of payload in flight (sent, not yet written) and at
//!   most [`MAX_SAMPLES_IN_FLIGHT`] samples;
//! - latest-value samples are spooled only while less than half of `max_bytes` is in flight:
//!   beyond that they are dropped and counted, and the other half stays for the queued
//!   topics (joint commands, warnings, events);
//! - a queued sample is dropped only at the bound itself, and then counted, reported in the
//!   summary as lost and logged as a warning: never silently.
//!
//! One channel keeps the file in receipt order.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crossbeam::channel::{Receiver, Sender, TryRecvError, TrySendError, bounded};
use edm_msgs::Topic;

/// Samples the channel holds at most (its capacity: ≈ 87 s of the three 1 kHz streams).
pub const MAX_SAMPLES_IN_FLIGHT: usize = 1 << 18;
/// Default bound of the payload bytes in flight (MiB): ≈ 50 s of a 1 kHz pipeline's raw
/// payloads (≈ 10.5 MB/s, reports dominate).
pub const DEFAULT_MAX_MIB: usize = 512;
/// Slots made at the start for each recorded topic (≈ 1 s of a 1 kHz stream; the slots of
/// the 9 KiB reports take ≈ 9.5 MB).
pub const PREALLOCATED_SLOTS: usize = 1024;

/// The spool's bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpoolLimits {
    /// Payload bytes in flight at most (bytes).
    pub max_bytes: usize,
    /// Slots made at the start, per recorded topic.
    pub preallocated_slots: usize,
}

impl Default for SpoolLimits {
    fn default() -> Self {
        SpoolLimits {
            max_bytes: DEFAULT_MAX_MIB << 20,
            preallocated_slots: PREALLOCATED_SLOTS,
        }
    }
}

impl SpoolLimits {
    /// Latest-value samples are spooled only below this many bytes in flight.
    pub fn latest_value_bytes(&self) -> usize {
        self.max_bytes / 2
    }
}

/// One received sample in its slot.
#[derive(Debug)]
pub struct Slot {
    pub topic: Topic,
    /// Wall clock at receipt (ns since the Unix epoch).
    pub log_time_ns: u64,
    /// The message's own stamp mapped to the wall clock (ns since the Unix epoch).
    pub publish_time_ns: u64,
    bytes: Box<[u8]>,
}

impl Slot {
    /// The payload's bytes.
    pub fn payload(&self) -> &[u8] {
        &self.bytes
    }
}

/// What became of an offered sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offer {
    Spooled,
    /// A latest-value sample, dropped: half the spool was in flight.
    DroppedLatest,
    /// A queued sample, dropped: the spool was at its bound (a loss, reported).
    DroppedAtBound,
    /// Not recorded: the writer thread has ended (it failed; its error is the run's), so
    /// nothing offered from now on can be written.
    WriterGone,
}

/// Counters both threads update.
#[derive(Debug, Default)]
struct Shared {
    /// Payload bytes sent and not yet written.
    in_flight_bytes: AtomicUsize,
    /// Samples written.
    written: AtomicU64,
}

/// How full the spool is and was.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SpoolStats {
    /// Payload bytes in flight now.
    pub in_flight_bytes: usize,
    /// Samples in flight now.
    pub in_flight_samples: usize,
    /// The most payload bytes that were in flight at once.
    pub peak_bytes: usize,
    /// Slots made after the start (the spool grew).
    pub grown_slots: u64,
    /// Bytes of every slot made (preallocated and grown).
    pub allocated_bytes: usize,
}

/// The receiving side.
#[derive(Debug)]
pub struct SpoolSender {
    tx: Sender<Slot>,
    recycled: Receiver<(Topic, Box<[u8]>)>,
    shared: Arc<Shared>,
    limits: SpoolLimits,
    /// Free slots per topic (index in [`Topic::ALL`]).
    free: Vec<Vec<Box<[u8]>>>,
    peak_bytes: usize,
    grown_slots: u64,
    allocated_bytes: usize,
    /// The writer thread has ended (its receiver is gone).
    writer_gone: bool,
}

/// The writer's side: iterate it to take the samples in receipt order.
#[derive(Debug)]
pub struct SpoolReceiver {
    rx: Receiver<Slot>,
    recycle: Sender<(Topic, Box<[u8]>)>,
    shared: Arc<Shared>,
}

/// Watches the spool from a third thread (the drain's progress line).
#[derive(Debug, Clone)]
pub struct SpoolGauge {
    shared: Arc<Shared>,
}

impl SpoolGauge {
    /// Payload bytes in flight now.
    pub fn in_flight_bytes(&self) -> usize {
        self.shared.in_flight_bytes.load(Ordering::Relaxed)
    }
    /// Samples written so far.
    pub fn written(&self) -> u64 {
        self.shared.written.load(Ordering::Relaxed)
    }
}

fn topic_index(topic: Topic) -> usize {
    Topic::ALL.iter().position(|t| *t == topic).unwrap_or(0)
}

/// A spool for `topics`, each `(topic, payload size in bytes)`, with `limits.preallocated_slots`
/// slots made for each now.
pub fn spool(
    topics: &[(Topic, usize)],
    limits: SpoolLimits,
) -> (SpoolSender, SpoolReceiver, SpoolGauge) {
    let (tx, rx) = bounded(MAX_SAMPLES_IN_FLIGHT);
    let (recycle, recycled) = bounded(MAX_SAMPLES_IN_FLIGHT);
    let shared = Arc::new(Shared::default());
    let mut free: Vec<Vec<Box<[u8]>>> = (0..Topic::ALL.len()).map(|_| Vec::new()).collect();
    let mut allocated_bytes = 0;
    for &(topic, size) in topics {
        let stack = &mut free[topic_index(topic)];
        stack.reserve(limits.preallocated_slots);
        for _ in 0..limits.preallocated_slots {
            stack.push(vec![0u8; size].into_boxed_slice());
        }
        allocated_bytes += size * limits.preallocated_slots;
    }
    (
        SpoolSender {
            tx,
            recycled,
            shared: shared.clone(),
            limits,
            free,
            peak_bytes: 0,
            grown_slots: 0,
            allocated_bytes,
            writer_gone: false,
        },
        SpoolReceiver {
            rx,
            recycle,
            shared: shared.clone(),
        },
        SpoolGauge { shared },
    )
}

impl SpoolSender {
    /// True once the writer thread has ended (it returns only after the sender is dropped,
    /// or when writing failed): from then on nothing offered can be recorded, and the
    /// receiving should stop so the writer's error is reported at once, not as losses.
    /// Cheap (non-blocking reads of the recycle channel until it is empty); the recycled
    /// slots it finds are kept.
    pub fn writer_gone(&mut self) -> bool {
        while !self.writer_gone {
            match self.recycled.try_recv() {
                Ok((topic, bytes)) => self.free[topic_index(topic)].push(bytes),
                Err(TryRecvError::Disconnected) => self.writer_gone = true,
                Err(TryRecvError::Empty) => break,
            }
        }
        self.writer_gone
    }

    /// Copies `payload` of `topic` into a slot and hands it to the writer, or drops it as
    /// the bounds say (`queued`: a topic that must not lose a sample). Never blocks; allocates
    /// only when no slot of the topic is free (the spool grows, within its bound).
    pub fn offer(
        &mut self,
        topic: Topic,
        queued: bool,
        log_time_ns: u64,
        publish_time_ns: u64,
        payload: &[u8],
    ) -> Offer {
        let size = payload.len();
        let in_flight = self.shared.in_flight_bytes.load(Ordering::Acquire);
        let limit = if queued {
            self.limits.max_bytes
        } else {
            self.limits.latest_value_bytes()
        };
        let refused = if queued {
            Offer::DroppedAtBound
        } else {
            Offer::DroppedLatest
        };
        if in_flight + size > limit {
            return refused;
        }
        let bytes = self.slot(topic, size);
        let bytes = match bytes {
            Some(mut b) => {
                b.copy_from_slice(payload);
                b
            }
            None => payload.into(),
        };
        self.shared
            .in_flight_bytes
            .fetch_add(size, Ordering::AcqRel);
        let slot = Slot {
            topic,
            log_time_ns,
            publish_time_ns,
            bytes,
        };
        match self.tx.try_send(slot) {
            Ok(()) => {
                self.peak_bytes = self.peak_bytes.max(in_flight + size);
                Offer::Spooled
            }
            Err(e) => {
                let gone = matches!(e, TrySendError::Disconnected(_));
                let s = e.into_inner();
                self.shared
                    .in_flight_bytes
                    .fetch_sub(size, Ordering::AcqRel);
                self.free[topic_index(topic)].push(s.bytes);
                if gone {
                    self.writer_gone = true;
                    Offer::WriterGone
                } else {
                    refused
                }
            }
        }
    }

    /// A free slot for `topic` (its payload's size): a recycled one, or `None` when there
    /// is none (the caller makes one from the payload: the spool grows).
    fn slot(&mut self, topic: Topic, size: usize) -> Option<Box<[u8]>> {
        let i = topic_index(topic);
        if self.free[i].is_empty() {
            for (t, b) in self.recycled.try_iter() {
                self.free[topic_index(t)].push(b);
            }
        }
        match self.free[i].pop() {
            Some(b) if b.len() == size => Some(b),
            // A payload of another size than the topic's (never for a described type).
            _ => {
                self.grown_slots += 1;
                self.allocated_bytes += size;
                None
            }
        }
    }

    /// How full the spool is and was.
    pub fn stats(&self) -> SpoolStats {
        SpoolStats {
            in_flight_bytes: self.shared.in_flight_bytes.load(Ordering::Relaxed),
            in_flight_samples: self.tx.len(),
            peak_bytes: self.peak_bytes,
            grown_slots: self.grown_slots,
            allocated_bytes: self.allocated_bytes,
        }
    }

    /// The spool's bounds.
    pub fn limits(&self) -> SpoolLimits {
        self.limits
    }
}

impl SpoolReceiver {
    /// Calls `write` with each sample in receipt order until every sender is gone and the
    /// spool is empty (the drain), or `write` fails; each slot goes back for reuse.
    pub fn drain<E>(self, mut write: impl FnMut(&Slot) -> Result<(), E>) -> Result<(), E> {
        for slot in &self.rx {
            let r = write(&slot);
            self.shared
                .in_flight_bytes
                .fetch_sub(slot.bytes.len(), Ordering::AcqRel);
            self.shared.written.fetch_add(1, Ordering::Relaxed);
            // Full or gone: the slot is freed instead (the sender makes a new one).
            let _ = self.recycle.try_send((slot.topic, slot.bytes));
            r?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIZES: [(Topic, usize); 2] = [(Topic::JointCommand, 16), (Topic::WheelCommand, 24)];

    fn limits(max_bytes: usize) -> SpoolLimits {
        SpoolLimits {
            max_bytes,
            preallocated_slots: 2,
        }
    }

    #[test]
    fn payloads_arrive_in_order_byte_for_byte_and_slots_are_reused() {
        let (mut tx, rx, gauge) = spool(&SIZES, limits(1 << 20));
        let writer = std::thread::spawn(move || {
            let mut seen = Vec::new();
            rx.drain(|s| {
                seen.push((
                    s.topic,
                    s.log_time_ns,
                    s.publish_time_ns,
                    s.payload().to_vec(),
                ));
                Ok::<(), ()>(())
            })
            .map(|()| seen)
        });
        for k in 0..100u8 {
            let (topic, size) = SIZES[usize::from(k % 2)];
            let payload = vec![k; size];
            assert_eq!(
                tx.offer(topic, true, u64::from(k), 1000 + u64::from(k), &payload),
                Offer::Spooled
            );
        }
        let stats = tx.stats();
        drop(tx);
        let seen = writer.join().ok().and_then(Result::ok).unwrap_or_default();
        assert_eq!(seen.len(), 100);
        for (k, (topic, log, publish, payload)) in seen.into_iter().enumerate() {
            let (t, size) = SIZES[k % 2];
            assert_eq!((topic, log, publish), (t, k as u64, 1000 + k as u64));
            assert_eq!(payload, vec![k as u8; size]);
        }
        assert_eq!(gauge.written(), 100);
        assert_eq!(gauge.in_flight_bytes(), 0);
        assert!(stats.peak_bytes >= 16 && stats.peak_bytes <= 100 * 24);
    }

    #[test]
    fn a_writer_that_failed_is_seen_at_once_not_reported_as_losses_at_the_bound() {
        let (mut tx, rx, _) = spool(&SIZES, limits(1 << 20));
        let writer = std::thread::spawn(move || rx.drain(|_| Err("disk full")));
        assert_eq!(
            tx.offer(Topic::JointCommand, true, 0, 0, &[1; 16]),
            Offer::Spooled
        );
        assert_eq!(writer.join().ok(), Some(Err("disk full")));
        assert!(
            tx.writer_gone(),
            "the writer's end is seen without an offer"
        );
        assert_eq!(
            tx.offer(Topic::JointCommand, true, 0, 0, &[2; 16]),
            Offer::WriterGone
        );
        // A live writer is not gone.
        let (mut live, _rx, _) = spool(&SIZES, limits(1 << 20));
        assert!(!live.writer_gone());
    }

    #[test]
    fn latest_values_give_way_at_half_and_queued_samples_only_at_the_bound() {
        // No writer: everything stays in flight. 10 slots of 16 bytes = the bound.
        let (mut tx, rx, _) = spool(&SIZES, limits(160));
        let mut offers = Vec::new();
        for _ in 0..5 {
            offers.push(tx.offer(Topic::JointCommand, false, 0, 0, &[1; 16]));
        }
        // Half (80 bytes) in flight: a latest-value sample gives way, a queued one does not.
        offers.push(tx.offer(Topic::JointCommand, false, 0, 0, &[1; 16]));
        for _ in 0..5 {
            offers.push(tx.offer(Topic::JointCommand, true, 0, 0, &[2; 16]));
        }
        offers.push(tx.offer(Topic::JointCommand, true, 0, 0, &[3; 16]));
        assert_eq!(offers[..5], [Offer::Spooled; 5]);
        assert_eq!(offers[5], Offer::DroppedLatest);
        assert_eq!(offers[6..11], [Offer::Spooled; 5]);
        assert_eq!(offers[11], Offer::DroppedAtBound);
        let stats = tx.stats();
        assert_eq!(stats.in_flight_bytes, 160);
        assert_eq!(stats.in_flight_samples, 10);
        assert_eq!(stats.peak_bytes, 160);
        // Two preallocated slots; eight made as it grew.
        assert_eq!(stats.grown_slots, 8);
        drop(tx);
        let mut n = 0;
        let _ = rx.drain(|_| {
            n += 1;
            Ok::<(), ()>(())
        });
        assert_eq!(n, 10, "the drain writes every spooled sample");
    }

    #[test]
    fn a_failing_write_stops_the_drain_with_its_error() {
        let (mut tx, rx, _) = spool(&SIZES, limits(1 << 20));
        for _ in 0..3 {
            tx.offer(Topic::WheelCommand, true, 0, 0, &[0; 24]);
        }
        drop(tx);
        let mut n = 0;
        let r = rx.drain(|_| {
            n += 1;
            if n == 2 { Err("disk full") } else { Ok(()) }
        });
        assert_eq!((r, n), (Err("disk full"), 2));
    }
}
