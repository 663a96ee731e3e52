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

/// Traverses `path` with `timing`: `s(t) = L · u(t / T)`, `q̇ = q'(s) ṡ`,
/// `q̈ = q''(s) ṡ² + q'(s) s̈`.
pub fn time_parameterize(
    path: &mut dyn JointPath,
    timing: Timing,
    joint_names: Vec<String>,
) -> Result<Trajectory, PlanError> {
    let t_total = timing.duration_s;
    if !(t_total.is_finite() && t_total > 0.0) {
        return Err(PlanError::NotPositive("duration"));
    }
    if !(timing.sample_period_s.is_finite() && timing.sample_period_s > 0.0) {
        return Err(PlanError::NotPositive("sample period"));
    }
    let count = ((t_total / timing.sample_period_s).ceil() as usize).max(2) + 1;
    let l = path.length();
    let taus: Vec<f64> = (0..count).map(|k| k as f64 / (count - 1) as f64).collect();
    let evals: Vec<(f64, f64, f64)> = taus
        .iter()
        .map(|&tau| crate::profile::eval(timing.profile, tau))
        .collect();
    let mut s_values: Vec<f64> = evals.iter().map(|e| (l * e.0).clamp(0.0, l)).collect();
    // Monotone (rounding) and exactly L at the end.
    for k in 1..count {
        s_values[k] = s_values[k].max(s_values[k - 1]);
    }
    s_values[count - 1] = l;
    let points = path.sample(&s_values)?;
    let mut traj = Trajectory {
        joint_names,
        t: Vec::with_capacity(count),
        q: Vec::with_capacity(count),
        qd: Vec::with_capacity(count),
        qdd: Vec::with_capacity(count),
    };
    for (k, p) in points.into_iter().enumerate() {
        let (_, du, ddu) = evals[k];
        let sd = l * du / t_total;
        let sdd = l * ddu / (t_total * t_total);
        traj.t.push(taus[k] * t_total);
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
