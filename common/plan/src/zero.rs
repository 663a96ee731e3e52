//! Zero-disturbance paths for redundant arms: motion inside `Ker(Z2)` at every instant.
//!
//! - [`joint_goal_path`]: the paper's method (Fig. 12): at every point the direction to the
//!   joint goal `F` is projected onto `Ker(Z2)`, `dq/ds = P(q)(F − q) / |P(q)(F − q)|`,
//!   integrated (Dormand–Prince) until `F` is reached — or until the projection vanishes:
//!   `Ker(Z2)` is not integrable, so a joint goal is in general not reachable this way and the
//!   remaining distance is reported, not hidden.
//! - [`ee_goal_path`] (re-exported from [`crate::steer`]): reaches an inertial end-effector
//!   goal, spacecraft held or free floating, by Newton's method on the space of horizontal
//!   paths — the goal configuration on the goal locus is found with the path, and no
//!   straight end-effector line is imposed (see [`crate::steer`] for why and how).

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_numeric::ode::{Dopri5, Tolerances};
use nalgebra::DVector;
use serde::Serialize;

use crate::error::PlanError;
use crate::path::{OdePath, Rhs, dist};

pub use crate::steer::{EeGoalReport, EePath, EeSteerOptions, ee_goal_path, ee_goal_path_with};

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
            h = edm_numeric::ode::next_step(step, err, &ZERO_TOL);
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
        h = edm_numeric::ode::next_step(step, err, &ZERO_TOL);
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
