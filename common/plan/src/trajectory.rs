//! Time-parameterised joint trajectories: a path traversed with a velocity profile.

use serde::Serialize;

use crate::error::PlanError;
use crate::path::JointPath;
use crate::profile::Profile;

/// Samples `t` (s) of joint positions `q` (rad or m), rates `qd` (/s) and accelerations
/// `qdd` (/s²), in the model's joint order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    pub joint_names: Vec<String>,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qd: Vec<Vec<f64>>,
    pub qdd: Vec<Vec<f64>>,
}

impl Trajectory {
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
    /// The rows `[t, q…]` of the JSON output.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.t
            .iter()
            .zip(&self.q)
            .map(|(t, q)| std::iter::once(*t).chain(q.iter().copied()).collect())
            .collect()
    }
}

/// Timing of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub duration_s: f64,
    pub profile: Profile,
    /// Largest sample spacing (s); samples are evenly spaced, both ends included.
    pub sample_period_s: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            duration_s: 1.0,
            profile: Profile::ConstantAcceleration,
            sample_period_s: 1e-3,
        }
    }
}

/// Most samples a trajectory may have (each holds q, q̇ and q̈ for every joint): far above
/// any real plan (1 kHz for 15 minutes), far below what would exhaust memory.
pub const MAX_TRAJECTORY_SAMPLES: usize = 1_000_000;

/// The number of samples `timing` asks for (both ends included), checked against
/// [`MAX_TRAJECTORY_SAMPLES`] before anything is allocated.
pub fn sample_count(timing: &Timing) -> Result<usize, PlanError> {
    let t_total = timing.duration_s;
    if !(t_total.is_finite() && t_total > 0.0) {
        return Err(PlanError::NotPositive("duration"));
    }
    if !(timing.sample_period_s.is_finite() && timing.sample_period_s > 0.0) {
        return Err(PlanError::NotPositive("sample period"));
    }
    // In floating point: the quotient may be far beyond usize (1e308 s / 1 ms). The fewest
    // intervals no longer than the period, up to rounding (2 s at 1/500 s is 1000, whether
    // the period came as 0.002 s or as 1/500 Hz).
    let intervals = (t_total / timing.sample_period_s * (1.0 - 1e-12))
        .ceil()
        .max(2.0);
    // Never NaN: both operands are finite and positive (the quotient may be +inf).
    if intervals >= MAX_TRAJECTORY_SAMPLES as f64 {
        return Err(PlanError::TooManySamples {
            duration_s: t_total,
            sample_period_s: timing.sample_period_s,
            limit: MAX_TRAJECTORY_SAMPLES,
        });
    }
    Ok(intervals as usize + 1)
}

/// Traverses `path` with `timing`: `s(t) = L · u(t / T)`, `q̇ = q'(s) ṡ`,
/// `q̈ = q''(s) ṡ² + q'(s) s̈`.
pub fn time_parameterize(
    path: &mut dyn JointPath,
    timing: Timing,
    joint_names: Vec<String>,
) -> Result<Trajectory, PlanError> {
    let count = sample_count(&timing)?;
    let t_total = timing.duration_s;
    let l = path.length();
    let taus: Vec<f64> = (0..count).map(|k| k as f64 / (count - 1) as f64).collect();
    let evals: Vec<(f64, f64, f64)> = taus
        .iter()
        .map(|&tau| crate::profile::eval(timing.profile, tau))
        .collect();
    let mut s_values: Vec<f64> = evals.iter().map(|e| (l * e.0).clamp(0.0, l)).collect();
    s_values[count - 1] = l;
    let t: Vec<f64> = taus.iter().map(|tau| tau * t_total).collect();
    let rates: Vec<(f64, f64)> = evals
        .iter()
        .map(|&(_, du, ddu)| (l * du / t_total, l * ddu / (t_total * t_total)))
        .collect();
    sample_timed_path(path, t, s_values, &rates, joint_names)
}

/// `path` at the path parameters `s_values` reached at the times `t` (s) with path rates
/// `rates[k] = (ṡ, s̈)`: `q̇ = q'(s) ṡ`, `q̈ = q''(s) ṡ² + q'(s) s̈`. The path parameters
/// are made monotone first (rounding may leave one a hair below the one before); the
/// callers fix the ends.
pub(crate) fn sample_timed_path(
    path: &mut dyn JointPath,
    t: Vec<f64>,
    mut s_values: Vec<f64>,
    rates: &[(f64, f64)],
    joint_names: Vec<String>,
) -> Result<Trajectory, PlanError> {
    for k in 1..s_values.len() {
        s_values[k] = s_values[k].max(s_values[k - 1]);
    }
    let points = path.sample(&s_values)?;
    let count = points.len();
    let mut traj = Trajectory {
        joint_names,
        t,
        q: Vec::with_capacity(count),
        qd: Vec::with_capacity(count),
        qdd: Vec::with_capacity(count),
    };
    for (p, &(sd, sdd)) in points.into_iter().zip(rates) {
        traj.qd.push(p.dq.iter().map(|d| d * sd).collect());
        traj.qdd.push(
            p.ddq
                .iter()
                .zip(&p.dq)
                .map(|(dd, d)| dd * sd * sd + d * sdd)
                .collect(),
        );
        traj.q.push(p.q);
    }
    Ok(traj)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(duration_s: f64, sample_period_s: f64) -> Timing {
        Timing {
            duration_s,
            sample_period_s,
            ..Timing::default()
        }
    }

    #[test]
    fn sample_counts_include_both_ends_and_have_a_floor_of_three() {
        assert_eq!(sample_count(&timing(1.0, 1e-3)).unwrap(), 1001);
        assert_eq!(sample_count(&timing(1.0, 0.3)).unwrap(), 5);
        assert_eq!(sample_count(&timing(1.0, 10.0)).unwrap(), 3);
    }

    #[test]
    fn huge_or_degenerate_timings_are_errors_not_panics_or_allocations() {
        for (d, p) in [
            (1e308, 1e-3),
            (1.0, 1e-300),
            (1.0, 1e-9),
            (1e3, 1e-3 + 1e-12),
        ] {
            let e = sample_count(&timing(d, p)).unwrap_err();
            assert!(
                matches!(e, PlanError::TooManySamples { .. }),
                "{d} {p}: {e}"
            );
        }
        // At the limit loads; one sample more does not.
        let max = MAX_TRAJECTORY_SAMPLES as f64;
        assert_eq!(
            sample_count(&timing(max - 1.0, 1.0)).unwrap(),
            MAX_TRAJECTORY_SAMPLES
        );
        assert!(sample_count(&timing(max, 1.0)).is_err());
        for (d, p) in [
            (0.0, 1e-3),
            (-1.0, 1e-3),
            (f64::NAN, 1e-3),
            (1.0, 0.0),
            (1.0, f64::INFINITY),
        ] {
            assert!(matches!(
                sample_count(&timing(d, p)),
                Err(PlanError::NotPositive(_))
            ));
        }
    }
}
