//! Reaction-wheel terms for an attitude held still while the spacecraft may translate
//! (linear momentum zero), DESIGN.md §2.
//!
//! With the spacecraft not rotating, the angular momentum about the system centre of mass is
//! `L = Σᵢ (Iᵢ ωᵢ + mᵢ cᵢ × ċᵢ) − c × Σᵢ mᵢ ċᵢ = K q̇` (body i's inertia `Iᵢ`, angular velocity
//! `ωᵢ`, centre of mass `cᵢ`, all relative to the spacecraft frame; `c` the system centre of
//! mass; the spacecraft's translation drops out about `c`). The wheels must hold
//! `h_w = −L = S Z2 q̇`, and the torque their motors apply is its time derivative, exactly:
//! `τ_w = −(Σᵢ (Iᵢ ω̇ᵢ + ωᵢ × Iᵢ ωᵢ + mᵢ cᵢ × c̈ᵢ) − c × Σᵢ mᵢ c̈ᵢ)`
//! (`d/dt (c × Σ mᵢ ċᵢ) = c × Σ mᵢ c̈ᵢ` because `ċ ∥ Σ mᵢ ċᵢ`). One outward pass gives
//! `ωᵢ, ω̇ᵢ, ċᵢ, c̈ᵢ` from `q, q̇, q̈` — an analytic derivative, no differencing.

use nalgebra::Vector3;

use crate::arith::{Fma, axpy, cross};
use crate::kinematics::RateSums;
use crate::workspace::Workspace;

/// `ω_b = Z2 q̇`, `h_w,b = −K q̇` and `τ_w,b` from the rate sums of
/// [`crate::kinematics::forward_pass_with_rates`]; `Z`, `K` and the system centre of mass are
/// current.
#[inline(always)]
pub(crate) fn wheel_terms_unchecked<F: Fma>(ws: &mut Workspace, qd: &[f64], sums: &RateSums) {
    let mut omega = Vector3::zeros();
    let mut momentum = Vector3::zeros();
    let (z, k) = (ws.z.as_slice(), ws.k.as_slice());
    for (j, &rate) in qd.iter().enumerate().take(ws.n) {
        let zc = Vector3::new(z[6 * j + 3], z[6 * j + 4], z[6 * j + 5]);
        let kc = Vector3::new(k[3 * j], k[3 * j + 1], k[3 * j + 2]);
        omega = axpy::<F>(rate, &zc, &omega);
        momentum = axpy::<F>(-rate, &kc, &momentum);
    }
    ws.omega_b = omega;
    ws.wheel_momentum_b = momentum;
    ws.wheel_torque_b = -(sums.angular - cross::<F>(&ws.system_com_b, &sums.linear));
}

/// Only the feedforward wheel torque `τ_w,b` (N·m, body axes) and the system centre of mass
/// (m, spacecraft frame) for one joint state: the one outward pass of
/// [`crate::evaluate`] and the mass sums, without `A`, `B`, `Z` or the SVD (a simulator's
/// feedforward needs nothing else). Read them with [`Workspace::wheel_torque_b`] and
/// [`Workspace::system_com_b`]; the workspace's other per-cycle results are not updated.
/// Equal to [`crate::evaluate`]'s up to rounding (the mass sums are added in another order).
/// Allocation-free.
pub fn wheel_torque(
    model: &edm_model::Model,
    ws: &mut Workspace,
    state: crate::JointState<'_>,
) -> Result<(), crate::KernelError> {
    ws.check_model(model)?;
    crate::error::check_vector("q", state.q, ws.n)?;
    crate::error::check_vector("qd", state.qd, ws.n)?;
    crate::error::check_vector("qdd", state.qdd, ws.n)?;
    wheel_torque_dispatch(ws, state);
    Ok(())
}

#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn wheel_torque_dispatch(ws: &mut Workspace, state: crate::JointState<'_>) {
    multiversion::target::match_target! {
        "x86_64+fma" => wheel_torque_only::<crate::arith::Fused>(ws, state),
        _ => wheel_torque_only::<crate::arith::Separate>(ws, state),
    }
}

#[inline(always)]
fn wheel_torque_only<F: Fma>(ws: &mut Workspace, state: crate::JointState<'_>) {
    let sums = crate::kinematics::forward_pass_with_rates::<F>(ws, state.q, state.qd, state.qdd);
    let (mut mass, mut first) = (0.0, Vector3::zeros());
    for body in &ws.composite[..=ws.n] {
        mass += body.mass;
        first += body.first_moment;
    }
    ws.system_com_b = first / mass;
    ws.wheel_torque_b = -(sums.angular - cross::<F>(&ws.system_com_b, &sums.linear));
}
