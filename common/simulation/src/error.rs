//! Simulator errors.

use edm_dynamics::KernelError;
use edm_wheels::ClusterError;

use crate::trajectory::TrajectoryError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("simulator config: {0}")]
    Config(String),
    #[error("simulator config: {key} must be {rule} (got {value})")]
    BadValue {
        key: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error(transparent)]
    Wheels(#[from] ClusterError),
    #[error("the dynamics kernel failed")]
    Kernel(#[from] KernelError),
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    #[error("{what} has {got} values, expected {expected}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what}[{index}] is not finite")]
    NonFinite { what: &'static str, index: usize },
    #[error(
        "the new arm motion starts {jump:e} (rad or m) away from joint '{joint}''s present position; \
         a prescribed motion must be continuous"
    )]
    Discontinuous { joint: String, jump: f64 },
    #[error("control mode '{0}' has no reaction wheels")]
    NoWheels(&'static str),
    #[error("the spacecraft inertia with the rotors' spin removed is not positive definite")]
    SingularDynamics,
    #[error(
        "the state became non-finite at t = {time_s} s (the step is too large or the inputs diverge)"
    )]
    Diverged { time_s: f64 },
}
