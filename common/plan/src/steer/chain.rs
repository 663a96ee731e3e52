//! Chaining: when no single horizontal path reaches the goal, 2, 3, … `max_segments`
//! sub-goals on the arc about the shoulder, each planned from the end of the previous one
//! and joined with a stop at each junction.

use edm_model::Model;
use nalgebra::{DVector, Vector3};

use super::driver::{EePath, solve_direct};
use super::newton::stage_goal;
use super::options::{EeGoalReport, EeSteerOptions};
use super::task::shoulder_n;
use crate::chain::RestChain;
use crate::ee::{EeKinematics, EeTask};
use crate::error::PlanError;
use crate::path::JointPath;

/// A chain of horizontal paths through intermediate goals, after the single path failed
/// with `first` (a [`PlanError::ZeroDisturbanceNotFound`], returned with each chain's
/// failure appended if no chain is accepted).
pub(super) fn chain_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
    first: PlanError,
) -> Result<(EePath<'m>, EeGoalReport), PlanError> {
    let dims = task.dims;
    let mut kin = EeKinematics::new(model, task, from)?;
    let x0 = kin.position_n(from)?;
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let p = shoulder_n(model, &task);
    let pivot = DVector::from_iterator(dims, (0..dims).map(|i| p[i]));
    let mut failures = Vec::new();
    'chains: for count in 2..=opts.max_segments {
        let mut segments = Vec::with_capacity(count);
        let mut reports: Vec<EeGoalReport> = Vec::with_capacity(count);
        let mut q = from.to_vec();
        for k in 1..=count {
            let sub = stage_goal(&x0v, &goal, Some(&pivot), k as f64 / count as f64);
            let mut sub_n = goal_n;
            for i in 0..dims {
                sub_n[i] = sub[i];
            }
            // The spacecraft pose where this segment starts (free floating: translated).
            let seg_task = EeTask {
                pose: kin.spacecraft_pose(&q)?,
                ..task
            };
            match solve_direct(model, &q, seg_task, sub_n, opts) {
                Ok((path, report)) => {
                    q = report.goal_q.clone();
                    segments.push(path);
                    reports.push(report);
                }
                Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
                    failures.push(format!(
                        "{count} segments: segment {k} not found (best {best_error_m:.1e} m)"
                    ));
                    continue 'chains;
                }
                Err(e) => return Err(e),
            }
        }
        let x_end = kin.position_n(&q)?;
        let ee_error_m = (0..dims)
            .map(|i| (x_end[i] - goal_n[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if ee_error_m > opts.accept_m {
            failures.push(format!("{count} segments: end error {ee_error_m:.1e} m"));
            continue;
        }
        let Some(chain) = RestChain::new(segments) else {
            continue;
        };
        let report = EeGoalReport {
            start_n: [x0.x, x0.y, x0.z],
            goal_n: [goal_n.x, goal_n.y, goal_n.z],
            ee_error_m,
            goal_q: q,
            path_length_rad: chain.length(),
            flow_check_rad: reports.iter().map(|r| r.flow_check_rad).fold(0.0, f64::max),
            control_norm: reports.iter().map(|r| r.control_norm).fold(0.0, f64::max),
            segments: count,
            attempts: reports.into_iter().flat_map(|r| r.attempts).collect(),
        };
        return Ok((EePath::Chain(chain), report));
    }
    match first {
        PlanError::ZeroDisturbanceNotFound {
            goal_n,
            best_error_m,
            attempts,
            stall,
        } => Err(PlanError::ZeroDisturbanceNotFound {
            goal_n,
            best_error_m,
            stall,
            attempts: if failures.is_empty() {
                attempts
            } else {
                format!("{attempts}; then {}", failures.join("; "))
            },
        }),
        other => Err(other),
    }
}
