//! What every study measures for one path: the planner's metrics and the simulated fuel.

use edm_model::Model;
use edm_plan::metrics::wheel_history;
use edm_plan::path::JointPath;
use edm_plan::{Metrics, Profile, Timing, Trajectory, compute_metrics, time_parameterize};
use serde::Serialize;

use super::fuel::{FuelRun, simulate};

/// One path of a study, timed, measured and simulated.
#[derive(Debug, Clone, Serialize)]
pub struct PathResult {
    pub name: String,
    pub metrics: Metrics,
    /// Independent check of `peak_wheel_torque_nm`: the largest `|d h_w,b / dt|` by central
    /// differences of the wheel momentum between samples (N·m).
    pub peak_torque_fd_nm: f64,
    pub fuel: FuelRun,
    #[serde(skip)]
    pub trajectory: Trajectory,
}

/// Times `path` over `duration_s` with `profile` (1 ms samples), measures and simulates it.
pub fn evaluate(
    model: &Model,
    name: &str,
    path: &mut dyn JointPath,
    duration_s: f64,
    profile: Profile,
) -> anyhow::Result<PathResult> {
    let timing = Timing {
        duration_s,
        profile,
        sample_period_s: 1e-3,
    };
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    let trajectory = time_parameterize(path, timing, names)?;
    evaluate_trajectory(model, name, trajectory)
}

/// Measures and simulates an already timed `trajectory`.
pub fn evaluate_trajectory(
    model: &Model,
    name: &str,
    trajectory: Trajectory,
) -> anyhow::Result<PathResult> {
    let metrics = compute_metrics(model, &trajectory, None)?;
    let hist = wheel_history(model, &trajectory)?;
    let mut peak_torque_fd_nm = 0.0_f64;
    for k in 1..hist.len().saturating_sub(1) {
        let dt = trajectory.t[k + 1] - trajectory.t[k - 1];
        let d: f64 = (0..3)
            .map(|i| {
                ((hist[k + 1].wheel_momentum_b[i] - hist[k - 1].wheel_momentum_b[i]) / dt).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        peak_torque_fd_nm = peak_torque_fd_nm.max(d);
    }
    let fuel = simulate(model, &trajectory)?;
    Ok(PathResult {
        name: name.to_owned(),
        metrics,
        peak_torque_fd_nm,
        fuel,
        trajectory,
    })
}
