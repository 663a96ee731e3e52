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
    let chol = Cholesky3::new(&s).ok_or(KernelError::InertiaNotPositiveDefinite)?;
    let (b, z, kk) = (ws.b.as_slice(), ws.z.as_mut_slice(), ws.k.as_mut_slice());
    for ((bc, zc), kc) in b
        .chunks_exact(6)
        .zip(z.chunks_exact_mut(6))
        .zip(kk.chunks_exact_mut(3))
    {
        let bv = Vector3::new(bc[0], bc[1], bc[2]);
        let bw = Vector3::new(bc[3], bc[4], bc[5]);
        let k = bw - cross::<F>(&c, &bv);
        let z2 = -chol.solve::<F>(&k);
        let z1 = axpy::<F>(-1.0 / m, &bv, &cross::<F>(&c, &z2));
        kc.copy_from_slice(k.as_slice());
        zc[..3].copy_from_slice(z1.as_slice());
        zc[3..].copy_from_slice(z2.as_slice());
    }
    Ok(())
}

/// The Cholesky factor `S = L Lᵀ` of a symmetric positive-definite 3×3 matrix, with the
/// reciprocals of its diagonal.
///
/// Hand-written because it is on the per-cycle path: nalgebra's generic factorisation is an
/// out-of-line call and its solve divides by the diagonal for every right-hand side (six
/// divisions per joint); here the three reciprocals are taken once and each of the n solves
/// is multiplications and adds only. The tests compare it with nalgebra's.
#[derive(Debug, Clone, Copy)]
struct Cholesky3 {
    /// strictly lower part of L: l10, l20, l21
    l10: f64,
    l20: f64,
    l21: f64,
    /// 1 / L_ii
    inv_diag: [f64; 3],
}

impl Cholesky3 {
    /// `None` when `s` is not positive definite (or not finite); reads the lower triangle.
    #[inline(always)]
    fn new(s: &Matrix3<f64>) -> Option<Cholesky3> {
        let pivot = |d: f64| (d > 0.0 && d.is_finite()).then(|| 1.0 / d.sqrt());
        let r0 = pivot(s[(0, 0)])?;
        let (l10, l20) = (s[(1, 0)] * r0, s[(2, 0)] * r0);
        let r1 = pivot(s[(1, 1)] - l10 * l10)?;
        let l21 = (s[(2, 1)] - l20 * l10) * r1;
        let r2 = pivot(s[(2, 2)] - l20 * l20 - l21 * l21)?;
        Some(Cholesky3 {
            l10,
            l20,
            l21,
            inv_diag: [r0, r1, r2],
        })
    }

    /// `S⁻¹ b` by forward and back substitution.
    #[inline(always)]
    fn solve<F: Fma>(&self, b: &Vector3<f64>) -> Vector3<f64> {
        let [r0, r1, r2] = self.inv_diag;
        let y0 = b.x * r0;
        let y1 = F::madd(-self.l10, y0, b.y) * r1;
        let y2 = F::madd(-self.l21, y1, F::madd(-self.l20, y0, b.z)) * r2;
        let x2 = y2 * r2;
        let x1 = F::madd(-self.l21, x2, y1) * r1;
        let x0 = F::madd(-self.l20, x2, F::madd(-self.l10, x1, y0)) * r0;
        Vector3::new(x0, x1, x2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hand_written_cholesky_solves_like_nalgebras() {
        let m = Matrix3::new(0.9, 0.2, -0.4, 1.3, -0.7, 0.5, 0.1, 0.6, 1.1);
        let s = m * m.transpose() + Matrix3::identity() * 0.05;
        let b = Vector3::new(0.3, -1.7, 2.2);
        let want = s.cholesky().expect("positive definite").solve(&b);
        for got in [
            Cholesky3::new(&s)
                .expect("positive definite")
                .solve::<Separate>(&b),
            Cholesky3::new(&s)
                .expect("positive definite")
                .solve::<Fused>(&b),
        ] {
            assert!(
                (got - want).norm() <= 1e-13 * want.norm(),
                "{got} vs {want}"
            );
            assert!((s * got - b).norm() <= 1e-13 * b.norm());
        }
    }

    #[test]
    fn the_hand_written_cholesky_refuses_what_is_not_positive_definite() {
        let indefinite = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let not_finite = Matrix3::identity() * f64::NAN;
        for s in [indefinite, singular, not_finite, Matrix3::zeros()] {
            assert!(Cholesky3::new(&s).is_none(), "{s}");
        }
    }
}
