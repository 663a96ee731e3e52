//! Outgoing events: a fixed-capacity queue with a rate limit per kind (code and detail), so
//! a flood of bad commands becomes one event per interval carrying the count. Pushing never
//! allocates.

use edm_msgs::{Event, EventCode, Severity};

/// Events buffered between two housekeeping passes.
pub const EVENT_CAPACITY: usize = 32;
/// Distinct (code, detail) kinds with their own rate limit.
const KINDS: usize = 128;

/// `detail` of [`EventCode::CommandsStale`] / [`EventCode::CommandsResumed`]: joint commands.
pub const STALE_JOINT_COMMANDS: u8 = 0;
/// `detail` of [`EventCode::CommandsStale`] / [`EventCode::CommandsResumed`]: wheel commands
/// (lockstep: the wheel command for a joint command did not come in time).
pub const STALE_WHEEL_COMMANDS: u8 = 1;
/// `detail` of [`EventCode::CommandRejected`] beyond [`edm_msgs::CommandRejection`]: a
/// prescribed arm cannot jump — the command's position is more than
/// [`crate::core::SNAP_TOLERANCE`] from the arm's present position.
pub const REJECTED_DISCONTINUOUS: u8 = 7;
/// `detail` of [`EventCode::ComputeFailed`]: a simulator step failed (the process stops).
pub const FAILED_STEP: u8 = 0;
/// `detail` of [`EventCode::ComputeFailed`]: the simulator refused an accepted joint command.
pub const FAILED_JOINT_COMMAND: u8 = 1;
/// `detail` of [`EventCode::ComputeFailed`]: a wheel command was unusable (wrong wheel count,
/// non-finite torque); the step used the timeout action instead.
pub const FAILED_WHEEL_COMMAND: u8 = 2;

/// What happened, before it is stamped and queued.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occurrence {
    pub code: EventCode,
    pub severity: Severity,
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
}

impl EventQueue {
    /// A queue whose rate-limited kinds go out at most once per `min_interval_ns`.
    pub fn new(min_interval_ns: u64) -> EventQueue {
        EventQueue {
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

    /// Queues an event unless one of the same kind went out less than the minimum interval
    /// ago; then it is counted and the count rides on the next one (its `value`).
    pub fn push_rate_limited(&mut self, now_ns: u64, o: Occurrence) {
        self.enqueue(now_ns, o, true);
    }

    fn enqueue(&mut self, now_ns: u64, o: Occurrence, rate_limited: bool) {
        let k = (usize::from(o.code.code()) * 8 + usize::from(o.detail)) % KINDS;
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
            reserved: 0,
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
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_flood_becomes_one_event_per_interval_with_its_count() {
        let mut q = EventQueue::new(1_000);
        let o = Occurrence::new(EventCode::CommandRejected, Severity::Warning).detail(0);
        for t in 0..10 {
            q.push_rate_limited(t * 100, o.sequence(t));
        }
        assert_eq!(q.pending().len(), 1);
        q.push_rate_limited(1_000, o);
        assert_eq!(q.pending()[1].value, 10.0);
        // Another detail has its own limit; plain pushes always go.
        q.push_rate_limited(1_001, o.detail(1));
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
