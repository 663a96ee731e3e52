//! The one path a rejected joint command takes: its reason's counter, then a rate-limited
//! `CommandRejected` event (`detail` = the reason's code, `sequence` = the command's), so a
//! flood of bad commands is one event per interval that carries the count.

use edm_msgs::codes::REJECTION_REASONS;
use edm_msgs::{CommandRejection, EventCode, EventQueue, Occurrence, Severity};

/// Counts a rejection of command `sequence` for `reason` in `counts` (indexed by the
/// reason's code: the `rejected_by_reason` of `Health` and of the simulator's counters) and
/// queues the event. Allocation-free.
pub fn record_rejection(
    counts: &mut [u64; REJECTION_REASONS],
    events: &mut EventQueue,
    now_ns: u64,
    reason: CommandRejection,
    sequence: u64,
) {
    counts[usize::from(reason.code())] += 1;
    events.push_rate_limited(
        now_ns,
        Occurrence::new(EventCode::CommandRejected, Severity::Warning)
            .detail(reason.code())
            .sequence(sequence),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_msgs::Source;

    #[test]
    fn counts_by_reason_and_rate_limits_the_event() {
        let mut counts = [0; REJECTION_REASONS];
        let mut events = EventQueue::new(Source::Simulator, 1_000);
        record_rejection(
            &mut counts,
            &mut events,
            0,
            CommandRejection::VelocityLimit,
            7,
        );
        record_rejection(
            &mut counts,
            &mut events,
            10,
            CommandRejection::VelocityLimit,
            8,
        );
        record_rejection(&mut counts, &mut events, 20, CommandRejection::WrongDof, 9);
        assert_eq!(counts, [0, 1, 0, 2, 0, 0, 0, 0]);
        let e = events.pending();
        // The second velocity rejection came within the interval: counted, not published.
        assert_eq!(e.len(), 2);
        assert_eq!(e[0].code, EventCode::CommandRejected.code());
        assert_eq!(e[0].detail, CommandRejection::VelocityLimit.code());
        assert_eq!(e[0].sequence, 7);
        assert_eq!(e[0].severity, Severity::Warning.code());
        assert_eq!(e[1].detail, CommandRejection::WrongDof.code());
    }
}
