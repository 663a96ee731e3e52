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

use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_unchecked;
use crate::workspace::Workspace;
use edm_model::geometry::skew;

/// Computes `A` and `B` at `q`.
pub fn momentum_blocks(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    forward_kinematics_unchecked(ws, q);
    momentum_blocks_unchecked(ws);
    Ok(())
}

/// The composite pass; forward kinematics has run.
#[inline(always)]
pub(crate) fn momentum_blocks_unchecked(ws: &mut Workspace) {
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
        let momentum = ws.composite[j + 1].momentum(&ws.joint_twist_b[j]);
        col[..3].copy_from_slice(momentum.f.as_slice());
        col[3..].copy_from_slice(momentum.n.as_slice());
    }
}
