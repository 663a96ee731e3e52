//! Metrics of a trajectory, recomputed with the kernel at every sample.

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use nalgebra::Vector3;
use serde::Serialize;

use crate::error::PlanError;
use crate::trajectory::Trajectory;

/// Per-sample wheel terms (body axes): the hook for per-wheel values. A wheel cluster with
/// spin axes `G` maps each `wheel_torque_b` to wheel torques `u = G⁺ τ` (edm-wheels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelSample {
    pub t_s: f64,
    /// `h_w,b` (N·m·s): wheel momentum that holds the attitude still.
    pub wheel_momentum_b: [f64; 3],
    /// `τ_w,b` (N·m): torque of the wheel motors on their rotors.
    pub wheel_torque_b: [f64; 3],
    /// `ω_b = Z2 q̇` (rad/s): the spacecraft rate the motion would cause free floating.
    pub omega_b: [f64; 3],
}

/// Fuel used by the attitude and position jets; only the simulator's lockstep mode can
/// compute it (issue 5), so planners leave it empty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FuelMetrics {
    pub rotational: f64,
    pub translational: f64,
}

/// Which joint limit of the model a trajectory exceeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Position (rad or m), outside `[lower, upper]`.
    Position,
    /// `|q̇|` (rad/s or m/s).
    Velocity,
    /// `|q̈|` (rad/s² or m/s²).
    Acceleration,
}

/// The worst excess of one limit of one joint over the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitExcess {
    pub joint: String,
    pub kind: LimitKind,
    /// The value at its worst (signed for positions, a magnitude for rates).
    pub value: f64,
    /// The limit it breaks (the bound on that side for positions).
    pub limit: f64,
    /// When it is worst (s).
    pub t_s: f64,
}

impl std::fmt::Display for LimitExcess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.kind {
            LimitKind::Position => "position",
            LimitKind::Velocity => "|velocity|",
            LimitKind::Acceleration => "|acceleration|",
        };
        write!(
            f,
            "joint {} {what} {:.4} beyond its limit {:.4} (at t = {:.3} s)",
            self.joint, self.value, self.limit, self.t_s
        )
    }
}

/// Metrics of one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// `∫ |Z2(q) q̇| dt` (rad), composite Simpson over the samples.
    pub rotational_disturbance_rad: f64,
    /// Largest `|ω_b| = |Z2 q̇|` (rad/s).
    pub peak_omega_rad_s: f64,
    /// Largest `|τ_w,b|` (N·m).
    pub peak_wheel_torque_nm: f64,
    /// Largest `|h_w,b|` (N·m·s).
    pub peak_wheel_momentum_nms: f64,
    /// Joint-space length `∫ |q̇| dt` (rad or m).
    pub path_length_rad: f64,
    pub duration_s: f64,
    /// Distance of the end effector from its goal at the end (m), when there is one.
    pub ee_error_m: Option<f64>,
    /// Largest `|q̇_j|` over joints and samples (rad/s or m/s).
    pub peak_joint_speed: f64,
    /// Largest `|q̈_j|` over joints and samples (rad/s² or m/s²).
    pub peak_joint_acceleration: f64,
    /// The model's joint limits (position, velocity, acceleration) the trajectory exceeds,
    /// the worst sample of each; empty when it stays within them. A disturbance service
    /// checking the same limits would reject the commands there.
    pub limit_excesses: Vec<LimitExcess>,
    /// Filled by the simulator's lockstep mode; `None` here.
    pub fuel: Option<FuelMetrics>,
}

/// The worst excess of every joint limit of `model` over `traj` (a relative margin of 1e-9
/// absorbs rounding at a limit the path touches exactly).
pub fn limit_excesses(model: &Model, traj: &Trajectory) -> Vec<LimitExcess> {
    let mut out = Vec::new();
    for (j, joint) in model.joints().iter().enumerate() {
        let limits = &joint.limits;
        let mut worst = |kind: LimitKind, excess_of: &dyn Fn(usize) -> Option<(f64, f64, f64)>| {
            // excess_of(k) = (how far beyond, value, limit) when beyond
            let found = (0..traj.len())
                .filter_map(|k| excess_of(k).map(|e| (k, e)))
                .reduce(|a, b| if b.1.0 > a.1.0 { b } else { a }); // the first worst
            if let Some((k, (_, value, limit))) = found {
                out.push(LimitExcess {
                    joint: joint.name.clone(),
                    kind,
                    value,
                    limit,
                    t_s: traj.t[k],
                });
            }
        };
        let beyond = |value: f64, limit: f64| value.abs() > limit * (1.0 + 1e-9);
        if let Some((lo, hi)) = limits.position {
            let tol = 1e-9 * (hi - lo).abs().max(1.0);
            worst(LimitKind::Position, &|k| {
                let q = traj.q[k][j];
                if q < lo - tol {
                    Some((lo - q, q, lo))
                } else if q > hi + tol {
                    Some((q - hi, q, hi))
                } else {
                    None
                }
            });
        }
        if let Some(v) = limits.velocity {
            worst(LimitKind::Velocity, &|k| {
                let x = traj.qd[k][j].abs();
                beyond(x, v).then_some((x - v, x, v))
            });
        }
        if let Some(a) = limits.acceleration {
            worst(LimitKind::Acceleration, &|k| {
                let x = traj.qdd[k][j].abs();
                beyond(x, a).then_some((x - a, x, a))
            });
        }
    }
    out
}

/// The wheel terms at every sample.
pub fn wheel_history(model: &Model, traj: &Trajectory) -> Result<Vec<WheelSample>, PlanError> {
    let mut ws = Workspace::new(model);
    let mut out = Vec::with_capacity(traj.len());
    for k in 0..traj.len() {
        evaluate(
            model,
            &mut ws,
            JointState {
                q: &traj.q[k],
                qd: &traj.qd[k],
                qdd: &traj.qdd[k],
            },
        )?;
        let v = |v: &Vector3<f64>| [v.x, v.y, v.z];
        out.push(WheelSample {
            t_s: traj.t[k],
            wheel_momentum_b: v(ws.wheel_momentum_b()),
            wheel_torque_b: v(ws.wheel_torque_b()),
            omega_b: v(ws.omega_b()),
        });
    }
    Ok(out)
}

/// Composite Simpson over evenly spaced samples (trapezoid on a last odd interval).
pub fn simpson(t: &[f64], f: &[f64]) -> f64 {
    let n = t.len();
    if n < 2 {
        return 0.0;
    }
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    let pairs = (n - 1) / 2;
    let mut sum = 0.0;
    for p in 0..pairs {
        let i = 2 * p;
        sum += h / 3.0 * (f[i] + 4.0 * f[i + 1] + f[i + 2]);
    }
    if (n - 1) % 2 == 1 {
        sum += 0.5 * h * (f[n - 2] + f[n - 1]);
    }
    sum
}

/// Safety factor on [`shortest_duration_within_rate_limits`]: the peaks are sampled, the
/// true ones may lie between samples.
pub const DURATION_MARGIN: f64 = 1.002;

/// The shortest duration (s) at which the path of `traj`, traversed with the same profile,
/// stays within the model's joint velocity and acceleration limits — `None` when no joint
/// has either. Time scaling is exact here: traversing a fixed path with a fixed profile in
/// `T` instead of `T₀` scales every `q̇` by `T₀/T` and every `q̈` by `(T₀/T)²`, so
/// `T = T₀ · max(maxⱼ |q̇ⱼ|/vⱼ, √(maxⱼ |q̈ⱼ|/aⱼ))`, times [`DURATION_MARGIN`].
pub fn shortest_duration_within_rate_limits(model: &Model, traj: &Trajectory) -> Option<f64> {
    let mut ratio_v = 0.0_f64;
    let mut ratio_a = 0.0_f64;
    let mut any = false;
    for (j, joint) in model.joints().iter().enumerate() {
        let peak = |rows: &[Vec<f64>]| rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        if let Some(v) = joint.limits.velocity {
            ratio_v = ratio_v.max(peak(&traj.qd) / v);
            any = true;
        }
        if let Some(a) = joint.limits.acceleration {
            ratio_a = ratio_a.max(peak(&traj.qdd) / a);
            any = true;
        }
    }
    let factor = ratio_v.max(ratio_a.sqrt());
    (any && factor > 0.0).then(|| traj.duration() * factor * DURATION_MARGIN)
}

/// Metrics of `traj`; `ee_error_m` is passed in by the method that knows the goal.
pub fn compute_metrics(
    model: &Model,
    traj: &Trajectory,
    ee_error_m: Option<f64>,
) -> Result<Metrics, PlanError> {
    let hist = wheel_history(model, traj)?;
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let omega: Vec<f64> = hist.iter().map(|h| norm(h.omega_b)).collect();
    let speed: Vec<f64> = traj
        .qd
        .iter()
        .map(|qd| qd.iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    let peak = |f: &dyn Fn(&WheelSample) -> f64| hist.iter().map(f).fold(0.0, f64::max);
    let largest = |rows: &[Vec<f64>]| {
        rows.iter()
            .flat_map(|r| r.iter().map(|v| v.abs()))
            .fold(0.0, f64::max)
    };
    Ok(Metrics {
        rotational_disturbance_rad: simpson(&traj.t, &omega),
        peak_omega_rad_s: omega.iter().copied().fold(0.0, f64::max),
        peak_wheel_torque_nm: peak(&|h| norm(h.wheel_torque_b)),
        peak_wheel_momentum_nms: peak(&|h| norm(h.wheel_momentum_b)),
        path_length_rad: simpson(&traj.t, &speed),
        duration_s: traj.duration(),
        ee_error_m,
        peak_joint_speed: largest(&traj.qd),
        peak_joint_acceleration: largest(&traj.qdd),
        limit_excesses: limit_excesses(model, traj),
        fuel: None,
    })
}
