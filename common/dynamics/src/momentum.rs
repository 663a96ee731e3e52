//! `A` and `B` by one composite-body pass (O(n)).
//!
//! Everything is expressed about the spacecraft frame origin in spacecraft axes. The
//! composite inertia of each subtree is a plain sum there (mass, first moment, rotational
//! inertia about the origin), accumulated from the leaves to the spacecraft. Then
//! `A` is the composite inertia of the whole system as a 6×6 matrix and column `j` of `B` is
//! the momentum of joint j's subtree moving with joint j's unit twist: `B[:, j] = Iᶜ_j S_j`.
//! The joint block `D` is never formed.

use edm_model::Model;
use nalgebra::Matrix3;

use crate::arith::{Fma, Fused, Separate, axpy, cross, mv};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_unchecked;
use crate::spatial::{SpatialInertia, Twist, Wrench};
use crate::workspace::Workspace;
use edm_model::geometry::skew;
use multiversion::multiversion;
use multiversion::target::match_target;

/// Computes `A` and `B` at `q`.
pub fn momentum_blocks(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    momentum_blocks_dispatch(ws, q);
    Ok(())
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn momentum_blocks_dispatch(ws: &mut Workspace, q: &[f64]) {
    match_target! {
        "x86_64+fma" => {
            forward_kinematics_unchecked::<Fused>(ws, q);
            momentum_blocks_unchecked::<Fused>(ws);
        }
        _ => {
            forward_kinematics_unchecked::<Separate>(ws, q);
            momentum_blocks_unchecked::<Separate>(ws);
        }
    }
}

/// Momentum of a body (or composite) with spatial inertia `si` moving with twist `t`:
/// `[m v + ω × h; h × v + J ω]`.
#[inline(always)]
pub(crate) fn momentum_of<F: Fma>(si: &SpatialInertia, t: &Twist) -> Wrench {
    Wrench {
        f: axpy::<F>(si.mass, &t.v, &cross::<F>(&t.w, &si.first_moment)),
        n: cross::<F>(&si.first_moment, &t.v) + mv::<F>(&si.rot_origin, &t.w),
    }
}

/// The composite pass; forward kinematics has run.
#[inline(always)]
pub(crate) fn momentum_blocks_unchecked<F: Fma>(ws: &mut Workspace) {
    let nb = ws.n + 1;
    // Forward kinematics left each body's own inertia about the spacecraft origin in
    // `composite`; accumulate the subtrees.
    for i in (1..nb).rev() {
        let p = ws.parent[i];
        let c = ws.composite[i];
        let cp = &mut ws.composite[p];
        cp.mass += c.mass;
        cp.first_moment += c.first_moment;
        cp.rot_origin += c.rot_origin;
    }
    let root = ws.composite[0];
    let h = skew(&root.first_moment);
    ws.a.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * root.mass));
    ws.a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
    ws.a.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
    ws.a.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&root.rot_origin);
    let b = ws.b.as_mut_slice();
    for (j, col) in b.chunks_exact_mut(6).enumerate() {
        let momentum = momentum_of::<F>(&ws.composite[j + 1], &ws.joint_twist_b[j]);
        col[..3].copy_from_slice(momentum.f.as_slice());
        col[3..].copy_from_slice(momentum.n.as_slice());
    }
}
