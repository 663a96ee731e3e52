//! `Z = −A⁻¹B` and `Z2`.
//!
//! `A = [[m·I, −[h]×], [[h]×, J]]` (h = m·c the first moment, J the rotational inertia about
//! the spacecraft origin), so its block factorisation splits in two: the linear block is
//! `m·I` and the angular block is the Schur complement `S = J − m([c]ᵀ[c])`, the system
//! inertia about its centre of mass. Solving by blocks:
//! `Z2 = −S⁻¹ (B_ω − c × B_v)` and `Z1 = −B_v/m + c × Z2` (column by column).
//! This is exactly the block solve of `A Z = −B`, with the 3×3 `S` inverted instead of a 6×6
//! factorisation (the tests check it against a full 6×6 Cholesky).

use edm_model::Model;
use nalgebra::{Matrix3, Vector3};

use crate::arith::{Fma, Fused, Separate, axpy, cross, mv};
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
    let inverse = SymmetricInverse3::new(&s).ok_or(KernelError::InertiaNotPositiveDefinite)?;
    let (b, z, kk) = (ws.b.as_slice(), ws.z.as_mut_slice(), ws.k.as_mut_slice());
    for ((bc, zc), kc) in b
        .chunks_exact(6)
        .zip(z.chunks_exact_mut(6))
        .zip(kk.chunks_exact_mut(3))
    {
        let bv = Vector3::new(bc[0], bc[1], bc[2]);
        let bw = Vector3::new(bc[3], bc[4], bc[5]);
        let k = bw - cross::<F>(&c, &bv);
        let z2 = -inverse.apply::<F>(&k);
        let z1 = axpy::<F>(-1.0 / m, &bv, &cross::<F>(&c, &z2));
        kc.copy_from_slice(k.as_slice());
        zc[..3].copy_from_slice(z1.as_slice());
        zc[3..].copy_from_slice(z2.as_slice());
    }
    Ok(())
}

/// The inverse of a symmetric positive-definite 3×3 matrix, by its adjugate.
///
/// Hand-written because it is on the per-cycle path: a Cholesky factorisation is a chain of
/// three square roots and three divisions, each waiting for the one before (≈ 40 ns), and
/// each of the n solves then another chain of substitutions. Here the six cofactors are
/// independent products, one division gives `1 / det`, and each solve is a matrix-vector
/// product whose three rows run side by side. For the well-conditioned system inertia the
/// forward error is of the same order, `κ(S) ε` (the tests compare it with nalgebra's
/// Cholesky solve). Positive definiteness is checked by Sylvester's criterion on the same
/// cofactors: `S₀₀ > 0`, the leading 2×2 minor `> 0`, `det S > 0`.
#[derive(Debug, Clone, Copy)]
struct SymmetricInverse3 {
    /// `S⁻¹`, both triangles.
    inv: Matrix3<f64>,
}

impl SymmetricInverse3 {
    /// `None` when `s` is not positive definite (or not finite); reads the lower triangle.
    #[inline(always)]
    fn new(s: &Matrix3<f64>) -> Option<SymmetricInverse3> {
        match Self::unscaled(s) {
            Some(inverse) => Some(inverse),
            None => Self::scaled(s),
        }
    }

    /// The cofactors divided by the determinant, or `None` if that is not a finite positive
    /// definite inverse (also when the determinant over- or underflows).
    #[inline(always)]
    fn unscaled(s: &Matrix3<f64>) -> Option<SymmetricInverse3> {
        let (a, b, c) = (s[(0, 0)], s[(1, 0)], s[(2, 0)]);
        let (d, e, f) = (s[(1, 1)], s[(2, 1)], s[(2, 2)]);
        let c00 = d * f - e * e;
        let c01 = c * e - b * f;
        let c02 = b * e - c * d;
        let c11 = a * f - c * c;
        let c12 = b * c - a * e;
        let c22 = a * d - b * b;
        let det = a * c00 + b * c01 + c * c02;
        let r = 1.0 / det;
        let definite = a > 0.0 && c22 > 0.0 && det > 0.0 && r.is_finite() && r > 0.0;
        let inv = Matrix3::new(
            c00 * r,
            c01 * r,
            c02 * r,
            c01 * r,
            c11 * r,
            c12 * r,
            c02 * r,
            c12 * r,
            c22 * r,
        );
        (definite && inv.iter().all(|x| x.is_finite())).then_some(SymmetricInverse3 { inv })
    }

    /// Out of the per-cycle path: `s` scaled to unit trace first, so a positive-definite
    /// matrix whose determinant over- or underflows (entries beyond ~1e±100) is still inverted.
    #[cold]
    #[inline(never)]
    fn scaled(s: &Matrix3<f64>) -> Option<SymmetricInverse3> {
        let trace = s[(0, 0)] + s[(1, 1)] + s[(2, 2)];
        if !(trace.is_finite() && trace > 0.0) {
            return None;
        }
        let unit = Self::unscaled(&(s / trace))?;
        let inv = unit.inv / trace;
        inv.iter()
            .all(|x| x.is_finite())
            .then_some(SymmetricInverse3 { inv })
    }

    /// `S⁻¹ b`.
    #[inline(always)]
    fn apply<F: Fma>(&self, b: &Vector3<f64>) -> Vector3<f64> {
        mv::<F>(&self.inv, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adjugate_inverse_solves_like_nalgebras_cholesky() {
        let m = Matrix3::new(0.9, 0.2, -0.4, 1.3, -0.7, 0.5, 0.1, 0.6, 1.1);
        let s = m * m.transpose() + Matrix3::identity() * 0.05;
        let b = Vector3::new(0.3, -1.7, 2.2);
        let want = s.cholesky().expect("positive definite").solve(&b);
        for got in [
            SymmetricInverse3::new(&s)
                .expect("positive definite")
                .apply::<Separate>(&b),
            SymmetricInverse3::new(&s)
                .expect("positive definite")
                .apply::<Fused>(&b),
        ] {
            assert!(
                (got - want).norm() <= 1e-13 * want.norm(),
                "{got} vs {want}"
            );
            assert!((s * got - b).norm() <= 1e-13 * b.norm());
        }
    }

    #[test]
    fn the_adjugate_inverse_holds_at_scales_where_the_determinant_overflows() {
        let m = Matrix3::new(0.9, 0.2, -0.4, 1.3, -0.7, 0.5, 0.1, 0.6, 1.1);
        let s = m * m.transpose() + Matrix3::identity() * 0.05;
        let b = Vector3::new(0.3, -1.7, 2.2);
        for scale in [1e-120, 1e120, 1e300] {
            let got = SymmetricInverse3::new(&(s * scale))
                .expect("positive definite")
                .apply::<Fused>(&b);
            let want = s.cholesky().expect("positive definite").solve(&b) / scale;
            assert!((got - want).norm() <= 1e-13 * want.norm(), "{scale:e}");
        }
    }

    #[test]
    fn the_adjugate_inverse_refuses_what_is_not_positive_definite() {
        let indefinite = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let not_finite = Matrix3::identity() * f64::NAN;
        // −I has a positive leading 2×2 minor (Sylvester's first test catches it);
        // diag(1, 1, −1) a positive 2×2 minor and a negative determinant.
        let negative = -Matrix3::identity();
        let last_negative = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        for s in [
            indefinite,
            singular,
            not_finite,
            Matrix3::zeros(),
            negative,
            last_negative,
        ] {
            assert!(SymmetricInverse3::new(&s).is_none(), "{s}");
        }
    }
}
