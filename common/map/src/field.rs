//! σmax fields on 2-D and 3-D grids, computed in parallel (rayon; each worker owns a kernel
//! [`Workspace`]).

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use rayon::prelude::*;

use crate::error::MapError;
use crate::progress::Progress;
use edm_lines::MapSlice;
use edm_lines::local::{local2, local3, slice_columns};

/// Grid coordinates of axis `range` with `n ≥ 2` nodes, both ends included.
pub fn grid_axis(range: (f64, f64), n: usize) -> Vec<f64> {
    let (lo, hi) = range;
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A 2-joint map sampled on an `nx × ny` grid (row-major: index `iy * nx + ix`).
#[derive(Debug, Clone, PartialEq)]
pub struct Field2 {
    pub slice: MapSlice,
    /// Node coordinates of axis 0 (rad or m).
    pub x: Vec<f64>,
    /// Node coordinates of axis 1 (rad or m).
    pub y: Vec<f64>,
    /// Largest singular value of `Z2[:, axes]` (rad of spacecraft rotation per rad of joint motion).
    pub sigma_max: Vec<f64>,
    /// Smallest singular value (0 where a true zero-disturbance direction exists).
    pub sigma_min: Vec<f64>,
    /// Unit zero- (least-) disturbance direction in map coordinates, sign arbitrary; `[NaN; 2]`
    /// where undefined.
    pub null_dir: Vec<[f64; 2]>,
}

impl Field2 {
    pub fn nx(&self) -> usize {
        self.x.len()
    }
    pub fn ny(&self) -> usize {
        self.y.len()
    }
    /// `(min, max)` of σmax over the grid.
    pub fn sigma_range(&self) -> (f64, f64) {
        min_max(&self.sigma_max)
    }
    /// σmax at a map point by bilinear interpolation (clamped to the grid).
    pub fn sigma_at(&self, c: [f64; 2]) -> f64 {
        bilinear(&self.x, &self.y, &self.sigma_max, c)
    }
}

/// `(min, max)` of finite values (`(0, 0)` if none).
/// `(min, max)` of finite values (`(0, 0)` if none).
pub fn min_max_pub(v: &[f64]) -> (f64, f64) {
    min_max(v)
}

pub(crate) fn min_max(v: &[f64]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &x in v.iter().filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi { (0.0, 0.0) } else { (lo, hi) }
}

fn locate(axis: &[f64], v: f64) -> (usize, f64) {
    let n = axis.len();
    let (lo, hi) = (axis[0], axis[n - 1]);
    let u = ((v - lo) / (hi - lo) * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
    let i = (u.floor() as usize).min(n - 2);
    (i, u - i as f64)
}

fn bilinear(x: &[f64], y: &[f64], values: &[f64], c: [f64; 2]) -> f64 {
    let nx = x.len();
    let (ix, fx) = locate(x, c[0]);
    let (iy, fy) = locate(y, c[1]);
    let v = |i: usize, j: usize| values[j * nx + i];
    (1.0 - fy) * ((1.0 - fx) * v(ix, iy) + fx * v(ix + 1, iy))
        + fy * ((1.0 - fx) * v(ix, iy + 1) + fx * v(ix + 1, iy + 1))
}

/// Computes the 2-joint field on an `nx × ny` grid over the slice's ranges.
pub fn compute_field2(
    model: &Model,
    slice: &MapSlice,
    nx: usize,
    ny: usize,
    progress: &dyn Progress,
) -> Result<Field2, MapError> {
    if slice.dims() != 2 {
        return Err(MapError::BadJointCount(slice.joints().to_vec()));
    }
    if nx < 2 || ny < 2 {
        return Err(MapError::BadResolution(nx.min(ny)));
    }
    let x = grid_axis(slice.ranges()[0], nx);
    let y = grid_axis(slice.ranges()[1], ny);
    progress.start("σmax field", ny as u64);
    let rows: Vec<Vec<(f64, f64, [f64; 2])>> = (0..ny)
        .into_par_iter()
        .map_init(
            || (Workspace::new(model), vec![0.0; model.dof()]),
            |(ws, q), iy| {
                let mut row = Vec::with_capacity(nx);
                for &xv in &x {
                    slice.full_q(&[xv, y[iy]], q);
                    disturbance_matrix(model, ws, q)?;
                    let cols = slice_columns(ws, slice.joints());
                    let l = local2(&cols[0], &cols[1]);
                    row.push((
                        l.sigma_max,
                        l.sigma_min,
                        l.null_dir.unwrap_or([f64::NAN; 2]),
                    ));
                }
                progress.advance(1);
                Ok(row)
            },
        )
        .collect::<Result<_, MapError>>()?;
    progress.finish();
    let mut field = Field2 {
        slice: slice.clone(),
        x,
        y,
        sigma_max: Vec::with_capacity(nx * ny),
        sigma_min: Vec::with_capacity(nx * ny),
        null_dir: Vec::with_capacity(nx * ny),
    };
    for (s, m, d) in rows.into_iter().flatten() {
        field.sigma_max.push(s);
        field.sigma_min.push(m);
        field.null_dir.push(d);
    }
    Ok(field)
}

/// A 3-joint map sampled on an `nx × ny × nz` grid (index `(iz * ny + iy) * nx + ix`).
#[derive(Debug, Clone, PartialEq)]
pub struct Field3 {
    pub slice: MapSlice,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    /// Singular values of `Z2[:, axes]`, descending (rad per rad), per node.
    pub sigma: Vec<[f64; 3]>,
    /// Numerical rank of `Z2[:, axes]` per node.
    pub rank: Vec<u8>,
}

impl Field3 {
    /// `(min, max)` of σmax over the grid.
    pub fn sigma_max_range(&self) -> (f64, f64) {
        let s: Vec<f64> = self.sigma.iter().map(|s| s[0]).collect();
        min_max(&s)
    }
}

/// Computes the 3-joint field on an `n × n × n` grid (`n` per axis, given as `[nx, ny, nz]`).
pub fn compute_field3(
    model: &Model,
    slice: &MapSlice,
    n: [usize; 3],
    progress: &dyn Progress,
) -> Result<Field3, MapError> {
    if slice.dims() != 3 {
        return Err(MapError::BadJointCount(slice.joints().to_vec()));
    }
    if n.iter().any(|&k| k < 2) {
        return Err(MapError::BadResolution(
            n.iter().copied().min().unwrap_or(0),
        ));
    }
    let x = grid_axis(slice.ranges()[0], n[0]);
    let y = grid_axis(slice.ranges()[1], n[1]);
    let z = grid_axis(slice.ranges()[2], n[2]);
    progress.start("σmax field (3-D)", (n[1] * n[2]) as u64);
    let rows: Vec<Vec<([f64; 3], u8)>> = (0..n[1] * n[2])
        .into_par_iter()
        .map_init(
            || (Workspace::new(model), vec![0.0; model.dof()]),
            |(ws, q), row| {
                let (iy, iz) = (row % n[1], row / n[1]);
                let mut out = Vec::with_capacity(n[0]);
                for &xv in &x {
                    slice.full_q(&[xv, y[iy], z[iz]], q);
                    disturbance_matrix(model, ws, q)?;
                    let l = local3(&slice_columns(ws, slice.joints()));
                    out.push((l.sigma, l.rank as u8));
                }
                progress.advance(1);
                Ok(out)
            },
        )
        .collect::<Result<_, MapError>>()?;
    progress.finish();
    let (sigma, rank) = rows.into_iter().flatten().unzip();
    Ok(Field3 {
        slice: slice.clone(),
        x,
        y,
        z,
        sigma,
        rank,
    })
}
