//! Velocity profiles: one implementation for the whole workspace, edm-numeric's
//! [`edm_numeric::Profile`] (half-sine, constant acceleration, minimum jerk), which the
//! simulator also uses, re-exported here because [`crate::Timing`] names it; the planner evaluates its scaling `u(τ)`, `τ = t/T ∈ [0, 1]`,
//! `u(0) = 0`, `u(1) = 1`, zero rate at both ends.

pub use edm_numeric::Profile;
use edm_numeric::Side;

/// `(u, du/dτ, d²u/dτ²)` of `profile` at `τ` (clamped to [0, 1]); where `d²u/dτ²` jumps
/// (the middle of the constant-acceleration profile) the value after the jump.
pub fn eval(profile: Profile, tau: f64) -> (f64, f64, f64) {
    profile.scaling(tau.clamp(0.0, 1.0), Side::Right)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use edm_numeric::{ProfiledPath, Side};

    use super::*;
    use crate::path::StraightPath;
    use crate::trajectory::{Timing, time_parameterize};

    /// A straight joint line timed by the planner equals the simulator's own profiled path
    /// at every sample: the two crates share one profile implementation.
    #[test]
    fn planner_and_simulator_time_a_straight_line_identically() {
        let (from, to) = (vec![0.2, -0.4, 1.0], vec![-0.5, 0.3, 0.1]);
        for profile in [
            Profile::ConstantAcceleration,
            Profile::HalfSine,
            Profile::MinimumJerk,
        ] {
            let timing = Timing {
                duration_s: 1.5,
                profile,
                sample_period_s: 0.01,
            };
            let mut path = StraightPath {
                from: from.clone(),
                to: to.clone(),
            };
            let names = vec!["a".into(), "b".into(), "c".into()];
            let traj = time_parameterize(&mut path, timing, names).unwrap();
            // What the simulator samples for a profiled joint command.
            let sim = ProfiledPath::between(&from, &to, 1.5, profile).unwrap();
            let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
            for k in 1..traj.len() - 1 {
                sim.sample(traj.t[k], Side::Right, &mut q, &mut qd, &mut qdd);
                for j in 0..3 {
                    assert!((traj.q[k][j] - q[j]).abs() < 1e-12, "{profile:?} {k}");
                    assert!((traj.qd[k][j] - qd[j]).abs() < 1e-12, "{profile:?} {k}");
                    assert!((traj.qdd[k][j] - qdd[j]).abs() < 1e-10, "{profile:?} {k}");
                }
            }
        }
    }
}
