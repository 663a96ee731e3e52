//! Kernel errors: bad inputs and (never expected for a loaded model) numerical failures.

/// Errors of the kernel functions. Inputs are checked before any work is done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KernelError {
    #[error("{what} has {got} values, the model has {expected} joints")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("the workspace was sized for {workspace} joints, the model has {model}")]
    WorkspaceMismatch { workspace: usize, model: usize },
    #[error("the system inertia about the centre of mass is not positive definite")]
    InertiaNotPositiveDefinite,
    #[error("the singular value decomposition of Z2 did not converge in {sweeps} sweeps")]
    SvdDidNotConverge { sweeps: usize },
    #[error("the articulated inertia at body {body} is not positive definite")]
    ArticulatedInertiaNotPositiveDefinite { body: usize },
    #[error("accelerations asked for before articulate on this workspace")]
    NotArticulated,
    #[error("hybrid_solve asked for before hybrid_prepare on this workspace")]
    NotPrepared,
    #[error("hybrid_load asked for before hybrid_motion on this workspace")]
    NoHybridMotion,
    #[error("frame index {0} is out of range")]
    UnknownFrame(usize),
}

/// Checks a joint vector's length and that every value is finite.
pub(crate) fn check_vector(what: &'static str, v: &[f64], n: usize) -> Result<(), KernelError> {
    if v.len() != n {
        return Err(KernelError::WrongLength {
            what,
            expected: n,
            got: v.len(),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(KernelError::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}
