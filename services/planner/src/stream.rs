//! A planned trajectory as a sequence of joint commands, one per tick of a fixed-rate timer;
//! sample `k` carries sequence `first + k` and the stamp of its place on the time grid (the
//! first sample's send time + its `t`), not the wake-up time of the tick that sends it: the
//! simulator moves each command from its stamp to its own present, so a stamp that carried
//! the tick's wake-up lateness would move the sample along the path by `q̇ · lateness`.
//! No IPC: the runner publishes what [`TrajectoryStream::advance`] returns.

use edm_msgs::JointCommand;
use edm_plan::Trajectory;

/// The stream of one trajectory.
#[derive(Debug, Clone)]
pub struct TrajectoryStream {
    trajectory: Trajectory,
    /// The next sample to send.
    next: usize,
    /// Sequence of sample 0; sample k goes out as `first_sequence + k`, so a skipped sample
    /// shows as a gap.
    first_sequence: u64,
    /// Samples skipped because ticks were missed.
    skipped: u64,
    /// The stamp of trajectory time 0 (ns, CLOCK_MONOTONIC): set by the first sample.
    origin_ns: Option<u64>,
}

impl TrajectoryStream {
    /// A stream whose first command gets `first_sequence`.
    pub fn new(trajectory: Trajectory, first_sequence: u64) -> TrajectoryStream {
        TrajectoryStream {
            trajectory,
            next: 0,
            first_sequence,
            skipped: 0,
            origin_ns: None,
        }
    }

    /// The period between samples (ns).
    pub fn period_ns(&self) -> u64 {
        let t = &self.trajectory.t;
        if t.len() > 1 {
            ((t[1] - t[0]) * 1e9).round() as u64
        } else {
            1
        }
    }

    /// True once every sample was sent.
    pub fn done(&self) -> bool {
        self.next >= self.trajectory.len()
    }

    /// Samples sent so far and samples skipped after missed ticks.
    pub fn progress(&self) -> (usize, u64) {
        (self.next, self.skipped)
    }

    /// The first sequence after this stream's (its last sample's + 1).
    pub fn end_sequence(&self) -> u64 {
        self.first_sequence + self.trajectory.len() as u64
    }

    /// The command for `ticks` timer periods after the last call (1 on time; more after
    /// missed ticks: the stream stays on the time grid and skips the samples in between,
    /// but never the last one), sent at `now_ns` (CLOCK_MONOTONIC). The first sample is
    /// stamped `now_ns`; every later one the first's stamp + its trajectory time. `None`
    /// when the stream is done.
    pub fn advance(&mut self, ticks: u64, now_ns: u64) -> Option<JointCommand> {
        let len = self.trajectory.len();
        if self.next >= len {
            return None;
        }
        if self.next > 0 && ticks > 1 {
            let skip = usize::try_from(ticks - 1).unwrap_or(usize::MAX);
            let target = self.next.saturating_add(skip).min(len - 1);
            self.skipped += (target - self.next) as u64;
            self.next = target;
        }
        let k = self.next;
        let t = &self.trajectory;
        let since_start_ns = |k: usize| ((t.t[k] - t.t[0]) * 1e9).round().max(0.0) as u64;
        let origin = *self
            .origin_ns
            .get_or_insert(now_ns.saturating_sub(since_start_ns(k)));
        let stamp_ns = origin.saturating_add(since_start_ns(k));
        let sequence = self.first_sequence + k as u64;
        let cmd = JointCommand::new(sequence, stamp_ns, &t.q[k], &t.qd[k], &t.qdd[k])?;
        self.next += 1;
        Some(cmd)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn trajectory(n: usize) -> Trajectory {
        Trajectory {
            joint_names: vec!["a".into()],
            t: (0..n).map(|k| k as f64 * 0.01).collect(),
            q: (0..n).map(|k| vec![k as f64]).collect(),
            qd: vec![vec![0.0]; n],
            qdd: vec![vec![0.0]; n],
        }
    }

    #[test]
    fn every_sample_once_in_order_and_missed_ticks_skip_but_keep_the_end() {
        let mut s = TrajectoryStream::new(trajectory(6), 7);
        assert_eq!(s.period_ns(), 10_000_000);
        const MS: u64 = 1_000_000;
        let a = s.advance(1, 1000 * MS).unwrap();
        assert_eq!((a.sequence, a.q()[0], a.stamp_ns), (7, 0.0, 1000 * MS));
        // Woken 3 ms late: stamped on the grid all the same.
        let b = s.advance(1, 1013 * MS).unwrap();
        assert_eq!((b.sequence, b.q()[0], b.stamp_ns), (8, 1.0, 1010 * MS));
        // Two periods passed: sample 2 is skipped, sample 3 is on the time grid.
        let c = s.advance(2, 1031 * MS).unwrap();
        assert_eq!((c.sequence, c.q()[0], c.stamp_ns), (10, 3.0, 1030 * MS));
        // Far behind: the stream jumps to its last sample, never past it.
        let d = s.advance(9, 1120 * MS).unwrap();
        assert_eq!((d.sequence, d.q()[0], d.stamp_ns), (12, 5.0, 1050 * MS));
        assert_eq!(s.end_sequence(), 13);
        assert!(s.done() && s.advance(1, 1130 * MS).is_none());
        assert_eq!(s.progress(), (6, 2));
    }
}
