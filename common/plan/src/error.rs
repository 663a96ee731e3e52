//! Errors of the planner.

use edm_dynamics::KernelError;
use edm_map::MapError;

/// Everything that can go wrong while planning.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("the dynamics kernel failed: {0}")]
    Kernel(#[from] KernelError),
    #[error("map: {0}")]
    Map(#[from] MapError),
    #[error("{what} has {got} values, expected {expected}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{0} must be finite and positive")]
    NotPositive(&'static str),
    #[error("method '{method}' needs {needs}")]
    Unsupported { method: &'static str, needs: String },
    #[error("frame index {0} is out of range")]
    UnknownFrame(usize),
    #[error("inverse kinematics did not reach {target:?} (error {error_m:.3e} m)")]
    IkFailed { target: Vec<f64>, error_m: f64 },
    #[error(
        "the end-effector task is singular inside Ker(Z2) at q = {q:?} (smallest singular \
         value {sigma_min:.3e})"
    )]
    SingularTask { q: Vec<f64>, sigma_min: f64 },
    #[error("the path integration failed near s = {s:.6} (step below minimum)")]
    IntegrationFailed { s: f64 },
    #[error("no spacecraft rotation puts the goal on the start's zero-disturbance line")]
    NoRelocation,
    #[error("the grid search found no path")]
    NoGraphPath,
}
