//! The commanded arm motion, whatever its source: held still, a whole trajectory, or a
//! stream of joint commands (each `(q, q̇, q̈)` at a time, extended with constant acceleration
//! until the next one arrives).

use std::cell::RefCell;

use crate::trajectory::Trajectory;
use edm_numeric::Side;

/// A joint command: positions (rad or m), rates (/s), accelerations (/s²), model joint order.
#[derive(Debug, Clone, Copy)]
pub struct JointCommand<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
}

/// Where the commanded arm motion comes from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum MotionSource {
    /// Held at `q`.
    Hold {
        q: Vec<f64>,
    },
    Trajectory(Trajectory),
    /// `q + q̇ s + ½ q̈ s²`, `q̇ + q̈ s`, `q̈` for `s = t − t0 ≥ 0`.
    Command {
        t0: f64,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
    },
}

impl MotionSource {
    fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            MotionSource::Hold { q: held } => {
                q.copy_from_slice(held);
                qd.fill(0.0);
                qdd.fill(0.0);
            }
            MotionSource::Trajectory(tr) => tr.sample(t, side, q, qd, qdd),
            MotionSource::Command {
                t0,
                q: q0,
                qd: qd0,
                qdd: a,
            } => {
                let s = (t - t0).max(0.0);
                for j in 0..q.len() {
                    q[j] = q0[j] + qd0[j] * s + 0.5 * a[j] * s * s;
                    qd[j] = qd0[j] + a[j] * s;
                    qdd[j] = a[j];
                }
            }
        }
    }
}

/// The last sample taken, keyed by its time's bits and side.
#[derive(Debug, Clone)]
struct LastSample {
    key: Option<(u64, Side)>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

/// The commanded arm motion, with its last sample kept: one simulator step asks for the
/// same instant up to three times (two RK4 mid-point stages; the last stage, the reset of a
/// prescribed arm and the step's end evaluation), and a trajectory's sample (a search over
/// its knots, a profile or a spline) costs more than the copy. Sampling never allocates.
#[derive(Debug, Clone)]
pub(crate) struct ArmMotion {
    source: MotionSource,
    last: RefCell<LastSample>,
}

impl ArmMotion {
    /// `source` for an arm of `n` joints.
    pub fn new(source: MotionSource, n: usize) -> ArmMotion {
        ArmMotion {
            source,
            last: RefCell::new(LastSample {
                key: None,
                q: vec![0.0; n],
                qd: vec![0.0; n],
                qdd: vec![0.0; n],
            }),
        }
    }

    /// Replaces the source (the kept sample is dropped).
    pub fn set(&mut self, source: MotionSource) {
        self.source = source;
        self.last.get_mut().key = None;
    }

    /// The source, to change in place (the kept sample is dropped).
    pub fn source_mut(&mut self) -> &mut MotionSource {
        self.last.get_mut().key = None;
        &mut self.source
    }

    /// `q` (rad or m), `q̇` (/s), `q̈` (/s²) at `t` (s), `side` the one-sided limit at a
    /// knot; bit-identical to sampling the source.
    pub fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let key = Some((t.to_bits(), side));
        let mut last = self.last.borrow_mut();
        if last.key != key {
            let kept = &mut *last;
            self.source
                .sample(t, side, &mut kept.q, &mut kept.qd, &mut kept.qdd);
            kept.key = key;
        }
        q.copy_from_slice(&last.q);
        qd.copy_from_slice(&last.qd);
        qdd.copy_from_slice(&last.qdd);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_numeric::{Profile, ProfiledPath};

    fn path() -> MotionSource {
        let waypoints = vec![vec![0.0, 1.0], vec![0.5, -1.0], vec![1.5, 0.0]];
        let p = ProfiledPath::through(0.0, waypoints, &[1.0, 2.0], Profile::HalfSine).unwrap();
        MotionSource::Trajectory(p.into())
    }

    fn direct(source: &MotionSource, t: f64, side: Side) -> [Vec<f64>; 3] {
        let mut s = [vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]];
        let [q, qd, qdd] = &mut s;
        source.sample(t, side, q, qd, qdd);
        s
    }

    /// Repeated, alternating and one-sided samples (a knot at t = 1 s, where `q̈` jumps)
    /// equal the source's own, bit for bit; a new source is not answered from the old one.
    #[test]
    fn the_kept_sample_is_the_sources_own_and_dropped_when_the_source_changes() {
        let mut motion = ArmMotion::new(path(), 2);
        let mut got = [vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]];
        let times = [
            (0.25, Side::Right),
            (0.25, Side::Right),
            (1.0, Side::Left),
            (1.0, Side::Right),
            (1.0, Side::Left),
            (2.5, Side::Right),
        ];
        for (t, side) in times {
            let [q, qd, qdd] = &mut got;
            motion.sample(t, side, q, qd, qdd);
            assert_eq!(got, direct(&path(), t, side), "t = {t}, {side:?}");
        }
        let left = direct(&path(), 1.0, Side::Left);
        assert_ne!(
            left[2],
            direct(&path(), 1.0, Side::Right)[2],
            "the knot is a jump"
        );
        let held = MotionSource::Hold { q: vec![3.0, 4.0] };
        motion.set(held.clone());
        let [q, qd, qdd] = &mut got;
        motion.sample(2.5, Side::Right, q, qd, qdd);
        assert_eq!(got, direct(&held, 2.5, Side::Right));
        if let MotionSource::Hold { q } = motion.source_mut() {
            q[0] = -1.0;
        }
        let [q, qd, qdd] = &mut got;
        motion.sample(2.5, Side::Right, q, qd, qdd);
        assert_eq!(got[0], vec![-1.0, 4.0]);
    }
}
