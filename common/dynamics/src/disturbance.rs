//! `Z = −A⁻¹B` and `Z2`.
//!
//! `A = [[m·I, −[h]×], [[h]×, J]]` (h = m·c the first moment, J the rotational inertia about
//! the spacecraft origin), so its Cholesky factorisation splits in two: the linear block is
//! `m·I` and the angular block is the Schur complement `S = J − m([c]ᵀ[c])`, the system
//! inertia about its centre of mass. Solving by blocks:
//! `Z2 = −S⁻¹ (B_ω − c × B_v)` and `Z1 = −B_v/m + c × Z2` (column by column).
//! This is exactly the block Cholesky solve of `A Z = −B`, with a 3×3 Cholesky of `S` instead
//! of a 6×6 one (the tests check it against a full 6×6 Cholesky).

use edm_model::Model;
use nalgebra::{Matrix3, Vector3};

use crate::arith::{Fma, Fused, Separate, axpy, cross};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_unchecked;
use crate::momentum::momentum_blocks_unchecked;
use crate::workspace::Workspace;
use multiversion::multiversion;
use multiversion::target::match_target;

/// Computes `A`, `B`, `Z` (and `S`, the system centre of mass) at `q`.
pub fn disturbance_matrix(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    disturbance_matrix_dispatch(ws, q)
}

#[multiversion(targets("x86_64+avx2+fma"))]
fn disturbance_matrix_dispatch(ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    match_target! {
        "x86_64+fma" => {
            forward_kinematics_unchecked::<Fused>(ws, q);
            momentum_blocks_unchecked::<Fused>(ws);
            disturbance_matrix_unchecked::<Fused>(ws)
        }
        _ => {
            forward_kinematics_unchecked::<Separate>(ws, q);
            momentum_blocks_unchecked::<Separate>(ws);
            disturbance_matrix_unchecked::<Separate>(ws)
        }
    }
}

/// The block solve; `A` and `B` are current.
#[inline(always)]
pub(crate) fn disturbance_matrix_unchecked<F: Fma>(ws: &mut Workspace) -> Result<(), KernelError> {
    let root = ws.composite[0];
    let m = root.mass;
    let c = root.first_moment / m;
    let s = root.rot_origin - m * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
    ws.schur = s;
    ws.system_com_b = c;
    let chol = s
        .cholesky()
        .ok_or(KernelError::InertiaNotPositiveDefinite)?;
    let (b, z, kk) = (ws.b.as_slice(), ws.z.as_mut_slice(), ws.k.as_mut_slice());
    for ((bc, zc), kc) in b
        .chunks_exact(6)
        .zip(z.chunks_exact_mut(6))
        .zip(kk.chunks_exact_mut(3))
    {
        let bv = Vector3::new(bc[0], bc[1], bc[2]);
        let bw = Vector3::new(bc[3], bc[4], bc[5]);
        let k = bw - cross::<F>(&c, &bv);
        let z2 = -chol.solve(&k);
        let z1 = axpy::<F>(-1.0 / m, &bv, &cross::<F>(&c, &z2));
        kc.copy_from_slice(k.as_slice());
        zc[..3].copy_from_slice(z1.as_slice());
        zc[3..].copy_from_slice(z2.as_slice());
    }
    Ok(())
}
