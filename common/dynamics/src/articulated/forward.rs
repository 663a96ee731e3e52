//! Forward dynamics by Featherstone's articulated-body algorithm on the floating base, O(n):
//! three passes over the tree instead of building `H` ((6+n)²) and factoring it ((6+n)³).
//!
//! Every spatial quantity is expressed in one frame: the spacecraft frame at the instant of
//! evaluation, about its origin (a frame fixed in inertial space that coincides with the
//! spacecraft frame now). There the joint twists `S_j` are the kernel's
//! (`Workspace::joint_twist_b`), body inertias are those of forward kinematics, and no
//! transform is needed between a body and its parent. The spacecraft's spatial acceleration
//! in that frame equals the time derivative of its body-axes twist (`v × v = 0`), which is
//! `ν̇`'s base part.
//!
//! 1. Outward: `v_i = v_λ + S_j q̇_j`, `c_i = v_λ × S_j q̇_j`, `p_i = v_i ×* I_i v_i`,
//!    `IA_i = I_i` (the spacecraft: `v_0 = [v_b; ω_b]`, `IA_0 = I_0 − diag(0, J_removed)`,
//!    `p_0 = v_0 ×* I_0 v_0` with the locked inertia).
//! 2. Inward: `U_j = IA_i S_j`, `D_j = S_jᵀ U_j`, `Ia_i = IA_i − U_j U_jᵀ / D_j`,
//!    `IA_λ += Ia_i`; the bias `pA_λ += pA_i + Ia_i c_i + U_j u_j / D_j` with
//!    `u_j = τ_j − S_jᵀ pA_i` (and `pA_0 = p_0 − w_b`, `w_b` the load on the spacecraft).
//! 3. `a_0 = −IA_0⁻¹ pA_0`; outward `q̈_j = (u_j − U_jᵀ (a_λ + c_i)) / D_j`,
//!    `a_i = a_λ + c_i + S_j q̈_j`.
//!
//! Steps 1–2 without the bias ([`articulate`]) depend on `(q, ν)` only; the solve with
//! efforts and load ([`accelerations`]) is a few multiply-adds per joint, so a second load
//! at the same state costs little.

use edm_model::Model;
use multiversion::multiversion;
use nalgebra::{Matrix3, Vector6};

use super::spatial6::{
    add_assign6, axpy6, cholesky6, cholesky6_solve, cross_force, cross_motion, dot6, mul6,
    rigid_add, rigid_matrix, rigid_mul, sub_outer6, twist6,
};
use super::{BaseLoad, check_nu, wrench6};
use crate::arith::{Fma, Fused, Separate};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_dispatch;
use crate::workspace::Workspace;
use multiversion::target::match_target;

/// `ν̇` for joint positions `q`, velocities `nu = [v_b (m/s), ω_b (rad/s), q̇]`, joint efforts
/// `tau` (N·m or N) and the spacecraft's `load`: solves
/// `(H − diag(0, J_removed, 0)) ν̇ = [w_b; τ] − C(q, ν) ν`. Results in
/// [`Workspace::fd_nu_dot`] and the momentum accessors. Allocation-free.
pub fn forward_dynamics(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
    tau: &[f64],
    load: &BaseLoad,
) -> Result<(), KernelError> {
    articulate(model, ws, q, nu, &load.removed_inertia_b)?;
    accelerations(model, ws, tau, &load.wrench_b)
}

/// The `(q, ν)` part of [`forward_dynamics`]: forward kinematics, velocities, articulated
/// inertias and the factor of the spacecraft's; also the momentum and energy accessors.
/// `removed_inertia_b` (kg·m², body axes) is taken off the spacecraft's rotational inertia
/// (the rotors' spin inertia `G J Gᵀ`; zero without rotors).
pub fn articulate(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
    removed_inertia_b: &Matrix3<f64>,
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    check_nu(nu, ws.n)?;
    check_vector("removed inertia", removed_inertia_b.as_slice(), 9)?;
    ws.fd.articulated = false;
    ws.fd.hybrid_prepared = false;
    forward_kinematics_dispatch(ws, q);
    articulate_dispatch(ws, nu, removed_inertia_b)?;
    ws.fd.articulated = true;
    Ok(())
}

/// The efforts-and-load part of [`forward_dynamics`], after [`articulate`] on this
/// workspace: `tau` (N·m or N), `wrench_b` the wrench on the spacecraft at its frame origin
/// (body axes, N and N·m) — jets, the rotors' reaction and gyroscopic coupling.
pub fn accelerations(
    model: &Model,
    ws: &mut Workspace,
    tau: &[f64],
    wrench_b: &crate::spatial::Wrench,
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("tau", tau, ws.n)?;
    let w = wrench6(wrench_b);
    check_vector("base wrench", w.as_slice(), 6)?;
    if !ws.fd.articulated {
        return Err(KernelError::NotArticulated);
    }
    accelerations_dispatch(ws, tau, &w);
    Ok(())
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn articulate_dispatch(
    ws: &mut Workspace,
    nu: &[f64],
    removed: &Matrix3<f64>,
) -> Result<(), KernelError> {
    match_target! {
        "x86_64+fma" => articulate_passes::<Fused>(ws, nu, removed),
        _ => articulate_passes::<Separate>(ws, nu, removed),
    }
}

#[inline(always)]
fn articulate_passes<F: Fma>(
    ws: &mut Workspace,
    nu: &[f64],
    removed: &Matrix3<f64>,
) -> Result<(), KernelError> {
    let n = ws.n;
    let fd = &mut ws.fd;
    let v0 = Vector6::from_column_slice(&nu[..6]);
    let body0 = ws.composite[0];
    let h0 = rigid_mul::<F>(&body0, &v0);
    fd.v[0] = v0;
    fd.p[0] = cross_force::<F>(&v0, &h0);
    fd.a[0] = Vector6::zeros();
    let mut momentum = h0;
    let mut twice_energy = dot6::<F>(&v0, &h0);
    let mut total = body0;
    let mut ia0 = rigid_matrix(&body0);
    for r in 0..3 {
        for c in 0..3 {
            ia0[(3 + r, 3 + c)] -= removed[(r, c)];
        }
    }
    fd.ia[0] = ia0;
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let s = twist6(&ws.joint_twist_b[j]);
        let vj = s * nu[6 + j];
        let vp = fd.v[p];
        let v = vp + vj;
        let body = &ws.composite[i];
        let h = rigid_mul::<F>(body, &v);
        fd.s[j] = s;
        fd.v[i] = v;
        fd.c[i] = cross_motion::<F>(&vp, &vj);
        fd.p[i] = cross_force::<F>(&v, &h);
        fd.ia[i] = rigid_matrix(body);
        momentum += h;
        twice_energy += dot6::<F>(&v, &h);
        rigid_add(&mut total, body);
    }
    fd.momentum = momentum;
    fd.kinetic_energy = 0.5 * twice_energy;
    fd.base_momentum = rigid_mul::<F>(&total, &v0);
    fd.composite[0] = total;
    for i in (1..=n).rev() {
        let j = i - 1;
        let p = ws.parent[i];
        let s = fd.s[j];
        let mut ia = fd.ia[i];
        let u = mul6::<F>(&ia, &s);
        let d = dot6::<F>(&s, &u);
        if !(d > 0.0 && d.is_finite()) {
            return Err(KernelError::ArticulatedInertiaNotPositiveDefinite { body: i });
        }
        let d_inv = 1.0 / d;
        sub_outer6::<F>(&mut ia, d_inv, &u);
        fd.iac[i] = mul6::<F>(&ia, &fd.c[i]);
        fd.u[j] = u;
        fd.d_inv[j] = d_inv;
        add_assign6(&mut fd.ia[p], &ia);
    }
    fd.base_factor = cholesky6::<F>(&fd.ia[0])
        .ok_or(KernelError::ArticulatedInertiaNotPositiveDefinite { body: 0 })?;
    Ok(())
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn accelerations_dispatch(ws: &mut Workspace, tau: &[f64], wrench: &Vector6<f64>) {
    match_target! {
        "x86_64+fma" => accelerations_passes::<Fused>(ws, tau, wrench),
        _ => accelerations_passes::<Separate>(ws, tau, wrench),
    }
}

#[inline(always)]
fn accelerations_passes<F: Fma>(ws: &mut Workspace, tau: &[f64], wrench: &Vector6<f64>) {
    let n = ws.n;
    let fd = &mut ws.fd;
    fd.pa[..=n].copy_from_slice(&fd.p[..=n]);
    fd.pa[0] -= wrench;
    for i in (1..=n).rev() {
        let j = i - 1;
        let p = ws.parent[i];
        let pa = fd.pa[i];
        let u = tau[j] - dot6::<F>(&fd.s[j], &pa);
        fd.u_force[j] = u;
        let passed = axpy6::<F>(u * fd.d_inv[j], &fd.u[j], &(pa + fd.iac[i]));
        fd.pa[p] += passed;
    }
    let a0 = cholesky6_solve::<F>(&fd.base_factor, &(-fd.pa[0]));
    fd.a[0] = a0;
    for r in 0..6 {
        fd.nu_dot[r] = a0[r];
    }
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let a = fd.a[p] + fd.c[i];
        let qdd = (fd.u_force[j] - dot6::<F>(&fd.u[j], &a)) * fd.d_inv[j];
        fd.a[i] = axpy6::<F>(qdd, &fd.s[j], &a);
        fd.nu_dot[6 + j] = qdd;
        fd.effort[j] = tau[j];
    }
}
