//! Independent checks of a converged candidate: joint limits and the flow's endpoint by an
//! adaptive integrator.

use edm_model::Model;
use edm_numeric::ode::{Dopri5, Tolerances};

use crate::error::PlanError;
use crate::horizontal::{Controls, HorizontalField};

pub(super) fn within_limits(model: &Model, nodes: &[Vec<f64>]) -> bool {
    nodes.iter().all(|q| {
        model.joints().iter().zip(q).all(|(j, v)| {
            j.limits
                .position
                .is_none_or(|(lo, hi)| *v >= lo && *v <= hi)
        })
    })
}

/// The endpoint of the control's flow by Dormand–Prince (rtol 1e-12): an integrator
/// independent of the RK4 grid.
pub(super) fn dopri_endpoint(
    field: &mut HorizontalField<'_>,
    controls: &Controls,
    q0: &[f64],
) -> Result<Vec<f64>, PlanError> {
    let n = q0.len();
    let tol = Tolerances {
        rtol: 1e-12,
        atol: 1e-14,
        h_max: 0.05,
        h_min: 1e-12,
    };
    let mut phi = vec![0.0; controls.k];
    let mut w = vec![0.0; n];
    let mut f = |s: f64, q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
        controls.eval(s, &mut phi, &mut w);
        field.project(q, &w, dq)
    };
    let mut ode = Dopri5::new(n);
    let mut y = q0.to_vec();
    ode.integrate_to(&mut f, 0.0, &mut y, 1.0, 1e-2, &tol)?
        .ok_or(PlanError::IntegrationFailed { s: 0.0 })?;
    Ok(y)
}
