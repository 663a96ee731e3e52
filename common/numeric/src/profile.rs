//! Programmatic rest-to-rest profiles: straight joint-space segments through waypoints, each
//! timed by a scaling `s(τ)`, `τ = (t − t_start)/T ∈ [0, 1]`, `s(0) = 0`, `s(1) = 1`,
//! `ṡ(0) = ṡ(1) = 0`: `q = q_a + (q_b − q_a) s`, `q̇ = (q_b − q_a) s′/T`,
//! `q̈ = (q_b − q_a) s″/T²`.
//!
//! - [`Profile::HalfSine`]: half-sine velocity (the paper's Table 2 example),
//!   `s = (1 − cos πτ)/2`; `q̈` steps at both ends.
//! - [`Profile::ConstantAcceleration`]: constant acceleration to mid-way, then the same
//!   deceleration (the paper's Table 1 example); `q̈` steps at the ends and the middle.
//! - [`Profile::MinimumJerk`]: `s = 10τ³ − 15τ⁴ + 6τ⁵`, zero `q̇` and `q̈` at both ends (C²
//!   everywhere).
//!
//! The simulator (edm-simulation) and the planner (edm-plan) both time with these scalings:
//! one implementation.

use crate::{CurveError, Side};

/// A time scaling of a rest-to-rest segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    HalfSine,
    ConstantAcceleration,
    MinimumJerk,
}

impl Profile {
    /// `(s, s′, s″)` at `τ ∈ [0, 1]`; for the constant-acceleration profile at `τ = ½` the
    /// side picks the one-sided `s″`.
    pub fn scaling(self, tau: f64, side: Side) -> (f64, f64, f64) {
        use std::f64::consts::PI;
        match self {
            Profile::HalfSine => {
                let (sn, cs) = (PI * tau).sin_cos();
                (0.5 * (1.0 - cs), 0.5 * PI * sn, 0.5 * PI * PI * cs)
            }
            Profile::ConstantAcceleration => {
                let first_half = tau < 0.5 || (tau == 0.5 && side == Side::Left);
                if first_half {
                    (2.0 * tau * tau, 4.0 * tau, 4.0)
                } else {
                    let r = 1.0 - tau;
                    (1.0 - 2.0 * r * r, 4.0 * r, -4.0)
                }
            }
            Profile::MinimumJerk => {
                let (t2, t3) = (tau * tau, tau * tau * tau);
                (
                    t3 * (10.0 - 15.0 * tau + 6.0 * t2),
                    t2 * (30.0 - 60.0 * tau + 30.0 * t2),
                    tau * (60.0 - 180.0 * tau + 120.0 * t2),
                )
            }
        }
    }
}

/// Straight segments between waypoints, rest at every waypoint, starting at `start_time`.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfiledPath {
    waypoints: Vec<Vec<f64>>,
    /// Segment start times (s); `times[k]` is when waypoint k is reached.
    times: Vec<f64>,
    profile: Profile,
}

impl ProfiledPath {
    /// One segment from `from` to `to` (rad or m) over `duration_s`, starting at t = 0.
    pub fn between(
        from: &[f64],
        to: &[f64],
        duration_s: f64,
        profile: Profile,
    ) -> Result<Self, CurveError> {
        Self::through(
            0.0,
            vec![from.to_vec(), to.to_vec()],
            &[duration_s],
            profile,
        )
    }

    /// Through `waypoints` (k + 1 of them) with `durations_s` (k of them, positive), starting
    /// at `start_time_s`.
    pub fn through(
        start_time_s: f64,
        waypoints: Vec<Vec<f64>>,
        durations_s: &[f64],
        profile: Profile,
    ) -> Result<Self, CurveError> {
        if waypoints.len() < 2 || durations_s.len() + 1 != waypoints.len() {
            return Err(CurveError::TooFewSamples(waypoints.len()));
        }
        if !start_time_s.is_finite() {
            return Err(CurveError::BadDuration(start_time_s));
        }
        let dof = waypoints[0].len();
        for (row, w) in waypoints.iter().enumerate() {
            if w.len() != dof {
                return Err(CurveError::RowLength {
                    row,
                    expected: dof,
                    got: w.len(),
                });
            }
            if let Some(joint) = w.iter().position(|v| !v.is_finite()) {
                return Err(CurveError::NonFiniteSample { row, joint });
            }
        }
        let mut times = vec![start_time_s];
        for &d in durations_s {
            if !(d.is_finite() && d > 0.0) {
                return Err(CurveError::BadDuration(d));
            }
            times.push(times[times.len() - 1] + d);
        }
        Ok(ProfiledPath {
            waypoints,
            times,
            profile,
        })
    }

    pub fn dof(&self) -> usize {
        self.waypoints[0].len()
    }
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
    pub fn profile(&self) -> Profile {
        self.profile
    }
    pub fn waypoints(&self) -> &[Vec<f64>] {
        &self.waypoints
    }

    /// Writes `q` (rad or m), `q̇` (/s) and `q̈` (/s²) at time `t` (s); at a waypoint `side`
    /// picks the one-sided limit of `q̈`; held at the first / last waypoint outside the path.
    /// Does not allocate.
    pub fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let last = self.times.len() - 1;
        let hold = |k: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]| {
            q.copy_from_slice(&self.waypoints[k]);
            qd.fill(0.0);
            qdd.fill(0.0);
        };
        if t < self.times[0] || (t == self.times[0] && side == Side::Left) {
            return hold(0, q, qd, qdd);
        }
        if t > self.times[last] || (t == self.times[last] && side == Side::Right) {
            return hold(last, q, qd, qdd);
        }
        let upper = match side {
            Side::Right => self.times.partition_point(|&x| x <= t),
            Side::Left => self.times.partition_point(|&x| x < t),
        };
        let k = upper.clamp(1, last) - 1;
        let duration = self.times[k + 1] - self.times[k];
        let tau = ((t - self.times[k]) / duration).clamp(0.0, 1.0);
        let (s, s1, s2) = self.profile.scaling(tau, side);
        let (a, b) = (&self.waypoints[k], &self.waypoints[k + 1]);
        for j in 0..a.len() {
            let d = b[j] - a[j];
            q[j] = a[j] + d * s;
            qd[j] = d * s1 / duration;
            qdd[j] = d * s2 / (duration * duration);
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn scalings_are_rest_to_rest_and_consistent() {
        for p in [
            Profile::HalfSine,
            Profile::ConstantAcceleration,
            Profile::MinimumJerk,
        ] {
            let (s0, v0, _) = p.scaling(0.0, Side::Right);
            let (s1, v1, _) = p.scaling(1.0, Side::Left);
            assert!(s0.abs() < 1e-15 && v0.abs() < 1e-15, "{p:?}");
            assert!((s1 - 1.0).abs() < 1e-15 && v1.abs() < 1e-12, "{p:?}");
            let d = 1e-6;
            for tau in [0.1, 0.3, 0.7, 0.9] {
                let (_, v, a) = p.scaling(tau, Side::Right);
                let fd_v = (p.scaling(tau + d, Side::Right).0 - p.scaling(tau - d, Side::Right).0)
                    / (2.0 * d);
                let fd_a = (p.scaling(tau + d, Side::Right).1 - p.scaling(tau - d, Side::Right).1)
                    / (2.0 * d);
                assert!(
                    (v - fd_v).abs() < 1e-8 && (a - fd_a).abs() < 1e-7,
                    "{p:?} {tau}"
                );
            }
        }
        // Half-sine velocity: peak π/2 at mid-way.
        assert!(
            (Profile::HalfSine.scaling(0.5, Side::Right).1 - std::f64::consts::FRAC_PI_2).abs()
                < 1e-15
        );
    }

    #[test]
    fn a_path_through_waypoints_rests_at_each() {
        let p = ProfiledPath::through(
            1.0,
            vec![vec![0.0, 1.0], vec![1.0, 1.0], vec![1.0, -1.0]],
            &[2.0, 1.0],
            Profile::MinimumJerk,
        )
        .unwrap();
        let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        p.sample(3.0, Side::Left, &mut q, &mut qd, &mut qdd);
        assert_eq!(q, [1.0, 1.0]);
        assert!(qd.iter().all(|v| v.abs() < 1e-15));
        p.sample(2.0, Side::Right, &mut q, &mut qd, &mut qdd);
        assert!((q[0] - 0.5).abs() < 1e-15 && (qd[0] - 15.0 / 16.0).abs() < 1e-14);
        p.sample(10.0, Side::Right, &mut q, &mut qd, &mut qdd);
        assert_eq!((q, qd, qdd), ([1.0, -1.0], [0.0; 2], [0.0; 2]));
        assert_eq!(p.end_time(), 4.0);
    }
}
