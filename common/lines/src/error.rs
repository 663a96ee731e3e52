//! Errors of zero-disturbance line tracing.

use edm_dynamics::KernelError;

/// What can go wrong while setting up a map slice or tracing a line in it.
#[derive(Debug, thiserror::Error)]
pub enum LineError {
    #[error("the dynamics kernel failed")]
    Kernel(#[from] KernelError),
    #[error("a map spans 2 or 3 distinct joints, got {0:?}")]
    BadJointCount(Vec<usize>),
    #[error("joint index {index} is out of range (the model has {dof} joints)")]
    JointOutOfRange { index: usize, dof: usize },
    #[error("joint {0} is listed twice")]
    DuplicateJoint(usize),
    #[error("the configuration has {got} values, the model has {expected} joints")]
    WrongLength { expected: usize, got: usize },
    #[error("range of axis {axis} is empty or not finite: [{lo}, {hi}]")]
    BadRange { axis: usize, lo: f64, hi: f64 },
    #[error("the point {point:?} lies outside the map")]
    OutsideMap { point: Vec<f64> },
    #[error("Z2 restricted to the map's joints vanishes at {point:?}: no direction is defined")]
    Degenerate { point: Vec<f64> },
}
