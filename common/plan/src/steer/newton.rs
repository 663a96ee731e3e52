//! Newton's method on the control coefficients, directly and by continuation over
//! intermediate goals.

use edm_model::Model;
use nalgebra::{DMatrix, DVector};

use super::options::{AttemptOutcome, EeSteerOptions};
use super::task::Task;
use crate::error::PlanError;
use crate::horizontal::{
    Controls, HorizontalField, SensitiveFlow, flow_nodes, flow_with_sensitivity,
};

/// Joint-position limits narrowed by a margin (rad or m), per joint; `None` if unlimited.
pub(super) struct Band {
    limits: Vec<Option<(f64, f64)>>,
}

impl Band {
    pub(super) fn new(model: &Model, margin: f64) -> Band {
        Band {
            limits: model
                .joints()
                .iter()
                .map(|j| {
                    j.limits.position.map(|(lo, hi)| {
                        let m = margin.min(0.25 * (hi - lo));
                        (lo + m, hi - m)
                    })
                })
                .collect(),
        }
    }

    /// Σ over joints of how far the nodes leave the band (rad or m).
    fn violation(&self, nodes: &[Vec<f64>]) -> f64 {
        let mut total = 0.0;
        for (j, lim) in self.limits.iter().enumerate() {
            if let Some((lo, hi)) = lim {
                let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
                for q in nodes {
                    top = top.max(q[j]);
                    bottom = bottom.min(q[j]);
                }
                total += (top - hi).max(0.0) + (lo - bottom).max(0.0);
            }
        }
        total
    }

    /// Linearised constraints that pull every excursion out of the band back to its edge:
    /// for each joint and each run of nodes beyond an edge, the node furthest out gives the
    /// row `∂q_ij/∂c` and the target change `edge − q_ij`.
    fn pull_back(&self, flow: &SensitiveFlow) -> Vec<(Vec<f64>, f64)> {
        let mut rows = Vec::new();
        for (j, lim) in self.limits.iter().enumerate() {
            let Some((lo, hi)) = *lim else { continue };
            for (edge, above) in [(hi, true), (lo, false)] {
                let beyond = |v: f64| if above { v - edge } else { edge - v };
                let mut run: Option<(usize, f64)> = None;
                for (i, q) in flow.nodes.iter().enumerate() {
                    let b = beyond(q[j]);
                    if b > 0.0 {
                        if run.is_none_or(|(_, best)| b > best) {
                            run = Some((i, b));
                        }
                    } else if let Some((k, _)) = run.take() {
                        rows.push((
                            flow.sens[k].row(j).iter().copied().collect(),
                            edge - flow.nodes[k][j],
                        ));
                    }
                }
                if let Some((k, _)) = run {
                    rows.push((
                        flow.sens[k].row(j).iter().copied().collect(),
                        edge - flow.nodes[k][j],
                    ));
                }
            }
        }
        rows
    }
}

/// Newton from one initial control. Returns the converged control, iterations, the
/// end-effector error and the outcome.
#[allow(clippy::too_many_arguments)]
pub(super) fn newton(
    field: &mut HorizontalField<'_>,
    task: &mut Task<'_>,
    band: &Band,
    q0: &[f64],
    goal: &DVector<f64>,
    mut c: Controls,
    steps: usize,
    opts: &EeSteerOptions,
) -> Result<(Controls, usize, f64, AttemptOutcome), PlanError> {
    // Merit: end-effector error (m) + band violation (rad).
    let merit = |field: &mut HorizontalField<'_>,
                 task: &mut Task<'_>,
                 c: &Controls|
     -> Result<(f64, f64), PlanError> {
        let nodes = flow_nodes(field, c, q0, steps)?;
        let end = nodes.last().map_or(q0, Vec::as_slice);
        Ok(((task.position(end)? - goal).norm(), band.violation(&nodes)))
    };
    let mut err = f64::INFINITY;
    let mut viol = 0.0;
    for it in 0..opts.max_iterations {
        let flow = flow_with_sensitivity(field, &c, q0, steps)?;
        let Some(sens) = flow.end_sensitivity() else {
            return Ok((c, it, err, AttemptOutcome::Failed));
        };
        let r = task.position(flow.end())? - goal;
        err = r.norm();
        viol = band.violation(&flow.nodes);
        if err <= opts.tolerance_m && viol == 0.0 {
            return Ok((c, it, err, AttemptOutcome::Accepted));
        }
        let g = task.jacobian(flow.end())? * sens;
        let pulls = band.pull_back(&flow);
        let rows = task.dims + pulls.len();
        let p = g.ncols();
        let mut a = DMatrix::zeros(rows, p);
        let mut rhs = DVector::zeros(rows);
        a.rows_mut(0, task.dims).copy_from(&g);
        rhs.rows_mut(0, task.dims).copy_from(&(-&r));
        for (k, (row, target)) in pulls.iter().enumerate() {
            for (col, v) in row.iter().enumerate() {
                a[(task.dims + k, col)] = *v;
            }
            rhs[task.dims + k] = *target;
        }
        let aat = &a * a.transpose();
        let scale = aat.trace().max(1e-300);
        let Some(chol) = (aat + DMatrix::identity(rows, rows) * (1e-12 * scale)).cholesky() else {
            return Ok((c, it, err, AttemptOutcome::Singular));
        };
        let mut step = a.transpose() * chol.solve(&rhs);
        if !step.iter().all(|v| v.is_finite()) {
            return Ok((c, it, err, AttemptOutcome::Singular));
        }
        let len = step.norm();
        if len > opts.max_step {
            step *= opts.max_step / len;
        }
        let current = err + viol;
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let mut trial = c.clone();
            for (t, d) in trial.c.iter_mut().zip(step.iter()) {
                *t += alpha * d;
            }
            match merit(field, task, &trial) {
                Ok((e, v))
                    if e + v < current * (1.0 - 1e-4 * alpha)
                        || (e <= opts.tolerance_m && v == 0.0) =>
                {
                    c = trial;
                    accepted = true;
                    break;
                }
                Ok(_) | Err(PlanError::IntegrationFailed { .. }) => alpha *= 0.5,
                Err(e) => return Err(e),
            }
        }
        if !accepted {
            let outcome = if err <= opts.accept_m && viol == 0.0 {
                AttemptOutcome::Accepted
            } else if viol > 0.0 {
                AttemptOutcome::JointLimit
            } else {
                AttemptOutcome::NotConverged
            };
            return Ok((c, it + 1, err, outcome));
        }
    }
    let (e, v) = merit(field, task, &c)?;
    let outcome = if e <= opts.accept_m && v == 0.0 {
        AttemptOutcome::Accepted
    } else if v > 0.0 {
        AttemptOutcome::JointLimit
    } else {
        AttemptOutcome::NotConverged
    };
    let _ = viol;
    Ok((c, opts.max_iterations, e, outcome))
}

/// The intermediate goal at fraction `u` from `x0` to `goal`: on the straight line, or (with
/// a `pivot`) on the arc about it — radius interpolated linearly, direction by the angle in
/// the plane (2 axes) or by spherical interpolation (3 axes; the line if the directions are
/// nearly opposite).
pub(super) fn stage_goal(
    x0: &DVector<f64>,
    goal: &DVector<f64>,
    pivot: Option<&DVector<f64>>,
    u: f64,
) -> DVector<f64> {
    let line = x0 + (goal - x0) * u;
    let Some(p) = pivot else { return line };
    let (a, b) = (x0 - p, goal - p);
    let (ra, rb) = (a.norm(), b.norm());
    if ra < 1e-9 || rb < 1e-9 {
        return line;
    }
    let r = (1.0 - u) * ra + u * rb;
    if a.len() == 2 {
        let (ta, tb) = (a[1].atan2(a[0]), b[1].atan2(b[0]));
        let mut d = tb - ta;
        d -= (2.0 * std::f64::consts::PI) * (d / (2.0 * std::f64::consts::PI)).round();
        let t = ta + u * d;
        return p + DVector::from_vec(vec![r * t.cos(), r * t.sin()]);
    }
    let (ua, ub) = (a / ra, b / rb);
    let cos = ua.dot(&ub).clamp(-1.0, 1.0);
    let th = cos.acos();
    if !(1e-9..=std::f64::consts::PI - 1e-3).contains(&th) {
        return line;
    }
    let dir = (ua * ((1.0 - u) * th).sin() + ub * (u * th).sin()) / th.sin();
    p + dir * r
}

/// Newton on intermediate goals at `u = k/S`, `k = 1..S` ([`stage_goal`]), each from the
/// previous solution.
#[allow(clippy::too_many_arguments)]
pub(super) fn continuation(
    field: &mut HorizontalField<'_>,
    task: &mut Task<'_>,
    band: &Band,
    q0: &[f64],
    x0: &DVector<f64>,
    goal: &DVector<f64>,
    pivot: Option<&DVector<f64>>,
    mut c: Controls,
    steps: usize,
    stages: usize,
    opts: &EeSteerOptions,
) -> Result<(Controls, usize, f64, AttemptOutcome), PlanError> {
    let stages = stages.max(1);
    let mut total = 0;
    // Intermediate goals need only be near: Newton stops at a loose tolerance there.
    let loose = EeSteerOptions {
        tolerance_m: opts.stage_tolerance_m.max(opts.tolerance_m),
        accept_m: opts.stage_tolerance_m.max(opts.accept_m),
        ..opts.clone()
    };
    for k in 1..=stages {
        let target = stage_goal(x0, goal, pivot, k as f64 / stages as f64);
        let o = if k == stages { opts } else { &loose };
        let (next, it, err, outcome) = newton(field, task, band, q0, &target, c, steps, o)?;
        total += it;
        c = next;
        if outcome != AttemptOutcome::Accepted || k == stages {
            return Ok((c, total, err, outcome));
        }
    }
    Ok((c, total, f64::INFINITY, AttemptOutcome::NotConverged))
}
