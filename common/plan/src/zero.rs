//! Zero-disturbance paths for redundant arms: motion inside `Ker(Z2)` at every instant.
//!
//! - [`joint_goal_path`]: the paper's method (Fig. 12): at every point the direction to the
//!   joint goal `F` is projected onto `Ker(Z2)`, `dq/ds = P(q)(F − q) / |P(q)(F − q)|`,
//!   integrated (Dormand–Prince) until `F` is reached — or until the projection vanishes:
//!   `Ker(Z2)` is not integrable, so a joint goal is in general not reachable this way and the
//!   remaining distance is reported, not hidden.
//! - [`ee_goal_path`]: reaches an inertial end-effector position on the straight line from the
//!   start, `x(s) = x₀ + s (x_g − x₀)`, `s ∈ [0, 1]`, with `q̇ ∈ Ker(Z2)`:
//!   `dq/ds = N (A N)⁺ (x_g − x₀)`, `N` an orthonormal basis of `Ker(Z2)` and `A` the task
//!   Jacobian in inertial axes (spacecraft-held, or generalized for a free-floating
//!   spacecraft). The ODE is integrated with relative tolerance 1e-12 and the end is polished
//!   by Newton steps `Δq = N (A N)⁺ (x_g − x(q))` (each inside `Ker(Z2)`).

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_map::ode::{Dopri5, Tolerances};
use edm_model::Model;
use nalgebra::{DVector, Vector3};
use serde::Serialize;

use crate::ee::{EeKinematics, EeTask, min_norm_solve};
use crate::error::PlanError;
use crate::path::{OdePath, Rhs, dist};

/// Tolerances of the zero-disturbance ODEs.
pub const ZERO_TOL: Tolerances = Tolerances {
    rtol: 1e-12,
    atol: 1e-14,
    h_max: 0.02,
    h_min: 1e-14,
};

/// Outcome of the paper's joint-goal method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointGoalReport {
    /// Arc length of the path (rad).
    pub length_rad: f64,
    /// `|q_end − F|` (rad): 0 if reached, else where the projected direction vanished.
    pub goal_error_rad: f64,
    pub reached: bool,
}

/// The paper's projected-direction path from `from` towards the joint goal `to`.
pub fn joint_goal_path<'m>(
    model: &'m Model,
    from: &[f64],
    to: &[f64],
) -> Result<(OdePath<Rhs<'m>>, JointGoalReport), PlanError> {
    let n = model.dof();
    if from.len() != n || to.len() != n {
        return Err(PlanError::WrongLength {
            what: "configuration",
            expected: n,
            got: from.len().min(to.len()),
        });
    }
    let goal = to.to_vec();
    let mut ws = Workspace::new(model);
    let zeros = vec![0.0; n];
    // |P e| / |e| below this counts as stalled (the goal lies across Ker).
    const STALL: f64 = 1e-3;
    let mut rhs = move |q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
        evaluate(
            model,
            &mut ws,
            JointState {
                q,
                qd: &zeros,
                qdd: &zeros,
            },
        )?;
        let nb = ws.null_basis();
        let e = DVector::from_iterator(n, (0..n).map(|i| goal[i] - q[i]));
        let p = nb * (nb.transpose() * &e);
        let norm = p.norm();
        if norm <= STALL * e.norm() || norm == 0.0 {
            return Err(PlanError::IntegrationFailed { s: f64::NAN });
        }
        for i in 0..n {
            dq[i] = p[i] / norm;
        }
        Ok(())
    };
    // Pass 1: find where the path gets closest to the goal.
    let mut ode = Dopri5::new(n);
    let mut y = from.to_vec();
    let mut s = 0.0;
    let mut h: f64 = 1e-3;
    let mut best = (dist(&y, to), 0.0);
    let max_len = 10.0 * dist(from, to) + 1e-9;
    let mut f = |_s: f64, y: &[f64], dy: &mut [f64]| rhs(y, dy);
    while s < max_len && best.0 > 1e-10 {
        // Never step past the goal: the step is at most the remaining distance.
        let step = h.min(ZERO_TOL.h_max).min(0.5 * dist(&y, to).max(1e-12));
        let err = match ode.try_step(&mut f, s, &y, step, &ZERO_TOL) {
            Ok(e) => e,
            Err(PlanError::IntegrationFailed { .. }) => break,
            Err(e) => return Err(e),
        };
        if err > 1.0 {
            h = edm_map::ode::next_step(step, err, &ZERO_TOL);
            if h < ZERO_TOL.h_min {
                break;
            }
            continue;
        }
        y.copy_from_slice(ode.y_new());
        s += step;
        let d = dist(&y, to);
        if d < best.0 {
            best = (d, s);
        } else if d > best.0 + 1e-9 {
            break;
        }
        h = edm_map::ode::next_step(step, err, &ZERO_TOL);
    }
    let report = JointGoalReport {
        length_rad: best.1,
        goal_error_rad: best.0,
        reached: best.0 <= 1e-6,
    };
    Ok((
        OdePath {
            start: from.to_vec(),
            length: best.1,
            rhs: Box::new(rhs),
            tol: ZERO_TOL,
            finish: None,
        },
        report,
    ))
}

/// Outcome of the end-effector method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EeGoalReport {
    /// Start and goal end-effector positions, inertial (m).
    pub start_n: [f64; 3],
    pub goal_n: [f64; 3],
    /// `|x(q_end) − x_g|` after the Newton polish (m).
    pub ee_error_m: f64,
    /// Size of the Newton correction applied to the last sample (rad).
    pub polish_rad: f64,
    /// Smallest singular value of `A N` met along the path (a margin to singularity).
    pub min_task_sigma: f64,
}

/// The zero-disturbance path to an inertial end-effector goal.
pub fn ee_goal_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
) -> Result<(OdePath<Rhs<'m>>, EeGoalReport), PlanError> {
    let n = model.dof();
    if from.len() != n {
        return Err(PlanError::WrongLength {
            what: "configuration",
            expected: n,
            got: from.len(),
        });
    }
    let dims = task.dims;
    let mut kin = EeKinematics::new(model, task, from)?;
    let x0 = kin.position_n(from)?;
    let d = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i] - x0[i]));
    // dq/ds = N (A N)⁺ d
    let mut min_sigma = f64::INFINITY;
    let direction = |kin: &mut EeKinematics<'m>,
                     q: &[f64],
                     d: &DVector<f64>,
                     min_sigma: &mut f64|
     -> Result<DVector<f64>, PlanError> {
        let (a, nb) = kin.task_and_null(q)?;
        let m = &a * &nb;
        let (w, smin) = min_norm_solve(&m, d);
        *min_sigma = min_sigma.min(smin);
        if smin < 1e-9 {
            return Err(PlanError::SingularTask {
                q: q.to_vec(),
                sigma_min: smin,
            });
        }
        Ok(nb * w)
    };
    // Integrate once to the end for the polish (the sampling pass repeats the same steps).
    let mut ode = Dopri5::new(n);
    let mut y = from.to_vec();
    {
        let mut f = |_s: f64, q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
            let v = direction(&mut kin, q, &d, &mut min_sigma)?;
            dq.copy_from_slice(v.as_slice());
            Ok(())
        };
        ode.integrate_to(&mut f, 0.0, &mut y, 1.0, 1e-3, &ZERO_TOL)?
            .ok_or(PlanError::IntegrationFailed { s: 0.0 })?;
    }
    let end = y.clone();
    for _ in 0..10 {
        let x = kin.position_n(&y)?;
        let e = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i] - x[i]));
        if e.norm() < 1e-13 {
            break;
        }
        let step = direction(&mut kin, &y, &e, &mut min_sigma)?;
        for i in 0..n {
            y[i] += step[i];
        }
    }
    let x_end = kin.position_n(&y)?;
    let report = EeGoalReport {
        start_n: [x0.x, x0.y, x0.z],
        goal_n: [goal_n.x, goal_n.y, goal_n.z],
        ee_error_m: (0..dims)
            .map(|i| (x_end[i] - goal_n[i]).powi(2))
            .sum::<f64>()
            .sqrt(),
        polish_rad: dist(&end, &y),
        min_task_sigma: min_sigma,
    };
    let mut ms = f64::INFINITY;
    let rhs = move |q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
        let v = direction(&mut kin, q, &d, &mut ms)?;
        dq.copy_from_slice(v.as_slice());
        Ok(())
    };
    Ok((
        OdePath {
            start: from.to_vec(),
            length: 1.0,
            rhs: Box::new(rhs),
            tol: ZERO_TOL,
            finish: Some(y),
        },
        report,
    ))
}
