//! Evenly spaced families of zero-disturbance lines covering a 2-joint map.

use edm_lines::local::Local2;
use edm_lines::{LineTracer, MapSlice, TraceOptions, ZeroLine};
use edm_model::Model;

use crate::error::MapError;
use crate::progress::Progress;

/// Euclidean distance of two points (normalised map coordinates).
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Settings of an evenly spaced family of lines (Jobard–Lefer seeding, simplified).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyOptions {
    /// Separation of neighbouring lines as a fraction of each axis range.
    pub separation: f64,
    /// A line stops when it comes closer than `test_ratio · separation` to another line.
    pub test_ratio: f64,
}

impl Default for FamilyOptions {
    fn default() -> Self {
        FamilyOptions {
            separation: 1.0 / 28.0,
            test_ratio: 0.5,
        }
    }
}

/// Occupancy grid of line points in normalised map coordinates (each axis range → [0, 1]).
struct Occupancy {
    cell: f64,
    n: usize,
    cells: Vec<Vec<[f64; 2]>>,
}

impl Occupancy {
    fn new(cell: f64) -> Occupancy {
        let n = (1.0 / cell).ceil() as usize + 1;
        Occupancy {
            cell,
            n,
            cells: vec![Vec::new(); n * n],
        }
    }
    fn index(&self, u: [f64; 2]) -> (usize, usize) {
        let f = |v: f64| ((v / self.cell).floor().max(0.0) as usize).min(self.n - 1);
        (f(u[0]), f(u[1]))
    }
    fn insert(&mut self, u: [f64; 2]) {
        let (i, j) = self.index(u);
        self.cells[j * self.n + i].push(u);
    }
    fn near(&self, u: [f64; 2], radius: f64) -> bool {
        let (i, j) = self.index(u);
        let r = (radius / self.cell).ceil() as usize;
        for jj in j.saturating_sub(r)..=(j + r).min(self.n - 1) {
            for ii in i.saturating_sub(r)..=(i + r).min(self.n - 1) {
                if self.cells[jj * self.n + ii]
                    .iter()
                    .any(|p| dist(*p, u) < radius)
                {
                    return true;
                }
            }
        }
        false
    }
}

/// An evenly spaced family of zero-disturbance lines covering the map, the line through
/// `through` (map coordinates) first if given. Lines are traced with the kernel directly (not
/// from a grid), so their accuracy does not depend on any field resolution.
pub fn trace_family(
    model: &Model,
    slice: &MapSlice,
    family: FamilyOptions,
    opts: TraceOptions,
    through: Option<[f64; 2]>,
    progress: &dyn Progress,
) -> Result<Vec<ZeroLine>, MapError> {
    let ranges = slice.ranges().to_vec();
    let norm = |c: [f64; 2]| {
        [
            (c[0] - ranges[0].0) / (ranges[0].1 - ranges[0].0),
            (c[1] - ranges[1].0) / (ranges[1].1 - ranges[1].0),
        ]
    };
    let sep = family.separation.clamp(1e-3, 0.5);
    let min_range = (ranges[0].1 - ranges[0].0).min(ranges[1].1 - ranges[1].0);
    let mut opts = opts;
    opts.tol.h_max = opts.tol.h_max.min(0.5 * sep * min_range);
    let mut tracer = LineTracer::new(model, slice, opts)?;
    let mut occupancy = Occupancy::new(sep);
    let n_seed = (1.0 / sep).round() as usize;
    let mut seeds: Vec<[f64; 2]> = Vec::new();
    if let Some(c) = through {
        seeds.push(c);
    }
    for j in 0..n_seed {
        for i in 0..n_seed {
            let u = [
                (i as f64 + 0.5) / n_seed as f64,
                (j as f64 + 0.5) / n_seed as f64,
            ];
            seeds.push([
                ranges[0].0 + u[0] * (ranges[0].1 - ranges[0].0),
                ranges[1].0 + u[1] * (ranges[1].1 - ranges[1].0),
            ]);
        }
    }
    progress.start("zero-disturbance lines", seeds.len() as u64);
    let mut lines = Vec::new();
    let d_test = family.test_ratio * sep;
    for seed in seeds {
        progress.advance(1);
        if occupancy.near(norm(seed), 0.9 * sep) {
            continue;
        }
        match tracer.local(seed)? {
            Local2 {
                null_dir: Some(_), ..
            } => {}
            _ => continue,
        }
        let occ = &occupancy;
        let mut stop = |c: [f64; 2]| occ.near(norm(c), d_test);
        let line = tracer.trace_line_until(seed, &mut stop)?;
        for p in &line.points {
            occupancy.insert(norm(*p));
        }
        lines.push(line);
    }
    progress.finish();
    Ok(lines)
}
