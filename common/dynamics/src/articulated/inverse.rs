//! Hybrid dynamics of the floating base with the arm's motion given, O(n): the joint
//! accelerations `q̈` are imposed, the spacecraft's acceleration and the joint efforts are
//! the unknowns (Featherstone's floating-base inverse dynamics, in the one frame of
//! [`super::forward`]).
//!
//! Steps 2's inertias and 3's factor depend on `q` only ([`hybrid_prepare`]); the rest
//! ([`hybrid_solve`]) is repeated for each `(ν, q̈, load)` at that `q`. It splits again:
//! steps 1–2's forces depend on `(ν, q̈)` only ([`hybrid_motion`]), the load enters only
//! step 3 ([`hybrid_load`], one 6×6 solve and a product per joint), so a second load at the
//! same state costs little.
//!
//! 1. Outward with the spacecraft held (`a'_0 = 0`): `v_i = v_λ + S_j q̇_j`,
//!    `a'_i = a'_λ + v_λ × S_j q̇_j + S_j q̈_j`, `f_i = I_i a'_i + v_i ×* I_i v_i`.
//! 2. Inward: composite inertias `Iᶜ_λ += Iᶜ_i` and forces `F_λ += F_i` (rigid-body sums:
//!    one frame, no transform), `F_0 = v_0 ×* I_0 v_0 − w_b + Σ`.
//! 3. `(Iᶜ_0 − diag(0, J_removed)) a_0 = −F_0` (6×6 Cholesky) — the first six rows of
//!    `H ν̇ + C ν = [w_b; τ]`, since `Iᶜ_0 = A` and `F_0 + w_b = B q̈ + C_b`;
//!    then `τ_j = S_jᵀ (F_i + Iᶜ_i a_0)` (`= Bᵀ a_0 + D q̈ + C_q`: every body's acceleration
//!    is `a'_i + a_0` in this frame).

use edm_model::Model;
use multiversion::multiversion;
use nalgebra::{Matrix3, Vector6};

use super::spatial6::{
    axpy6, cholesky6, cholesky6_solve, cross_force, cross_motion, dot6, rigid_add, rigid_matrix,
    rigid_mul, twist6,
};
use super::{BaseLoad, check_nu, wrench6};
use crate::arith::{Fma, Fused, Separate};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_dispatch;
use crate::workspace::Workspace;
use multiversion::target::match_target;

/// The spacecraft's acceleration and the joint efforts for joint positions `q`, velocities
/// `nu = [v_b (m/s), ω_b (rad/s), q̇]`, imposed joint accelerations `qdd` and the
/// spacecraft's `load`: [`hybrid_prepare`] then [`hybrid_solve`]. Results:
/// [`Workspace::fd_nu_dot`] (`[v̇_b; ω̇_b; qdd]`), [`Workspace::fd_effort`] and the momentum
/// accessors. Allocation-free.
pub fn inverse_dynamics(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
    qdd: &[f64],
    load: &BaseLoad,
) -> Result<(), KernelError> {
    hybrid_prepare(model, ws, q, &load.removed_inertia_b)?;
    hybrid_solve(model, ws, nu, qdd, &load.wrench_b)
}

/// The `q` part of [`inverse_dynamics`] (steps 2's inertias and 3's factor): forward
/// kinematics, the composite inertias and the factor of `Iᶜ_0 − diag(0, J_removed)`;
/// `removed_inertia_b` in kg·m², body axes.
pub fn hybrid_prepare(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    removed_inertia_b: &Matrix3<f64>,
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    check_vector("removed inertia", removed_inertia_b.as_slice(), 9)?;
    ws.fd.articulated = false;
    ws.fd.hybrid_prepared = false;
    ws.fd.hybrid_moved = false;
    forward_kinematics_dispatch(ws, q);
    prepare_dispatch(ws, removed_inertia_b)?;
    ws.fd.hybrid_prepared = true;
    Ok(())
}

/// The `(ν, q̈, load)` part of [`inverse_dynamics`], after [`hybrid_prepare`] on this
/// workspace: `nu` as there, `qdd` the imposed joint accelerations, `wrench_b` the wrench on
/// the spacecraft at its frame origin (body axes, N and N·m). [`hybrid_motion`] then
/// [`hybrid_load`].
pub fn hybrid_solve(
    model: &Model,
    ws: &mut Workspace,
    nu: &[f64],
    qdd: &[f64],
    wrench_b: &crate::spatial::Wrench,
) -> Result<(), KernelError> {
    hybrid_motion(model, ws, nu, qdd)?;
    hybrid_load(model, ws, wrench_b)
}

/// The `(ν, q̈)` part of [`hybrid_solve`], after [`hybrid_prepare`]: every body's velocity
/// and acceleration with the spacecraft held, the forces they need summed inward, and the
/// momentum and energy accessors. Load-independent: [`hybrid_load`] may follow it any number
/// of times.
pub fn hybrid_motion(
    model: &Model,
    ws: &mut Workspace,
    nu: &[f64],
    qdd: &[f64],
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_nu(nu, ws.n)?;
    check_vector("qdd", qdd, ws.n)?;
    if !ws.fd.hybrid_prepared {
        return Err(KernelError::NotPrepared);
    }
    ws.fd.hybrid_moved = false;
    motion_dispatch(ws, nu, qdd);
    ws.fd.hybrid_moved = true;
    Ok(())
}

/// The load part of [`hybrid_solve`], after [`hybrid_motion`] on this workspace: the
/// spacecraft's acceleration and the joint efforts under `wrench_b` (body axes, at the
/// spacecraft frame origin, N and N·m).
pub fn hybrid_load(
    model: &Model,
    ws: &mut Workspace,
    wrench_b: &crate::spatial::Wrench,
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    let w = wrench6(wrench_b);
    check_vector("base wrench", w.as_slice(), 6)?;
    if !ws.fd.hybrid_prepared {
        return Err(KernelError::NotPrepared);
    }
    if !ws.fd.hybrid_moved {
        return Err(KernelError::NoHybridMotion);
    }
    load_dispatch(ws, &w);
    Ok(())
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn prepare_dispatch(ws: &mut Workspace, removed: &Matrix3<f64>) -> Result<(), KernelError> {
    match_target! {
        "x86_64+fma" => prepare::<Fused>(ws, removed),
        _ => prepare::<Separate>(ws, removed),
    }
}

#[inline(always)]
fn prepare<F: Fma>(ws: &mut Workspace, removed: &Matrix3<f64>) -> Result<(), KernelError> {
    let n = ws.n;
    let fd = &mut ws.fd;
    for i in 0..=n {
        fd.body[i] = ws.composite[i];
        fd.composite[i] = ws.composite[i];
    }
    for j in 0..n {
        fd.s[j] = twist6(&ws.joint_twist_b[j]);
    }
    for i in (1..=n).rev() {
        let p = ws.parent[i];
        let c = fd.composite[i];
        rigid_add(&mut fd.composite[p], &c);
        fd.coupling[i - 1] = rigid_mul::<F>(&c, &fd.s[i - 1]);
    }
    let mut a_base = rigid_matrix(&fd.composite[0]);
    for r in 0..3 {
        for c in 0..3 {
            a_base[(3 + r, 3 + c)] -= removed[(r, c)];
        }
    }
    fd.hybrid_factor = cholesky6::<F>(&a_base)
        .ok_or(KernelError::ArticulatedInertiaNotPositiveDefinite { body: 0 })?;
    Ok(())
}

/// Steps 1–2 without the load: `pa[i]` the force body i's subtree needs with the
/// spacecraft held (`pa[0]` the spacecraft's, load not included).
#[multiversion(targets("x86_64+avx2+fma"))]
fn motion_dispatch(ws: &mut Workspace, nu: &[f64], qdd: &[f64]) {
    match_target! {
        "x86_64+fma" => motion::<Fused>(ws, nu, qdd),
        _ => motion::<Separate>(ws, nu, qdd),
    }
}

#[inline(always)]
fn motion<F: Fma>(ws: &mut Workspace, nu: &[f64], qdd: &[f64]) {
    let n = ws.n;
    let fd = &mut ws.fd;
    let v0 = Vector6::from_column_slice(&nu[..6]);
    let body0 = fd.body[0];
    let h0 = rigid_mul::<F>(&body0, &v0);
    fd.v[0] = v0;
    fd.a[0] = Vector6::zeros();
    fd.pa[0] = cross_force::<F>(&v0, &h0);
    let mut momentum = h0;
    let mut twice_energy = dot6::<F>(&v0, &h0);
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let s = fd.s[j];
        let vj = s * nu[6 + j];
        let vp = fd.v[p];
        let v = vp + vj;
        let a = axpy6::<F>(qdd[j], &s, &(fd.a[p] + cross_motion::<F>(&vp, &vj)));
        let body = &fd.body[i];
        let h = rigid_mul::<F>(body, &v);
        fd.v[i] = v;
        fd.a[i] = a;
        fd.pa[i] = rigid_mul::<F>(body, &a) + cross_force::<F>(&v, &h);
        fd.nu_dot[6 + j] = qdd[j];
        momentum += h;
        twice_energy += dot6::<F>(&v, &h);
    }
    for i in (1..=n).rev() {
        let p = ws.parent[i];
        let f = fd.pa[i];
        fd.held_effort[i - 1] = dot6::<F>(&fd.s[i - 1], &f);
        fd.pa[p] += f;
    }
    fd.momentum = momentum;
    fd.kinetic_energy = 0.5 * twice_energy;
    fd.base_momentum = rigid_mul::<F>(&fd.composite[0], &v0);
}

/// Step 3: `a_0` from the factor, then the efforts `τ_j = S_jᵀ F_i + (Iᶜ_i S_j)ᵀ a_0`
/// (`Iᶜ_i` symmetric). Reads the motion's results, does not change them.
#[multiversion(targets("x86_64+avx2+fma"))]
fn load_dispatch(ws: &mut Workspace, wrench: &Vector6<f64>) {
    match_target! {
        "x86_64+fma" => load::<Fused>(ws, wrench),
        _ => load::<Separate>(ws, wrench),
    }
}

#[inline(always)]
fn load<F: Fma>(ws: &mut Workspace, wrench: &Vector6<f64>) {
    let n = ws.n;
    let fd = &mut ws.fd;
    let a0 = cholesky6_solve::<F>(&fd.hybrid_factor, &(wrench - fd.pa[0]));
    for r in 0..6 {
        fd.nu_dot[r] = a0[r];
    }
    for j in 0..n {
        fd.effort[j] = fd.held_effort[j] + dot6::<F>(&fd.coupling[j], &a0);
    }
}
