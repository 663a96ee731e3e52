//! Building outgoing [`Event`]s: a fixed-capacity queue with a rate limit per kind (code and
//! detail), so a flood of bad commands becomes one event per interval carrying the count.
//! Shared by every process that publishes events; pushing never allocates.

use crate::codes::{EventCode, Severity, Source};
use crate::messages::Event;

/// Events buffered between two publishes.
pub const EVENT_CAPACITY: usize = 32;
/// Details with a rate limit of their own; larger details share the last slot.
const DETAILS: usize = 8;
const KINDS: usize = 16 * DETAILS;

/// What happened, before it is stamped and queued.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occurrence {
    pub code: EventCode,
    pub severity: Severity,
    /// A sub-code, e.g. the rejection reason or the wheel.
    pub detail: u8,
    /// The command sequence concerned (0: none).
    pub sequence: u64,
    /// A number that goes with the code (rate-limited events: the occurrences it stands for).
    pub value: f64,
}

impl Occurrence {
    pub fn new(code: EventCode, severity: Severity) -> Occurrence {
        Occurrence {
            code,
            severity,
            detail: 0,
            sequence: 0,
            value: 0.0,
        }
    }
    pub fn detail(self, detail: u8) -> Occurrence {
        Occurrence { detail, ..self }
    }
    pub fn sequence(self, sequence: u64) -> Occurrence {
        Occurrence { sequence, ..self }
    }
    pub fn value(self, value: f64) -> Occurrence {
        Occurrence { value, ..self }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct KindState {
    last_emitted_ns: Option<u64>,
    suppressed: u64,
}

/// A bounded queue of events; when full, further events are dropped and counted.
#[derive(Debug, Clone)]
pub struct EventQueue {
    queue: [Event; EVENT_CAPACITY],
    len: usize,
    kinds: [KindState; KINDS],
    min_interval_ns: u64,
    dropped: u64,
    source: Source,
}

impl EventQueue {
    /// A queue for `source`'s events whose rate-limited kinds go out at most once per
    /// `min_interval_ns`.
    pub fn new(source: Source, min_interval_ns: u64) -> EventQueue {
        EventQueue {
            source,
            queue: [Event::ZERO; EVENT_CAPACITY],
            len: 0,
            kinds: [KindState::default(); KINDS],
            min_interval_ns,
            dropped: 0,
        }
    }

    /// Queues an event.
    pub fn push(&mut self, now_ns: u64, o: Occurrence) {
        self.enqueue(now_ns, o, false);
    }

    /// Queues an event unless one of the same kind (code and detail) went out less than the
    /// minimum interval ago; then it is counted, and the count rides on the next one of that
    /// kind: its `value` is the number of occurrences it stands for.
    pub fn push_rate_limited(&mut self, now_ns: u64, o: Occurrence) {
        self.enqueue(now_ns, o, true);
    }

    fn enqueue(&mut self, now_ns: u64, o: Occurrence, rate_limited: bool) {
        let detail = usize::from(o.detail).min(DETAILS - 1);
        let k = (usize::from(o.code.code()) * DETAILS + detail) % KINDS;
        let state = &mut self.kinds[k];
        if rate_limited
            && let Some(last) = state.last_emitted_ns
            && now_ns.saturating_sub(last) < self.min_interval_ns
        {
            state.suppressed += 1;
            return;
        }
        let value = if rate_limited {
            (state.suppressed + 1) as f64
        } else {
            o.value
        };
        state.suppressed = 0;
        state.last_emitted_ns = Some(now_ns);
        if self.len == EVENT_CAPACITY {
            self.dropped += 1;
            return;
        }
        self.queue[self.len] = Event {
            stamp_ns: now_ns,
            sequence: o.sequence,
            value,
            code: o.code.code(),
            severity: o.severity.code(),
            detail: o.detail,
            source: self.source.code(),
            reserved: [0; 3],
        };
        self.len += 1;
    }

    /// The queued events, oldest first.
    pub fn pending(&self) -> &[Event] {
        &self.queue[..self.len]
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Events lost because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flood_becomes_one_event_per_interval_with_its_count() {
        let mut q = EventQueue::new(Source::Disturbance, 1_000);
        let rejected = Occurrence::new(EventCode::CommandRejected, Severity::Warning).detail(2);
        for t in 0..10 {
            q.push_rate_limited(t * 100, rejected.sequence(t));
        }
        // t = 0 goes out; t = 100..900 are suppressed (9).
        assert_eq!(q.pending().len(), 1);
        q.push_rate_limited(1_000, rejected);
        assert_eq!(q.pending()[1].value, 10.0, "1 + 9 suppressed");
        assert_eq!(q.pending()[1].source, Source::Disturbance.code());
        // Another detail has its own limit; plain pushes always go, value as given.
        q.push_rate_limited(1_001, rejected.detail(3));
        q.push(
            1_002,
            Occurrence::new(EventCode::PeerDied, Severity::Warning).value(2.0),
        );
        assert_eq!(q.pending().len(), 4);
        assert_eq!(q.pending()[3].value, 2.0);
        q.clear();
        for t in 0..(EVENT_CAPACITY as u64 + 3) {
            q.push(t, Occurrence::new(EventCode::CycleSlip, Severity::Caution));
        }
        assert_eq!(q.pending().len(), EVENT_CAPACITY);
        assert_eq!(q.dropped(), 3);
    }
}
