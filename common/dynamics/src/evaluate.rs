//! The per-cycle evaluation: everything the disturbance service needs, no heap allocation.

use edm_model::Model;

use crate::arith::{Fma, Fused, Separate};
use crate::disturbance::disturbance_matrix_unchecked;
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_pass_with_rates;
use crate::momentum::momentum_blocks_unchecked;
use crate::wheel::wheel_terms_unchecked;
use crate::workspace::Workspace;

/// Joint positions (rad or m), rates (/s) and accelerations (/s²), in the model's joint order.
#[derive(Debug, Clone, Copy)]
pub struct JointState<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
}

/// Computes `A`, `B`, `Z`, `Z2`, the SVD, rank, nullity and null basis of `Z2`, `ω_b`,
/// `h_w,b` and `τ_w,b` for one joint state. Inputs are checked first (length, finiteness);
/// on error the workspace results are unspecified.
pub fn evaluate(
    model: &Model,
    ws: &mut Workspace,
    state: JointState<'_>,
) -> Result<(), KernelError> {
    check_inputs(model, ws, &state)?;
    passes(ws, state)
}

/// [`evaluate`] on the baseline path (a multiply and an add, two roundings) whatever the
/// CPU: the path a machine without AVX2 + FMA takes, selectable on one that has them so a
/// test can check it there (`tests/kernel_paths.rs`). Not for production use: [`evaluate`]
/// picks the faster path by itself.
#[doc(hidden)]
pub fn evaluate_baseline(
    model: &Model,
    ws: &mut Workspace,
    state: JointState<'_>,
) -> Result<(), KernelError> {
    check_inputs(model, ws, &state)?;
    passes_with::<Separate>(ws, state)
}

/// The checks both paths make first: the workspace is the model's, every vector has the
/// model's length and is finite.
fn check_inputs(model: &Model, ws: &Workspace, state: &JointState<'_>) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", state.q, ws.n)?;
    check_vector("qd", state.qd, ws.n)?;
    check_vector("qdd", state.qdd, ws.n)
}

/// The passes, compiled twice: for the baseline x86-64 CPU and, chosen once at run time
/// when the CPU has them, for AVX2 + FMA (VEX encoding and fused multiply-adds, see
/// [`crate::arith`]). The passes are `#[inline(always)]` so each version contains them all.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn passes(ws: &mut Workspace, state: JointState<'_>) -> Result<(), KernelError> {
    multiversion::target::match_target! {
        "x86_64+fma" => passes_with::<Fused>(ws, state),
        _ => passes_with::<Separate>(ws, state),
    }
}

#[inline(always)]
fn passes_with<F: Fma>(ws: &mut Workspace, state: JointState<'_>) -> Result<(), KernelError> {
    let sums = forward_pass_with_rates::<F>(ws, state.q, state.qd, state.qdd);
    momentum_blocks_unchecked::<F>(ws);
    disturbance_matrix_unchecked::<F>(ws)?;
    ws.svd.decompose::<F>(&ws.z)?;
    wheel_terms_unchecked::<F>(ws, state.qd, &sums);
    Ok(())
}
