//! Errors of the planner.

use edm_dynamics::KernelError;
use edm_lines::LineError;

/// Everything that can go wrong while planning.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("the dynamics kernel failed")]
    Kernel(#[from] KernelError),
    #[error("tracing a zero-disturbance line")]
    Lines(#[from] LineError),
    #[error("{what} has {got} values, expected {expected}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{0} must be finite and positive")]
    NotPositive(&'static str),
    #[error(
        "a duration of {duration_s:e} s sampled every {sample_period_s:e} s needs more than \
         {limit} samples"
    )]
    TooManySamples {
        duration_s: f64,
        sample_period_s: f64,
        limit: usize,
    },
    #[error("method '{method}' needs {needs}")]
    Unsupported { method: &'static str, needs: String },
    #[error("frame index {0} is out of range")]
    UnknownFrame(usize),
    #[error("inverse kinematics did not reach {target:?} (error {error_m:.3e} m)")]
    IkFailed { target: Vec<f64>, error_m: f64 },
    #[error(
        "no zero-disturbance path reaches the end-effector goal {goal_n:?} m: best \
         end-effector error {best_error_m:.3e} m; attempts: {attempts}"
    )]
    ZeroDisturbanceNotFound {
        goal_n: Vec<f64>,
        best_error_m: f64,
        attempts: String,
    },
    #[error(
        "the end-effector goal is {distance_m:.3} m from the shoulder, beyond the arm's reach \
         of {reach_m:.3} m"
    )]
    OutOfReach { distance_m: f64, reach_m: f64 },
    #[error("the end effector is already at the goal (error {error_m:.3e} m): nothing to plan")]
    AlreadyAtGoal { error_m: f64 },
    #[error(
        "the path stops in the middle (joint speed {min_speed:.3e} against a mean of \
         {mean_speed:.3e} per unit s): it cannot be traversed by arc length"
    )]
    Cusp { min_speed: f64, mean_speed: f64 },
    #[error("the path integration failed near s = {s:.6} (step below minimum)")]
    IntegrationFailed { s: f64 },
    #[error("no spacecraft rotation puts the goal on the start's zero-disturbance line")]
    NoRelocation,
    #[error("the grid search found no path")]
    NoGraphPath,
}
