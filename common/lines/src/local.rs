//! `Z2` restricted to a map's joints: its singular values and (near-)null directions.
//!
//! With the joints that are not axes held still, the attitude disturbance of a map move
//! `δc` (map coordinates) is `Z2[:, axes] δc`: a 3×k matrix `M` (k = 2 or 3). Its singular
//! values come from the k×k Gram matrix `MᵀM`, but the directions are taken so that no
//! information is lost to squaring: for k = 2 the *largest* direction is the well-conditioned
//! eigenvector and the zero-disturbance direction is its perpendicular; `σmin = |m₁ × m₂| / σmax`
//! exactly (the area of the parallelogram), not `√λmin`.

use edm_dynamics::{RANK_RELATIVE_TOLERANCE, Workspace};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// The columns of `Z2` (rad per rad, spacecraft body axes) of the given joints (at most 3).
/// `Z` in `ws` is current.
pub fn slice_columns(ws: &Workspace, joints: &[usize]) -> [Vector3<f64>; 3] {
    let z2 = ws.z2();
    let mut cols = [Vector3::zeros(); 3];
    for (c, &j) in cols.iter_mut().zip(joints) {
        *c = Vector3::new(z2[(0, j)], z2[(1, j)], z2[(2, j)]);
    }
    cols
}

/// Disturbance of a 2-joint map at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Local2 {
    /// Largest singular value (rad of spacecraft rotation per rad of joint motion).
    pub sigma_max: f64,
    /// Smallest singular value (0 for planar systems: a true zero-disturbance direction).
    pub sigma_min: f64,
    /// Unit map-space direction of least disturbance (sign arbitrary); `None` where
    /// `σmax = 0` (no direction is defined).
    pub null_dir: Option<[f64; 2]>,
}

/// The 2-joint decomposition from the two columns `a`, `b` of `Z2`.
pub fn local2(a: &Vector3<f64>, b: &Vector3<f64>) -> Local2 {
    let (g11, g12, g22) = (a.dot(a), a.dot(b), b.dot(b));
    let half_diff = 0.5 * (g11 - g22);
    let lambda_max = 0.5 * (g11 + g22) + (half_diff * half_diff + g12 * g12).sqrt();
    if lambda_max <= 0.0 || !lambda_max.is_finite() {
        return Local2 {
            sigma_max: 0.0,
            sigma_min: 0.0,
            null_dir: None,
        };
    }
    let sigma_max = lambda_max.sqrt();
    let sigma_min = a.cross(b).norm() / sigma_max;
    // Eigenvector of λmax: two algebraically equal forms, take the better conditioned.
    let v1 = (g12, lambda_max - g11);
    let v2 = (lambda_max - g22, g12);
    let (x, y) = if v1.0.hypot(v1.1) >= v2.0.hypot(v2.1) {
        v1
    } else {
        v2
    };
    let norm = x.hypot(y);
    let null_dir = if norm > 0.0 {
        Some([-y / norm, x / norm])
    } else {
        // a ⟂ b with equal norms: every direction is a largest one; none is null.
        None
    };
    Local2 {
        sigma_max,
        sigma_min,
        null_dir,
    }
}

/// Disturbance of a 3-joint map at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Local3 {
    /// Singular values, descending (rad per rad).
    pub sigma: [f64; 3],
    /// Numerical rank (relative tolerance [`RANK_RELATIVE_TOLERANCE`]).
    pub rank: usize,
    /// Orthonormal map-space directions matching `sigma` (columns).
    pub directions: Matrix3<f64>,
}

impl Local3 {
    /// Projects `u` onto the null space (the span of the directions past the rank).
    pub fn project_null(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let mut p = *u;
        for i in 0..self.rank {
            let d = self.directions.column(i);
            p -= d * d.dot(u);
        }
        p
    }
}

/// The 3-joint decomposition of the 3×3 matrix with columns `cols`.
pub fn local3(cols: &[Vector3<f64>; 3]) -> Local3 {
    let m = Matrix3::from_columns(cols);
    let gram = m.transpose() * m;
    let eig = SymmetricEigen::new(gram);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let mut sigma = [0.0; 3];
    let mut directions = Matrix3::zeros();
    for (dst, &src) in order.iter().enumerate() {
        sigma[dst] = eig.eigenvalues[src].max(0.0).sqrt();
        directions.set_column(dst, &eig.eigenvectors.column(src));
    }
    // Re-orthonormalise the leading direction against rounding, then recompute the singular
    // values as |M d| (no squaring for the reported values).
    for i in 0..3 {
        sigma[i] = (m * directions.column(i)).norm();
    }
    let rank = if sigma[0] > 0.0 {
        sigma
            .iter()
            .filter(|&&s| s > RANK_RELATIVE_TOLERANCE * sigma[0])
            .count()
    } else {
        0
    };
    Local3 {
        sigma,
        rank,
        directions,
    }
}
