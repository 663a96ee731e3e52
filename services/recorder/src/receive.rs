//! The receiving side: one subscriber per recorded topic, each sample's bytes copied into
//! the spool with its receipt time (never encoded or written here: that is the writer
//! thread's, at `SCHED_IDLE`).

use std::cell::Cell;

use edm_bus::{Bus, BusError, Message};
use edm_ipc::{PolledSubscriber, StreamReceiveError};
use edm_msgs::{
    DisturbanceReport, Event, Health, JointCommand, SaturationWarning, SimState, Topic,
    WheelCommand, WheelTelemetry,
};
use edm_recording::codec::bytes_of;
use edm_recording::gaps::GapCounter;

use crate::spool::{Offer, SpoolSender};

/// A payload the recorder knows: its stamp and, where it has one, its sequence number.
pub trait Recorded: Message {
    /// A queued topic, recorded without loss (joint commands, warnings, events); the rest
    /// are latest-value topics, whose misses are counted.
    const QUEUED: bool = false;
    /// The message's `CLOCK_MONOTONIC` stamp (ns).
    fn stamp_ns(&self) -> u64;
    /// A number that grows by one per sample, for counting missed samples.
    fn sequence(&self) -> Option<u64> {
        None
    }
}

impl Recorded for JointCommand {
    const QUEUED: bool = true;
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
    fn sequence(&self) -> Option<u64> {
        Some(self.sequence)
    }
}
impl Recorded for DisturbanceReport {
    fn stamp_ns(&self) -> u64 {
        self.compute_stamp_ns
    }
    /// One report per accepted command: gaps are missed reports when every command is
    /// computed (on-command mode, lockstep), or commands the service skipped or rejected.
    fn sequence(&self) -> Option<u64> {
        Some(self.command_sequence)
    }
}
impl Recorded for WheelCommand {
    fn stamp_ns(&self) -> u64 {
        self.compute_stamp_ns
    }
    /// One wheel command per service cycle, numbered by the cycle.
    fn sequence(&self) -> Option<u64> {
        Some(self.cycle)
    }
}
impl Recorded for SaturationWarning {
    const QUEUED: bool = true;
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
}
impl Recorded for Event {
    const QUEUED: bool = true;
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
}
impl Recorded for Health {
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
}
impl Recorded for SimState {
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
    fn sequence(&self) -> Option<u64> {
        Some(self.step)
    }
}
impl Recorded for WheelTelemetry {
    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }
}

/// Counts of one topic.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TopicCounts {
    pub received: u64,
    /// Samples the spool had no room for (the writer fell behind): latest-value samples
    /// beyond half the spool, queued ones (a loss) at its bound.
    pub dropped: u64,
    /// From the samples' sequence numbers, where they carry one.
    pub gaps: Option<GapCounter>,
}

/// The subscriber of one topic and its counts.
#[derive(Debug)]
pub struct Port<T: Recorded> {
    pub subscriber: PolledSubscriber<T>,
    /// A cell, so the ports are taken from through shared references.
    pub counts: Cell<TopicCounts>,
}

impl<T: Recorded> Port<T> {
    fn open(bus: &Bus<'_>) -> Result<Port<T>, BusError> {
        Ok(Port {
            subscriber: bus.deep_subscriber::<T>()?,
            counts: Cell::new(TopicCounts::default()),
        })
    }

    /// Takes every queued sample into the spool.
    fn take(&self, clock: &Clock, spool: &mut SpoolSender) -> Result<usize, StreamReceiveError> {
        let mut counts = self.counts.get();
        let taken = self.subscriber.poll_all(|m| {
            let log_time_ns = clock.wall_now();
            counts.received += 1;
            if let Some(n) = m.sequence() {
                counts.gaps.get_or_insert_with(GapCounter::default).note(n);
            }
            let offer = spool.offer(
                T::TOPIC,
                T::QUEUED,
                log_time_ns,
                clock.wall_of(m.stamp_ns()),
                bytes_of(m),
            );
            match offer {
                Offer::Spooled => {}
                Offer::DroppedLatest => counts.dropped += 1,
                Offer::DroppedAtBound => {
                    if counts.dropped == 0 {
                        tracing::warn!(
                            "{}: the spool is at its bound ({} MiB in flight): queued samples \
                             are being lost (counted in the summary)",
                            T::TOPIC.suffix(),
                            spool.limits().max_bytes >> 20
                        );
                    }
                    counts.dropped += 1;
                }
                // The loop stops on the next tick; the writer's error is the run's.
                Offer::WriterGone => counts.dropped += 1,
            }
        });
        self.counts.set(counts);
        taken
    }
}

/// `CLOCK_MONOTONIC` to wall clock, with the offset measured once at the start (so both
/// times of a message are on one time base and log times never go back).
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    offset_ns: i128,
}

impl Clock {
    /// Measures `CLOCK_REALTIME − CLOCK_MONOTONIC` now.
    pub fn measure() -> Clock {
        let mono = edm_os::now_ns();
        let wall = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as i128)
            .unwrap_or(0);
        Clock {
            offset_ns: wall - i128::from(mono),
        }
    }
    pub fn offset_ns(&self) -> i128 {
        self.offset_ns
    }
    /// The wall-clock time of monotonic stamp `stamp_ns` (0 for a stamp before the epoch).
    pub fn wall_of(&self, stamp_ns: u64) -> u64 {
        u64::try_from(i128::from(stamp_ns) + self.offset_ns).unwrap_or(0)
    }
    /// The wall-clock time now.
    pub fn wall_now(&self) -> u64 {
        self.wall_of(edm_os::now_ns())
    }
}

/// The subscribers of the recorded topics (`None`: not recorded).
#[derive(Debug, Default)]
pub struct Ports {
    pub joint_command: Option<Port<JointCommand>>,
    pub disturbance_report: Option<Port<DisturbanceReport>>,
    pub wheel_command: Option<Port<WheelCommand>>,
    pub saturation_warning: Option<Port<SaturationWarning>>,
    pub event: Option<Port<Event>>,
    pub health: Option<Port<Health>>,
    pub sim_state: Option<Port<SimState>>,
    pub wheel_telemetry: Option<Port<WheelTelemetry>>,
}

fn open_if<T: Recorded>(topics: &[Topic], bus: &Bus<'_>) -> Result<Option<Port<T>>, BusError> {
    if topics.contains(&T::TOPIC) {
        Port::open(bus).map(Some)
    } else {
        Ok(None)
    }
}

/// Calls `$f` with each open port (same code for every payload type).
macro_rules! each_port {
    ($ports:expr, |$p:ident| $body:expr) => {{
        if let Some($p) = &$ports.joint_command {
            $body
        }
        if let Some($p) = &$ports.disturbance_report {
            $body
        }
        if let Some($p) = &$ports.wheel_command {
            $body
        }
        if let Some($p) = &$ports.saturation_warning {
            $body
        }
        if let Some($p) = &$ports.event {
            $body
        }
        if let Some($p) = &$ports.health {
            $body
        }
        if let Some($p) = &$ports.sim_state {
            $body
        }
        if let Some($p) = &$ports.wheel_telemetry {
            $body
        }
    }};
}

impl Ports {
    /// Subscribers of `topics` on `bus` (the RPC services in it are ignored).
    pub fn open(topics: &[Topic], bus: &Bus<'_>) -> Result<Ports, BusError> {
        // The command subscriber last: a commander that waits for it (`edm demo --record`)
        // then knows every other topic is subscribed too.
        let disturbance_report = open_if(topics, bus)?;
        let wheel_command = open_if(topics, bus)?;
        let saturation_warning = open_if(topics, bus)?;
        let event = open_if(topics, bus)?;
        let health = open_if(topics, bus)?;
        let sim_state = open_if(topics, bus)?;
        let wheel_telemetry = open_if(topics, bus)?;
        Ok(Ports {
            joint_command: open_if(topics, bus)?,
            disturbance_report,
            wheel_command,
            saturation_warning,
            event,
            health,
            sim_state,
            wheel_telemetry,
        })
    }

    /// Takes everything queued on every topic; returns the samples taken.
    pub fn take_all(
        &self,
        clock: &Clock,
        spool: &mut SpoolSender,
    ) -> Result<usize, StreamReceiveError> {
        let mut n = 0;
        each_port!(self, |p| n += p.take(clock, spool)?);
        Ok(n)
    }

    /// (topic, counts) of every open port, in topic-table order.
    pub fn counts(&self) -> Vec<(Topic, TopicCounts)> {
        let mut out = Vec::new();
        each_port!(self, |p| out.push((topic_of(p), p.counts.get())));
        out
    }
}

fn topic_of<T: Recorded>(_: &Port<T>) -> Topic {
    T::TOPIC
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_map_to_the_wall_clock_by_one_offset() {
        let c = Clock { offset_ns: 1_000 };
        assert_eq!(c.wall_of(5), 1_005);
        let c = Clock { offset_ns: -10 };
        assert_eq!(c.wall_of(5), 0);
        let measured = Clock::measure();
        let wall = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        let mapped = measured.wall_now();
        assert!(mapped.abs_diff(wall) < 50_000_000, "{mapped} vs {wall}");
    }
}
