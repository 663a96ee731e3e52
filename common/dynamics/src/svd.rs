//! Singular values, rank and null space of the 3×n disturbance matrix `Z2`.
//!
//! Method (no heap allocation, any n ≥ 1, any rank), the QR-preconditioned one-sided Jacobi
//! SVD of Drmač & Veselić, specialised to three rows:
//! 1. Householder QR of `Z2ᵀ` (n×3) with column pivoting: `Z2ᵀ P = Q [R; 0]`, `R` k×3 upper
//!    trapezoidal, `k = min(n, 3)`, `|R₀₀| ≥ |R₁₁| ≥ …`.
//! 2. One-sided Jacobi on the k columns of `Rᵀ` (the rows of R, 3-vectors):
//!    `Rᵀ V = W` with orthogonal columns and `V` a k×k rotation. Pivoting makes `R` graded,
//!    so `Rᵀ` is nearly column-orthogonal already and one or two sweeps suffice.
//! 3. Then `Z2ᵀ = (Q [V; 0]) Σ (P Ŵ)ᵀ`: the singular values are the column norms of `W`,
//!    the joint-space directions are `Q [V; 0]` (orthonormal by construction, whatever the
//!    singular values), the attitude-space directions `P Ŵ`. `Ker(Z2)` is spanned by the
//!    joint-space directions of the zero singular values and by `Q e_j`, `j ≥ k`.
//!
//! Why hand-written: nalgebra's dynamic SVD allocates, its thin SVD of a 3×n matrix does not
//! give the null space, and its 3×3 SVD goes through `RᵀR` (it squares the condition
//! number, so small singular values of real arms — ratios near 1e-5 — would lose half their
//! digits). One-sided Jacobi is accurate to a few ulps of `σmax`; the tests compare it with
//! nalgebra's general SVD.

use nalgebra::{DMatrix, Matrix3};

use crate::arith::{Fma, Separate, dot_slices, sub_scaled};
use crate::error::KernelError;

/// Relative rank tolerance: singular values `σ ≤ RANK_RELATIVE_TOLERANCE · σmax` count as zero.
/// Real arms' smallest kept ratio is ~1e-5; exact zeros (planar arms, redundancy) come out
/// near 1e-16, so 1e-9 separates them with margin on both sides.
pub const RANK_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Jacobi sweeps before giving up (pivoted 3-column problems converge in 1–3).
const MAX_SWEEPS: usize = 60;

/// Columns count as orthogonal when `|cᵢ·cⱼ| ≤ ORTHOGONALITY · |cᵢ| |cⱼ|`. A few ulps: at
/// exactly one ulp, rounding in the rotation itself keeps re-creating a residual of that size
/// and the sweeps never stop.
const ORTHOGONALITY: f64 = 8.0 * f64::EPSILON;

/// `|tan 2θ|` below which a rotation is computed by its series (see the Jacobi loop).
const SMALL_ANGLE: f64 = 1e-4;

/// Buffers and results of the decomposition.
#[derive(Debug, Clone)]
pub(crate) struct SvdWorkspace {
    n: usize,
    k: usize,
    /// n×3: `Z2ᵀ P`, then the Householder vectors on and below the diagonal.
    qr: DMatrix<f64>,
    betas: [f64; 3],
    sigma: [f64; 3],
    pub(crate) rank: usize,
    /// k×k rotation of the Jacobi step, columns sorted like the singular values.
    v: Matrix3<f64>,
    /// 3×3: attitude-space directions (columns; the first `rank` are valid).
    pub(crate) left: Matrix3<f64>,
    /// n×n: the first `n − rank` columns are an orthonormal basis of `Ker(Z2)`.
    pub(crate) null: DMatrix<f64>,
}

impl SvdWorkspace {
    pub(crate) fn new(n: usize) -> Self {
        SvdWorkspace {
            n,
            k: n.min(3),
            qr: DMatrix::zeros(n, 3),
            betas: [0.0; 3],
            sigma: [0.0; 3],
            rank: 0,
            v: Matrix3::identity(),
            left: Matrix3::identity(),
            null: DMatrix::zeros(n, n),
        }
    }

    pub(crate) fn singular_values(&self) -> &[f64] {
        &self.sigma[..self.k]
    }

    /// The joint-space singular directions `Q [V; 0]` of the nonzero singular values
    /// (n×rank, orthonormal). Allocates its result: for tools, not for the cycle.
    pub(crate) fn joint_directions(&self) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.n, self.rank);
        for i in 0..self.rank {
            let x = &mut out.as_mut_slice()[i * self.n..(i + 1) * self.n];
            self.q_times_v_column::<Separate>(i, x);
        }
        out
    }

    /// `x ← Q [V[:, t]; 0]`.
    #[inline(always)]
    fn q_times_v_column<F: Fma>(&self, t: usize, x: &mut [f64]) {
        x.fill(0.0);
        for r in 0..self.k {
            x[r] = self.v[(r, t)];
        }
        apply_q::<F>(self.qr.as_slice(), self.n, self.n, self.k, &self.betas, x);
    }

    /// Decomposes `Z2`, given as `Z`'s rows 3..6.
    #[inline(always)]
    pub(crate) fn decompose<F: Fma>(&mut self, z: &DMatrix<f64>) -> Result<(), KernelError> {
        let (n, k) = (self.n, self.k);
        {
            let zs = z.as_slice();
            let qs = self.qr.as_mut_slice();
            for j in 0..n {
                for r in 0..3 {
                    qs[r * n + j] = zs[j * 6 + 3 + r];
                }
            }
        }
        let mut r_diag = [0.0; 3];
        let perm =
            pivoted_householder_qr::<F>(self.qr.as_mut_slice(), n, &mut self.betas, &mut r_diag);

        // Rᵀ's columns are R's rows (3-vectors, in pivoted task-axis order).
        let mut rows = [[0.0; 3]; 3];
        for (j, row) in rows.iter_mut().enumerate().take(k) {
            row[j] = r_diag[j];
            for c in j + 1..3 {
                row[c] = self.qr[(j, c)];
            }
        }
        // The part of Ker(Z2) the QR alone gives, Q e_j for j ≥ k, into the first n − k
        // columns (moved right below if the rank is short). Computed before the Jacobi step,
        // which does not need it: the Jacobi rotations are a chain of square roots and
        // divisions with little else to do, and this independent work fills the gaps.
        trailing_q_columns::<F>(
            self.qr.as_slice(),
            n,
            k,
            &self.betas,
            &mut self.null.as_mut_slice()[..(n - k) * n],
        );
        let mut v = [[0.0; 3]; 3];
        for (j, col) in v.iter_mut().enumerate() {
            col[j] = 1.0;
        }
        jacobi_orthogonalize_columns::<F>(&mut rows, &mut v, k)?;

        // Sort by column norm, descending.
        let norm = |c: &[f64; 3]| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let norms = [norm(&rows[0]), norm(&rows[1]), norm(&rows[2])];
        let order = descending_order(&norms, k);
        self.sigma = [0.0; 3];
        self.v = Matrix3::zeros();
        self.left = Matrix3::zeros();
        for (dst, &src) in order.iter().enumerate().take(k) {
            let s = norms[src];
            self.sigma[dst] = s;
            for r in 0..k {
                self.v[(r, dst)] = v[src][r];
            }
            if s > 0.0 {
                let inv = 1.0 / s;
                for c in 0..3 {
                    self.left[(perm[c], dst)] = rows[src][c] * inv;
                }
            }
        }

        let sigma_max = self.sigma[0];
        self.rank = if sigma_max > 0.0 {
            self.sigma[..k]
                .iter()
                .filter(|&&s| s > RANK_RELATIVE_TOLERANCE * sigma_max)
                .count()
        } else {
            0
        };
        let rank = self.rank;

        // Ker(Z2): joint-space directions of the zero singular values, then Q e_j, j ≥ k.
        let inside = k - rank;
        if inside > 0 {
            self.null
                .as_mut_slice()
                .copy_within(..(n - k) * n, inside * n);
            for (col, t) in (rank..k).enumerate() {
                let mut x = core::mem::take(&mut self.null);
                self.q_times_v_column::<F>(t, &mut x.as_mut_slice()[col * n..(col + 1) * n]);
                self.null = x;
            }
        }
        Ok(())
    }
}

/// The indices of the first `k ≤ 3` entries of `norms`, largest first (a three-comparison
/// sorting network: the general sort is an out-of-line call on the per-cycle path). Ties
/// keep their order.
#[inline(always)]
fn descending_order(norms: &[f64; 3], k: usize) -> [usize; 3] {
    let mut order = [0usize, 1, 2];
    let mut sort_pair = |a: usize, b: usize| {
        if b < k && norms[order[b]] > norms[order[a]] {
            order.swap(a, b);
        }
    };
    sort_pair(0, 1);
    sort_pair(1, 2);
    sort_pair(0, 1);
    order
}

/// Householder QR with column pivoting of the n×3 column-major `a`: at step j the remaining
/// column with the largest norm (rows j..n) moves to position j. Afterwards `a[j.., j]`
/// holds reflector j's vector `v` (`H_j = I − β_j v vᵀ`), the strict upper triangle holds
/// `R`, `r_diag` its diagonal; returns the permutation (`perm[c]` is the original column now
/// at c), so that `A P = Q R` with `Q = H_0 H_1 …`.
#[inline(always)]
fn pivoted_householder_qr<F: Fma>(
    a: &mut [f64],
    n: usize,
    betas: &mut [f64; 3],
    r_diag: &mut [f64; 3],
) -> [usize; 3] {
    let mut perm = [0usize, 1, 2];
    let m = n.min(3);
    for j in 0..m {
        let tail_norm = |a: &[f64], c: usize| {
            let col = &a[c * n + j..c * n + n];
            dot_slices::<F>(col, col)
        };
        let mut best = j;
        let mut best_norm = tail_norm(a, j);
        for c in j + 1..3 {
            let norm = tail_norm(a, c);
            if norm > best_norm {
                best = c;
                best_norm = norm;
            }
        }
        if best != j {
            for r in 0..n {
                a.swap(j * n + r, best * n + r);
            }
            perm.swap(j, best);
        }
        let (left, right) = a.split_at_mut((j + 1) * n);
        let v = &mut left[j * n + j..j * n + n];
        let x0 = v[0];
        let norm = best_norm.sqrt();
        if norm == 0.0 {
            betas[j] = 0.0;
            r_diag[j] = 0.0;
            continue;
        }
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        v[0] = x0 - alpha;
        let beta = 2.0 / (v[0] * v[0] + (best_norm - x0 * x0));
        for c in 0..2 - j {
            let col = &mut right[c * n + j..c * n + n];
            let f = beta * dot_slices::<F>(v, col);
            sub_scaled::<F>(col, f, v);
        }
        betas[j] = beta;
        r_diag[j] = alpha;
    }
    perm
}

/// `x ← Q x` for the `m` reflectors stored by [`pivoted_householder_qr`] (`x` has `rows`
/// entries).
#[inline(always)]
fn apply_q<F: Fma>(a: &[f64], ld: usize, rows: usize, m: usize, betas: &[f64], x: &mut [f64]) {
    for j in (0..m).rev() {
        if betas[j] == 0.0 {
            continue;
        }
        let v = &a[j * ld + j..j * ld + rows];
        let xs = &mut x[j..rows];
        let f = betas[j] * dot_slices::<F>(v, xs);
        sub_scaled::<F>(xs, f, v);
    }
}

/// `Q e_j` for `j = k..n`, written as consecutive columns of `block` ((n − k) × n values).
///
/// There are such columns only when `n > 3`, so `k = 3` reflectors. In the compact WY form
/// `Q = H_0 H_1 H_2 = I − V T Vᵀ` (`V` the reflectors' vectors `v_j`, zero above row j;
/// `T` upper triangular, `T_jj = β_j`, `T_01 = −β_0 β_1 v_0·v_1`, `T_12 = −β_1 β_2 v_1·v_2`,
/// `T_02 = −β_2 (β_0 v_0·v_2 + T_01 v_1·v_2)`; LAPACK's `dlarft`), so
/// `Q e_c = e_c − V (T w_c)` with `w_c` row c of `V`. Three dot products, then every entry is
/// three independent multiply-adds: applying the reflectors one after another to each
/// column instead chains three dot products and updates per column.
#[inline(always)]
fn trailing_q_columns<F: Fma>(qr: &[f64], n: usize, k: usize, betas: &[f64; 3], block: &mut [f64]) {
    if n <= k {
        return;
    }
    debug_assert_eq!(k, 3, "trailing columns exist only for n > 3");
    let (v0, v1, v2) = (&qr[..n], &qr[n..2 * n], &qr[2 * n..3 * n]);
    let d01 = dot_slices::<F>(&v0[1..], &v1[1..]);
    let d02 = dot_slices::<F>(&v0[2..], &v2[2..]);
    let d12 = dot_slices::<F>(&v1[2..], &v2[2..]);
    let [b0, b1, b2] = *betas;
    let t01 = -b0 * b1 * d01;
    let t12 = -b1 * b2 * d12;
    let t02 = -b2 * F::madd(b0, d02, t01 * d12);
    for (c, col) in block.chunks_exact_mut(n).enumerate() {
        let r = k + c;
        let (w0, w1, w2) = (v0[r], v1[r], v2[r]);
        let y0 = F::madd(b0, w0, F::madd(t01, w1, t02 * w2));
        let y1 = F::madd(b1, w1, t12 * w2);
        let y2 = b2 * w2;
        col[0] = -(v0[0] * y0);
        col[1] = -F::madd(v0[1], y0, v1[1] * y1);
        for i in 2..n {
            col[i] = -F::madd(v0[i], y0, F::madd(v1[i], y1, v2[i] * y2));
        }
        col[r] += 1.0;
    }
}

/// One-sided Jacobi: rotates the first `k` columns of `w` (3-vectors) and identically those
/// of `v` until they are mutually orthogonal to working precision.
#[inline(always)]
fn jacobi_orthogonalize_columns<F: Fma>(
    w: &mut [[f64; 3]; 3],
    v: &mut [[f64; 3]; 3],
    k: usize,
) -> Result<(), KernelError> {
    const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];
    let pairs = match k {
        3 => &PAIRS[..],
        2 => &PAIRS[..1],
        _ => return Ok(()),
    };
    let dot = |a: &[f64; 3], b: &[f64; 3]| F::madd(a[2], b[2], F::madd(a[1], b[1], a[0] * b[0]));
    let rotate = |m: &mut [[f64; 3]; 3], p: usize, q: usize, c: f64, s: f64| {
        for r in 0..3 {
            let (xp, xq) = (m[p][r], m[q][r]);
            m[p][r] = F::madd(c, xp, -(s * xq));
            m[q][r] = F::madd(s, xp, c * xq);
        }
    };
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for &(p, q) in pairs {
            let alpha = dot(&w[p], &w[p]);
            let beta = dot(&w[q], &w[q]);
            let gamma = dot(&w[p], &w[q]);
            // γ² ≤ tol² αβ: the same test as |γ| ≤ tol √(αβ) without a square root on the
            // (latency-bound) critical path.
            if gamma * gamma <= ORTHOGONALITY * ORTHOGONALITY * alpha * beta {
                continue;
            }
            let d = beta - alpha;
            let g = 2.0 * gamma;
            let (c, s) = if g.abs() <= SMALL_ANGLE * d.abs() {
                // Small angle, tan 2θ = τ = g / d with |τ| ≤ 1e-4: the series
                // tan θ = τ/2 (1 − τ²/4) and cos θ = 1 − tan²θ / 2 are exact to ~1e-17
                // relative (the next terms are τ⁴/8 and 3 tan⁴θ / 8), and c² + s² = 1 to
                // ~5e-18. One division instead of two square roots and a division; the
                // sweeps after the first are made of such rotations.
                let tau = g / d;
                let t = 0.5 * tau * F::madd(-0.25 * tau, tau, 1.0);
                let c = F::madd(-0.5 * t, t, 1.0);
                (c, c * t)
            } else {
                // With r = √(d² + g²) and x = r + |d|: cos θ = x / √(2 r x) and
                // sin θ = sign(d) g / √(2 r x) (so cos² + sin² = (x² + g²) / (2 r x) = 1,
                // and tan θ = sign(d) g / (|d| + r) is Rutishauser's small root,
                // |θ| ≤ π/4). Two square roots and one division on the latency-bound chain
                // instead of the textbook's two and three; no cancellation (x ≥ r > 0).
                let r = F::madd(d, d, g * g).sqrt();
                let x = r + d.abs();
                let scale = 1.0 / (2.0 * r * x).sqrt();
                if !(scale.is_finite() && scale > 0.0) {
                    // d² + g² under- or overflowed: columns far outside any physical scale.
                    continue;
                }
                (x * scale, g * scale * d.signum())
            };
            rotated = true;
            rotate(w, p, q, c, s);
            rotate(v, p, q, c, s);
        }
        if !rotated {
            return Ok(());
        }
    }
    Err(KernelError::SvdDidNotConverge { sweeps: MAX_SWEEPS })
}

#[cfg(test)]
mod tests {
    use super::descending_order;

    #[test]
    fn the_sorting_network_orders_like_a_stable_sort() {
        let values = [0.0_f64, 1.0, 2.0];
        for a in values {
            for b in values {
                for c in values {
                    let norms = [a, b, c];
                    for k in 1..=3 {
                        let mut want = [0usize, 1, 2];
                        want[..k].sort_by(|&x, &y| norms[y].total_cmp(&norms[x]));
                        assert_eq!(descending_order(&norms, k), want, "{norms:?}, k = {k}");
                    }
                }
            }
        }
    }
}
