//! Singular values, rank, null space of the 3×n disturbance matrix `Z2`.
//!
//! Method (no heap allocation, any n ≥ 1, any rank):
//! 1. Householder QR of `Z2ᵀ` (n×3): `Z2ᵀ = Q [R; 0]`, `R` k×3 with `k = min(n, 3)`.
//! 2. One-sided Jacobi on the three columns of `R`: `R V = W` with orthogonal columns, so
//!    `Z2ᵀ = Q [W; 0] Vᵀ`. The singular values are the column norms of `W`, the attitude-space
//!    directions are the columns of `V`, the joint-space ones are `Q [ŵᵢ; 0]`.
//! 3. `Ker(Z2)` is the orthogonal complement of the `r` joint-space directions: inside the
//!    first k coordinates (a k×r Householder QR gives it), plus `Q e_j` for `j ≥ k`.
//!
//! Why hand-written: nalgebra's dynamic SVD allocates, its thin SVD of a 3×n matrix does not
//! give the null space, and its 3×3 SVD goes through `RᵀR` (it squares the condition
//! number, so small singular values of real arms — ratios near 1e-5 — would lose half their
//! digits). One-sided Jacobi on a 3×3 factor is accurate to a few ulps of `σmax` and costs a
//! handful of 3-vector rotations; the tests compare it with nalgebra's general SVD.

use nalgebra::{DMatrix, Matrix3};

use crate::error::KernelError;

/// Relative rank tolerance: singular values `σ ≤ RANK_RELATIVE_TOLERANCE · σmax` count as zero.
/// Real arms' smallest kept ratio is ~1e-5; exact zeros (planar arms, redundancy) come out
/// near 1e-16, so 1e-9 separates them with margin on both sides.
pub const RANK_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Jacobi sweeps before giving up (3×3 converges in 3–6).
const MAX_SWEEPS: usize = 60;

/// Buffers and results of the decomposition.
#[derive(Debug, Clone)]
pub(crate) struct SvdWorkspace {
    n: usize,
    k: usize,
    /// n×3: `Z2ᵀ`, then the Householder vectors below (and on) the diagonal.
    qr: DMatrix<f64>,
    betas: [f64; 3],
    sigma: [f64; 3],
    pub(crate) rank: usize,
    /// n×3: joint-space singular directions (first `rank` columns valid).
    pub(crate) right: DMatrix<f64>,
    /// 3×3: attitude-space singular directions (columns).
    pub(crate) left: Matrix3<f64>,
    /// n×n: the first `n − rank` columns are an orthonormal basis of `Ker(Z2)`.
    pub(crate) null: DMatrix<f64>,
    scratch: Vec<f64>,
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
            right: DMatrix::zeros(n, 3),
            left: Matrix3::identity(),
            null: DMatrix::zeros(n, n),
            scratch: vec![0.0; n],
        }
    }

    pub(crate) fn singular_values(&self) -> &[f64] {
        &self.sigma[..self.k]
    }

    /// Decomposes `z2` (3×n, given as `Z`'s rows 3..6).
    pub(crate) fn decompose(&mut self, z: &DMatrix<f64>) -> Result<(), KernelError> {
        let (n, k) = (self.n, self.k);
        for j in 0..n {
            for r in 0..3 {
                self.qr[(j, r)] = z[(3 + r, j)];
            }
        }
        let mut r_diag = [0.0; 3];
        householder_qr(
            self.qr.as_mut_slice(),
            n,
            n,
            3,
            &mut self.betas,
            &mut r_diag,
        );

        // R (k×3, upper trapezoidal) into a 3×3 with zero rows below k.
        let mut w = Matrix3::zeros();
        for row in 0..k {
            w[(row, row)] = r_diag[row];
            for col in row + 1..3 {
                w[(row, col)] = self.qr[(row, col)];
            }
        }
        let mut v = Matrix3::identity();
        jacobi_orthogonalize_columns(&mut w, &mut v)?;

        // Sort by column norm, descending.
        let norms = [w.column(0).norm(), w.column(1).norm(), w.column(2).norm()];
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| norms[b].total_cmp(&norms[a]));
        let (w0, v0) = (w, v);
        for (dst, &src) in order.iter().enumerate() {
            w.set_column(dst, &w0.column(src));
            v.set_column(dst, &v0.column(src));
            self.sigma[dst] = norms[src];
        }
        self.left = v;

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

        // Joint-space directions u_i = Q [w_i / σ_i; 0].
        for i in 0..rank {
            self.scratch.fill(0.0);
            for row in 0..k {
                self.scratch[row] = w[(row, i)] / self.sigma[i];
            }
            apply_q(self.qr.as_slice(), n, n, k, &self.betas, &mut self.scratch);
            self.right.column_mut(i).copy_from_slice(&self.scratch);
        }

        // Complement of the r directions inside the first k coordinates.
        let mut small = Matrix3::zeros();
        for i in 0..rank {
            for row in 0..k {
                small[(row, i)] = w[(row, i)] / self.sigma[i];
            }
        }
        let mut small_betas = [0.0; 3];
        let mut small_diag = [0.0; 3];
        householder_qr(
            small.as_mut_slice(),
            3,
            k,
            rank,
            &mut small_betas,
            &mut small_diag,
        );
        let mut col = 0;
        for t in rank..k {
            let mut y = [0.0; 3];
            y[t] = 1.0;
            apply_q(small.as_slice(), 3, k, rank, &small_betas, &mut y[..k]);
            self.scratch.fill(0.0);
            self.scratch[..k].copy_from_slice(&y[..k]);
            apply_q(self.qr.as_slice(), n, n, k, &self.betas, &mut self.scratch);
            self.null.column_mut(col).copy_from_slice(&self.scratch);
            col += 1;
        }
        for j in k..n {
            self.scratch.fill(0.0);
            self.scratch[j] = 1.0;
            apply_q(self.qr.as_slice(), n, n, k, &self.betas, &mut self.scratch);
            self.null.column_mut(col).copy_from_slice(&self.scratch);
            col += 1;
        }
        debug_assert_eq!(col, n - rank);
        Ok(())
    }
}

/// In-place Householder QR of the `rows×cols` matrix stored column-major in `a` with leading
/// dimension `ld`. Afterwards `a[j.., j]` holds reflector `j`'s vector `v` (so that
/// `H_j = I − β_j v vᵀ`), the strict upper triangle holds `R` and `r_diag` its diagonal.
/// `Q = H_0 H_1 … H_{m−1}` with `m = min(rows, cols)`.
fn householder_qr(
    a: &mut [f64],
    ld: usize,
    rows: usize,
    cols: usize,
    betas: &mut [f64],
    r_diag: &mut [f64],
) {
    let m = rows.min(cols);
    for j in 0..m {
        let col = j * ld;
        let x0 = a[col + j];
        let tail: f64 = (j + 1..rows).map(|r| a[col + r] * a[col + r]).sum();
        let norm = (x0 * x0 + tail).sqrt();
        if norm == 0.0 {
            betas[j] = 0.0;
            r_diag[j] = 0.0;
            continue;
        }
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        let vtv = v0 * v0 + tail;
        let beta = 2.0 / vtv;
        a[col + j] = v0;
        for c in j + 1..cols {
            let cc = c * ld;
            let s: f64 = (j..rows).map(|r| a[col + r] * a[cc + r]).sum();
            let f = beta * s;
            for r in j..rows {
                a[cc + r] -= f * a[col + r];
            }
        }
        betas[j] = beta;
        r_diag[j] = alpha;
    }
}

/// `x ← Q x` for the `m` reflectors stored by [`householder_qr`] (`x` has `rows` entries).
fn apply_q(a: &[f64], ld: usize, rows: usize, m: usize, betas: &[f64], x: &mut [f64]) {
    for j in (0..m).rev() {
        if betas[j] == 0.0 {
            continue;
        }
        let col = j * ld;
        let s: f64 = (j..rows).map(|r| a[col + r] * x[r]).sum();
        let f = betas[j] * s;
        for r in j..rows {
            x[r] -= f * a[col + r];
        }
    }
}

/// One-sided Jacobi: rotates the columns of `w` (and identically of `v`) until they are
/// mutually orthogonal to working precision.
fn jacobi_orthogonalize_columns(
    w: &mut Matrix3<f64>,
    v: &mut Matrix3<f64>,
) -> Result<(), KernelError> {
    const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (p, q) in PAIRS {
            let alpha = w.column(p).norm_squared();
            let beta = w.column(q).norm_squared();
            let gamma = w.column(p).dot(&w.column(q));
            if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            for m in [&mut *w, &mut *v] {
                for r in 0..3 {
                    let (xp, xq) = (m[(r, p)], m[(r, q)]);
                    m[(r, p)] = c * xp - s * xq;
                    m[(r, q)] = s * xp + c * xq;
                }
            }
        }
        if !rotated {
            return Ok(());
        }
    }
    Err(KernelError::SvdDidNotConverge { sweeps: MAX_SWEEPS })
}
