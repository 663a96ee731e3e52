//! A planned trajectory as a sequence of joint commands, one per tick of a fixed-rate timer;
//! sample `k` carries sequence `first + k`.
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
}

impl TrajectoryStream {
    /// A stream whose first command gets `first_sequence`.
    pub fn new(trajectory: Trajectory, first_sequence: u64) -> TrajectoryStream {
        TrajectoryStream {
            trajectory,
            next: 0,
            first_sequence,
            skipped: 0,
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
    /// but never the last one), stamped `stamp_ns`. `None` when the stream is done.
    pub fn advance(&mut self, ticks: u64, stamp_ns: u64) -> Option<JointCommand> {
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
        let a = s.advance(1, 1).unwrap();
        assert_eq!((a.sequence, a.q()[0]), (7, 0.0));
        let b = s.advance(1, 2).unwrap();
        assert_eq!((b.sequence, b.q()[0]), (8, 1.0));
        // Two periods passed: sample 2 is skipped, sample 3 is on the time grid.
        let c = s.advance(2, 3).unwrap();
        assert_eq!((c.sequence, c.q()[0]), (10, 3.0));
        // Far behind: the stream jumps to its last sample, never past it.
        let d = s.advance(9, 4).unwrap();
        assert_eq!((d.sequence, d.q()[0]), (12, 5.0));
        assert_eq!(s.end_sequence(), 13);
        assert!(s.done() && s.advance(1, 5).is_none());
        assert_eq!(s.progress(), (6, 2));
    }
}
