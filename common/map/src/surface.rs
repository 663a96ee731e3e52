//! The zero-disturbance surface of a 3-joint map through a point, as a triangle mesh.
//!
//! For a redundant planar arm `Ker(Z2)` is a plane at every point of the 3-joint map (the
//! paper's Figure 11). This plane field is in general *not integrable* (the disturbance
//! 1-form `ω = Z2 dq` has `ω ∧ dω ≠ 0`: the tests measure it), so no surface is tangent to it
//! everywhere and "the surface through I" must be defined by a construction. Ours is a grid of
//! the paper's own projected-direction curves: with `u₁, u₂` an orthonormal basis of
//! `Ker(Z2)` at the point `I`, the *spine* is the integral curve of `P(c)u₁ / |P(c)u₁|`
//! through `I` (`P(c)` the projector onto `Ker` at `c`), and from every spine vertex a *rib*
//! is the integral curve of `P(c)u₂ / |P(c)u₂|`. Both fields are smooth and sign-free (they
//! project fixed vectors), so curves of one family never cross; vertices sit at equal arc
//! length along them. Every vertex is reached from `I` by a path (spine, then rib) whose
//! tangent lies in `Ker(Z2)` everywhere: a zero-disturbance path. Grid edges along the curves
//! are zero-disturbance to the chord error; edges across ribs are not exactly (that is the
//! non-integrability), and the tests report by how much. A curve stops at the map's edge or
//! where the projected vector gets short (`|P u| < min_projection`: the plane turned away).

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::MapError;
use crate::progress::Progress;
use edm_lines::MapSlice;
use edm_lines::local::{Local3, local3, slice_columns};
use edm_numeric::ode::{Dopri5, Tolerances};

/// Settings of the surface construction. Lengths in map units (rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceOptions {
    /// Arc length between neighbouring vertices along the spine and along ribs.
    pub spacing: f64,
    /// Vertices each way from `I` along the spine, and each way from the spine along ribs.
    pub half_counts: [usize; 2],
    /// Integrator tolerances (`h_max` is capped at `spacing`).
    pub tol: Tolerances,
    /// A curve stops where `|P u|` falls below this.
    pub min_projection: f64,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        SurfaceOptions {
            spacing: 0.05,
            half_counts: [30, 30],
            tol: Tolerances {
                rtol: 1e-11,
                atol: 1e-13,
                h_max: 0.05,
                h_min: 1e-12,
            },
            min_projection: 0.3,
        }
    }
}

/// The mesh: vertices in map coordinates, σmax per vertex, triangles by vertex index.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceMesh {
    /// The point the surface passes through (map coordinates).
    pub through: [f64; 3],
    /// `u₁` and `u₂`: the fixed vectors projected for the spine and the ribs.
    pub spine_vector: [f64; 3],
    pub rib_vector: [f64; 3],
    pub spacing: f64,
    /// Grid size: (spine vertices, rib vertices), `2·half_count + 1` each.
    pub grid_size: [usize; 2],
    /// Vertex index of grid node `(i, j)` at `i * grid_size[1] + j` (`i` along the spine,
    /// `j` along the rib), `None` where a curve stopped early.
    pub grid: Vec<Option<u32>>,
    pub vertices: Vec<[f64; 3]>,
    /// σmax of `Z2[:, axes]` at each vertex (rad per rad).
    pub sigma_max: Vec<f64>,
    pub triangles: Vec<[u32; 3]>,
}

impl SurfaceMesh {
    /// The vertex at grid node `(i, j)`.
    pub fn node(&self, i: usize, j: usize) -> Option<[f64; 3]> {
        self.grid
            .get(i * self.grid_size[1] + j)
            .copied()
            .flatten()
            .map(|v| self.vertices[v as usize])
    }
}

/// Curves of a projected fixed vector through a 3-joint map.
struct Flow<'m> {
    model: &'m Model,
    slice: &'m MapSlice,
    ws: Workspace,
    q: Vec<f64>,
    ode: Dopri5,
}

impl<'m> Flow<'m> {
    fn new(model: &'m Model, slice: &'m MapSlice) -> Self {
        Flow {
            model,
            slice,
            ws: Workspace::new(model),
            q: vec![0.0; model.dof()],
            ode: Dopri5::new(3),
        }
    }

    fn local(&mut self, c: &[f64]) -> Result<Local3, MapError> {
        self.slice.full_q(c, &mut self.q);
        disturbance_matrix(self.model, &mut self.ws, &self.q)?;
        Ok(local3(&slice_columns(&self.ws, self.slice.joints())))
    }

    /// Vertices at arc lengths `spacing, 2·spacing, …` (up to `count`) along `sign·P u/|P u|`
    /// from `start`; fewer if the curve leaves the map or `|P u|` gets short.
    fn curve(
        &mut self,
        start: [f64; 3],
        u: Vector3<f64>,
        sign: f64,
        count: usize,
        opts: &SurfaceOptions,
    ) -> Result<Vec<[f64; 3]>, MapError> {
        let Flow {
            model,
            slice,
            ws,
            q,
            ode,
        } = self;
        let mut f = |_s: f64, y: &[f64], dy: &mut [f64]| -> Result<(), MapError> {
            slice.full_q(y, q);
            disturbance_matrix(model, ws, q)?;
            let l = local3(&slice_columns(ws, slice.joints()));
            let p = l.project_null(&u);
            let norm = p.norm();
            if norm < opts.min_projection {
                return Err(MapError::Degenerate { point: y.to_vec() });
            }
            for i in 0..3 {
                dy[i] = sign * p[i] / norm;
            }
            Ok(())
        };
        let mut tol = opts.tol;
        tol.h_max = tol.h_max.min(opts.spacing);
        let mut y = start;
        let mut h = tol.h_max;
        let mut out = Vec::with_capacity(count);
        for k in 0..count {
            let s0 = k as f64 * opts.spacing;
            match ode.integrate_to(&mut f, s0, &mut y, s0 + opts.spacing, h, &tol) {
                Ok(Some(next_h)) => h = next_h,
                Ok(None) | Err(MapError::Degenerate { .. }) => break,
                Err(e) => return Err(e),
            }
            if !slice.contains(&y) {
                break;
            }
            out.push(y);
        }
        Ok(out)
    }
}

/// One rib: per grid node, the vertex and its σmax (`None` past where the rib stopped).
type RibRow = Vec<Option<([f64; 3], f64)>>;

/// The zero-disturbance surface through `through` (map coordinates of a 3-joint slice).
pub fn zero_disturbance_surface(
    model: &Model,
    slice: &MapSlice,
    through: [f64; 3],
    opts: SurfaceOptions,
    progress: &dyn Progress,
) -> Result<SurfaceMesh, MapError> {
    if slice.dims() != 3 {
        return Err(MapError::BadJointCount(slice.joints().to_vec()));
    }
    if !slice.contains(&through) {
        return Err(MapError::OutsideMap {
            point: through.to_vec(),
        });
    }
    let mut flow = Flow::new(model, slice);
    let l0 = flow.local(&through)?;
    if l0.rank > 1 {
        return Err(MapError::NotASurface {
            point: through.to_vec(),
            rank: l0.rank,
        });
    }
    // Orthonormal basis of Ker at I: the directions past the rank (rank 0: any two axes).
    let u1: Vector3<f64> = l0.directions.column(1).into_owned();
    let u2: Vector3<f64> = l0.directions.column(2).into_owned();
    let [a, b] = opts.half_counts;
    let (ni, nj) = (2 * a + 1, 2 * b + 1);

    // Spine: index i = a is I; i > a forwards along u1, i < a backwards.
    let mut spine: Vec<Option<[f64; 3]>> = vec![None; ni];
    spine[a] = Some(through);
    for (k, v) in flow
        .curve(through, u1, 1.0, a, &opts)?
        .into_iter()
        .enumerate()
    {
        spine[a + 1 + k] = Some(v);
    }
    for (k, v) in flow
        .curve(through, u1, -1.0, a, &opts)?
        .into_iter()
        .enumerate()
    {
        spine[a - 1 - k] = Some(v);
    }

    // Ribs, in parallel: one row of the grid per spine vertex.
    progress.start("zero-disturbance surface", ni as u64);
    let rows: Vec<RibRow> = spine
        .par_iter()
        .map_init(
            || Flow::new(model, slice),
            |flow, s| -> Result<RibRow, MapError> {
                let mut row = vec![None; nj];
                if let Some(s) = *s {
                    row[b] = Some(s);
                    for (k, v) in flow.curve(s, u2, 1.0, b, &opts)?.into_iter().enumerate() {
                        row[b + 1 + k] = Some(v);
                    }
                    for (k, v) in flow.curve(s, u2, -1.0, b, &opts)?.into_iter().enumerate() {
                        row[b - 1 - k] = Some(v);
                    }
                }
                let mut out = vec![None; nj];
                for (o, v) in out.iter_mut().zip(row) {
                    if let Some(v) = v {
                        *o = Some((v, flow.local(&v)?.sigma[0]));
                    }
                }
                progress.advance(1);
                Ok(out)
            },
        )
        .collect::<Result<_, MapError>>()?;
    progress.finish();

    let mut grid = vec![None; ni * nj];
    let mut vertices = Vec::new();
    let mut sigma_max = Vec::new();
    for (i, row) in rows.into_iter().enumerate() {
        for (j, v) in row.into_iter().enumerate() {
            if let Some((p, s)) = v {
                grid[i * nj + j] = Some(vertices.len() as u32);
                vertices.push(p);
                sigma_max.push(s);
            }
        }
    }
    let mut triangles = Vec::new();
    for i in 0..ni - 1 {
        for j in 0..nj - 1 {
            let g = |ii: usize, jj: usize| grid[ii * nj + jj];
            if let (Some(v00), Some(v10), Some(v01), Some(v11)) =
                (g(i, j), g(i + 1, j), g(i, j + 1), g(i + 1, j + 1))
            {
                triangles.push([v00, v10, v11]);
                triangles.push([v00, v11, v01]);
            }
        }
    }
    Ok(SurfaceMesh {
        through,
        spine_vector: [u1.x, u1.y, u1.z],
        rib_vector: [u2.x, u2.y, u2.z],
        spacing: opts.spacing,
        grid_size: [ni, nj],
        grid,
        vertices,
        sigma_max,
        triangles,
    })
}
