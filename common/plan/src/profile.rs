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
    use std::f64::consts::PI;

    use super::*;
    use crate::path::StraightPath;
    use crate::trajectory::{Timing, time_parameterize};

    /// `(q, q̇, q̈)` of a rest-to-rest line `from → from + d` over `T` s, written out from the
    /// textbook definitions of each profile (not through `Profile::scaling`): half-sine
    /// velocity `q̇ = d π/(2T) sin(πt/T)`; constant acceleration `±4d/T²` switching at `T/2`;
    /// minimum jerk `q = from + d(10τ³ − 15τ⁴ + 6τ⁵)`.
    fn closed_form(profile: Profile, from: f64, d: f64, big_t: f64, t: f64) -> [f64; 3] {
        let tau = t / big_t;
        match profile {
            Profile::HalfSine => [
                from + d * (1.0 - (PI * tau).cos()) / 2.0,
                d * PI / (2.0 * big_t) * (PI * tau).sin(),
                d * PI * PI / (2.0 * big_t * big_t) * (PI * tau).cos(),
            ],
            Profile::ConstantAcceleration => {
                let a = 4.0 * d / (big_t * big_t);
                if t < big_t / 2.0 {
                    [from + a * t * t / 2.0, a * t, a]
                } else {
                    let r = big_t - t;
                    [from + d - a * r * r / 2.0, a * r, -a]
                }
            }
            Profile::MinimumJerk => [
                from + d * (10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5)),
                d / big_t * (30.0 * tau.powi(2) - 60.0 * tau.powi(3) + 30.0 * tau.powi(4)),
                d / (big_t * big_t) * (60.0 * tau - 180.0 * tau.powi(2) + 120.0 * tau.powi(3)),
            ],
        }
    }

    /// A straight joint line timed by the planner follows each profile's closed form at every
    /// sample, starts and ends at rest on the end points. Tolerances: round-off of evaluating
    /// the same polynomial / cosine two ways (q̈ carries a 1/T² and, for minimum jerk,
    /// cancellations between terms of size 180 d/T²).
    #[test]
    fn a_timed_straight_line_follows_each_profiles_closed_form() {
        let (from, to) = (vec![0.2, -0.4, 1.0], vec![-0.5, 0.3, 0.1]);
        let big_t = 1.5;
        for profile in [
            Profile::ConstantAcceleration,
            Profile::HalfSine,
            Profile::MinimumJerk,
        ] {
            let timing = Timing {
                duration_s: big_t,
                profile,
                sample_period_s: 0.01,
            };
            let mut path = StraightPath {
                from: from.clone(),
                to: to.clone(),
            };
            let names = vec!["a".into(), "b".into(), "c".into()];
            let traj = time_parameterize(&mut path, timing, names).unwrap();
            assert!(traj.len() >= 150, "{profile:?}: {} samples", traj.len());
            assert_eq!(traj.t[0], 0.0);
            assert!((traj.t[traj.len() - 1] - big_t).abs() < 1e-12);
            for k in 0..traj.len() {
                let t = traj.t[k];
                // At the constant-acceleration switch the one-sided q̈ is a convention.
                let switch =
                    profile == Profile::ConstantAcceleration && (t - big_t / 2.0).abs() < 1e-12;
                for j in 0..3 {
                    let [q, qd, qdd] = closed_form(profile, from[j], to[j] - from[j], big_t, t);
                    assert!((traj.q[k][j] - q).abs() < 1e-12, "{profile:?} q {k} {j}");
                    assert!((traj.qd[k][j] - qd).abs() < 1e-11, "{profile:?} qd {k} {j}");
                    if !switch {
                        assert!(
                            (traj.qdd[k][j] - qdd).abs() < 1e-9,
                            "{profile:?} qdd {k} {j}"
                        );
                    }
                }
            }
            let end = traj.len() - 1;
            for j in 0..3 {
                assert!((traj.q[end][j] - to[j]).abs() < 1e-12);
                assert!(traj.qd[0][j].abs() < 1e-12 && traj.qd[end][j].abs() < 1e-12);
            }
        }
    }
}
