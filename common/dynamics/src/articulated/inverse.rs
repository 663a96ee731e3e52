//! Hybrid dynamics of the floating base with the arm's motion given, O(n): the joint
//! accelerations `q̈` are imposed, the spacecraft's acceleration and the joint efforts are
//! the unknowns (Featherstone's floating-base inverse dynamics, in the one frame of
//! [`super::forward`]).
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
    cholesky6, cholesky6_solve, cross_force, cross_motion, rigid_add, rigid_matrix, rigid_mul,
    twist6,
};
use super::{BaseLoad, check_nu, wrench6};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_dispatch;
use crate::workspace::Workspace;

/// The spacecraft's acceleration and the joint efforts for joint positions `q`, velocities
/// `nu = [v_b (m/s), ω_b (rad/s), q̇]`, imposed joint accelerations `qdd` and the
/// spacecraft's `load`. Results: [`Workspace::fd_nu_dot`] (`[v̇_b; ω̇_b; qdd]`),
/// [`Workspace::fd_effort`] and the momentum accessors. Allocation-free.
pub fn inverse_dynamics(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
    qdd: &[f64],
    load: &BaseLoad,
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    check_nu(nu, ws.n)?;
    check_vector("qdd", qdd, ws.n)?;
    let w = wrench6(&load.wrench_b);
    check_vector("base wrench", w.as_slice(), 6)?;
    check_vector("removed inertia", load.removed_inertia_b.as_slice(), 9)?;
    ws.fd.articulated = false;
    forward_kinematics_dispatch(ws, q);
    inverse_dispatch(ws, nu, qdd, &w, &load.removed_inertia_b)
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn inverse_dispatch(
    ws: &mut Workspace,
    nu: &[f64],
    qdd: &[f64],
    wrench: &Vector6<f64>,
    removed: &Matrix3<f64>,
) -> Result<(), KernelError> {
    let n = ws.n;
    let fd = &mut ws.fd;
    let v0 = Vector6::from_column_slice(&nu[..6]);
    let body0 = ws.composite[0];
    let h0 = rigid_mul(&body0, &v0);
    fd.v[0] = v0;
    fd.a[0] = Vector6::zeros();
    fd.pa[0] = cross_force(&v0, &h0) - wrench;
    fd.composite[0] = body0;
    let mut momentum = h0;
    let mut twice_energy = v0.dot(&h0);
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let s = twist6(&ws.joint_twist_b[j]);
        let vj = s * nu[6 + j];
        let vp = fd.v[p];
        let v = vp + vj;
        let a = fd.a[p] + cross_motion(&vp, &vj) + s * qdd[j];
        let body = ws.composite[i];
        let h = rigid_mul(&body, &v);
        fd.s[j] = s;
        fd.v[i] = v;
        fd.a[i] = a;
        fd.pa[i] = rigid_mul(&body, &a) + cross_force(&v, &h);
        fd.composite[i] = body;
        momentum += h;
        twice_energy += v.dot(&h);
    }
    for i in (1..=n).rev() {
        let p = ws.parent[i];
        let (f, c) = (fd.pa[i], fd.composite[i]);
        fd.pa[p] += f;
        rigid_add(&mut fd.composite[p], &c);
    }
    let mut a_base = rigid_matrix(&fd.composite[0]);
    for r in 0..3 {
        for c in 0..3 {
            a_base[(3 + r, 3 + c)] -= removed[(r, c)];
        }
    }
    let factor =
        cholesky6(&a_base).ok_or(KernelError::ArticulatedInertiaNotPositiveDefinite { body: 0 })?;
    let a0 = cholesky6_solve(&factor, &(-fd.pa[0]));
    for r in 0..6 {
        fd.nu_dot[r] = a0[r];
    }
    for i in 1..=n {
        let j = i - 1;
        let f = fd.pa[i] + rigid_mul(&fd.composite[i], &a0);
        fd.effort[j] = fd.s[j].dot(&f);
        fd.nu_dot[6 + j] = qdd[j];
    }
    fd.momentum = momentum;
    fd.kinetic_energy = 0.5 * twice_energy;
    fd.base_momentum = rigid_mul(&fd.composite[0], &v0);
    Ok(())
}
