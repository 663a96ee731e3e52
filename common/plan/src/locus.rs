//! The goal locus of a redundant arm — the configurations that put the end effector on one
//! inertial point (a curve when the arm has one degree of redundancy) — and the
//! first-order test of the paper's zero-disturbance "surface": the net attitude change of
//! the straight joint-space line to a configuration.
//!
//! The locus is traced by predictor–corrector continuation: from a configuration on it, a
//! step `h` along the null vector of the task Jacobian (orientation kept continuous), then
//! Newton steps with minimum-norm corrections back onto the goal (to 1e-12 m), until the
//! curve closes, leaves the joint limits, or a step budget runs out, in both directions.

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use nalgebra::{DMatrix, DVector, Vector3};

use crate::error::PlanError;
use crate::path::dist;

/// An end-effector position map `x(q)` (first `dims` inertial axes, m) with its Jacobian.
pub trait TaskMap {
    fn dims(&self) -> usize;
    fn position(&mut self, q: &[f64]) -> Result<DVector<f64>, PlanError>;
    fn jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError>;
}

/// Settings of the locus trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusOptions {
    /// Predictor step (rad).
    pub step_rad: f64,
    /// Steps per direction.
    pub max_steps: usize,
}

impl Default for LocusOptions {
    fn default() -> Self {
        LocusOptions {
            step_rad: 0.05,
            max_steps: 200,
        }
    }
}

fn within(model: &Model, q: &[f64]) -> bool {
    model.joints().iter().zip(q).all(|(j, v)| {
        j.limits
            .position
            .is_none_or(|(lo, hi)| *v >= lo && *v <= hi)
    })
}

/// Newton back onto `goal` from `q` (minimum-norm steps); `None` if it does not converge.
fn correct(
    task: &mut dyn TaskMap,
    goal: &DVector<f64>,
    q: &mut [f64],
) -> Result<Option<()>, PlanError> {
    for _ in 0..20 {
        let e = goal - task.position(q)?;
        if e.norm() < 1e-12 {
            return Ok(Some(()));
        }
        let j = task.jacobian(q)?;
        let jjt = &j * j.transpose();
        let Some(chol) = jjt.cholesky() else {
            return Ok(None);
        };
        let dq = j.transpose() * chol.solve(&e);
        if dq.norm() > 0.2 {
            return Ok(None);
        }
        for (v, d) in q.iter_mut().zip(dq.iter()) {
            *v += d;
        }
    }
    Ok(None)
}

/// The unit null vector of a (n−1)×n Jacobian, oriented along `reference`.
fn null_direction(j: &DMatrix<f64>, reference: Option<&[f64]>) -> Option<Vec<f64>> {
    let n = j.ncols();
    if j.nrows() + 1 != n {
        return None;
    }
    // Null vector from the full SVD of Jᵀ J (n×n, symmetric): the eigenvector of the
    // smallest eigenvalue.
    let eig = (j.transpose() * j).symmetric_eigen();
    let (k, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let mut v: Vec<f64> = eig.eigenvectors.column(k).iter().copied().collect();
    if let Some(r) = reference
        && v.iter().zip(r).map(|(a, b)| a * b).sum::<f64>() < 0.0
    {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    Some(v)
}

/// Samples of the goal locus through `q_on` (which must already reach the goal), every
/// `step_rad` along the curve and in order along it, within the joint limits (a closed
/// curve ends where it closes). Only for one degree of redundancy (`n = dims + 1`);
/// otherwise just `q_on`.
pub fn trace_locus(
    model: &Model,
    task: &mut dyn TaskMap,
    q_on: &[f64],
    opts: LocusOptions,
) -> Result<Vec<Vec<f64>>, PlanError> {
    let goal = task.position(q_on)?;
    if model.dof() != task.dims() + 1 {
        return Ok(vec![q_on.to_vec()]);
    }
    let mut runs: [Vec<Vec<f64>>; 2] = [Vec::new(), Vec::new()];
    for (r, sign) in [1.0, -1.0].into_iter().enumerate() {
        let out = &mut runs[r];
        let mut q = q_on.to_vec();
        let j0 = task.jacobian(&q)?;
        let Some(mut dir) = null_direction(&j0, None) else {
            continue;
        };
        dir.iter_mut().for_each(|x| *x *= sign);
        for k in 0..opts.max_steps {
            let mut next: Vec<f64> = q
                .iter()
                .zip(&dir)
                .map(|(a, d)| a + opts.step_rad * d)
                .collect();
            if correct(task, &goal, &mut next)?.is_none() || !within(model, &next) {
                break;
            }
            let j = task.jacobian(&next)?;
            let Some(d) = null_direction(&j, Some(&dir)) else {
                break;
            };
            dir = d;
            q = next;
            // Closed: back near the start after going round.
            if k > 3 && dist(&q, q_on) < 0.75 * opts.step_rad {
                let mut closed = vec![q_on.to_vec()];
                closed.append(out);
                closed.push(q_on.to_vec());
                return Ok(closed);
            }
            out.push(q.clone());
        }
    }
    let [plus, minus] = runs;
    let mut line: Vec<Vec<f64>> = minus.into_iter().rev().collect();
    line.push(q_on.to_vec());
    line.extend(plus);
    Ok(line)
}

/// The net attitude change (rad, body axes, to first order: `∫ Z2 dq`) of the straight
/// joint-space line from `a` to `b`, by composite Simpson with `intervals` intervals.
pub fn straight_net_rotation(
    model: &Model,
    ws: &mut Workspace,
    a: &[f64],
    b: &[f64],
    intervals: usize,
) -> Result<Vector3<f64>, PlanError> {
    let n = a.len();
    let m = 2 * intervals.div_ceil(2).max(1);
    let d: Vec<f64> = (0..n).map(|i| b[i] - a[i]).collect();
    let zeros = vec![0.0; n];
    let mut q = vec![0.0; n];
    let mut total = Vector3::zeros();
    for k in 0..=m {
        let u = k as f64 / m as f64;
        for i in 0..n {
            q[i] = a[i] + u * d[i];
        }
        evaluate(
            model,
            ws,
            JointState {
                q: &q,
                qd: &d,
                qdd: &zeros,
            },
        )?;
        let w = if k == 0 || k == m {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        } / (3.0 * m as f64);
        total += ws.omega_b() * w;
    }
    Ok(total)
}
