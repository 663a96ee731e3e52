//! Zero-disturbance lines of a 2-joint map, traced as curves.
//!
//! A line is an integral curve of the unit zero-disturbance direction `t(c)` (map
//! coordinates `c`, arc length `s`): `dc/ds = ±t(c)`. The kernel gives `t` with an arbitrary
//! sign at every evaluation, so every stage of a step is aligned with the direction at the
//! start of the step (`t·t_ref > 0`); a step whose stages turn by more than 30° is retried
//! smaller, so the orientation can never flip silently near a singular point. Steps are
//! Dormand–Prince 5(4) with error control. A line stops at the map's edge (the last step is
//! shortened until it ends on the edge to 1e-9 of the map's diagonal), when it closes on its
//! seed, where `Z2[:, axes]` vanishes, or at a length limit.

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use serde::Serialize;

use crate::error::LineError;
use crate::local::{Local2, local2, slice_columns};
use crate::slice::MapSlice;
use edm_numeric::ode::{Dopri5, Tolerances, next_step};

/// Why one end of a traced line stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Reached the map's edge.
    Edge,
    /// Came back to its seed: the line is a closed curve.
    Closed,
    /// `Z2[:, axes]` vanished: no direction is defined there.
    Degenerate,
    /// The arc-length or step limit was reached.
    Limit,
    /// The step size fell below the minimum (a singular point).
    StepTooSmall,
    /// Came too close to another line of an evenly spaced family.
    NearOtherLine,
}

/// Settings of the tracer. Lengths are in map units (rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    pub tol: Tolerances,
    /// Longest line half (from the seed, each way).
    pub max_arc: f64,
    /// Most accepted steps per half.
    pub max_steps: usize,
    /// A line closes when it passes this close to its seed after having left it.
    pub close_tol: f64,
    /// The edge is reached when the shortened last step is below this.
    pub edge_tol: f64,
}

impl TraceOptions {
    /// Defaults scaled to a map: largest step 1/100 of the diagonal, relative tolerance 1e-10.
    pub fn for_slice(slice: &MapSlice) -> TraceOptions {
        let diag = slice.diagonal();
        TraceOptions {
            tol: Tolerances {
                rtol: 1e-10,
                atol: 1e-12 * diag,
                h_max: diag / 100.0,
                h_min: 1e-12 * diag,
            },
            max_arc: 20.0 * diag,
            max_steps: 200_000,
            close_tol: 1e-6 * diag,
            edge_tol: 1e-9 * diag,
        }
    }
}

/// A traced zero-disturbance line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZeroLine {
    /// Points in map coordinates (rad or m), in order along the line.
    pub points: Vec<[f64; 2]>,
    /// Arc length of each point from the seed (negative before it), increasing.
    pub arc: Vec<f64>,
    /// σmax at each point (rad per rad).
    pub sigma_max: Vec<f64>,
    /// Index of the seed in `points`.
    pub seed_index: usize,
    /// True if the line is a closed curve (its last point is its first).
    pub closed: bool,
    /// Why the start and the end of the line stopped.
    pub stops: [StopReason; 2],
}

impl ZeroLine {
    /// Total length (rad or m).
    pub fn length(&self) -> f64 {
        match (self.arc.first(), self.arc.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// One half of a line (from the seed outwards).
#[derive(Debug, Clone, PartialEq)]
struct Half {
    points: Vec<[f64; 2]>,
    arc: Vec<f64>,
    sigma: Vec<f64>,
    stop: StopReason,
}

/// Traces lines of one 2-joint map; owns its kernel workspace and integrator buffers.
#[derive(Debug)]
pub struct LineTracer<'m> {
    model: &'m Model,
    slice: MapSlice,
    ws: Workspace,
    q: Vec<f64>,
    ode: Dopri5,
    opts: TraceOptions,
}

/// Largest turn of the direction within one step before the step is retried smaller.
const MIN_STAGE_ALIGNMENT: f64 = 0.866; // cos 30°

impl<'m> LineTracer<'m> {
    pub fn new(
        model: &'m Model,
        slice: &MapSlice,
        opts: TraceOptions,
    ) -> Result<LineTracer<'m>, LineError> {
        if slice.dims() != 2 {
            return Err(LineError::BadJointCount(slice.joints().to_vec()));
        }
        Ok(LineTracer {
            model,
            slice: slice.clone(),
            ws: Workspace::new(model),
            q: vec![0.0; model.dof()],
            ode: Dopri5::new(2),
            opts,
        })
    }

    pub fn slice(&self) -> &MapSlice {
        &self.slice
    }
    pub fn options(&self) -> &TraceOptions {
        &self.opts
    }

    /// σmax, σmin and the zero-disturbance direction at map point `c`.
    pub fn local(&mut self, c: [f64; 2]) -> Result<Local2, LineError> {
        local_at(self.model, &self.slice, &mut self.ws, &mut self.q, &c)
    }

    /// The zero-disturbance direction at `c` with the sign that makes it point along `reference`.
    pub fn direction_along(
        &mut self,
        c: [f64; 2],
        reference: [f64; 2],
    ) -> Result<[f64; 2], LineError> {
        let l = self.local(c)?;
        let d = l
            .null_dir
            .ok_or(LineError::Degenerate { point: c.to_vec() })?;
        Ok(align(d, reference))
    }

    /// The whole line through `seed` (both ways), unless it closes first.
    pub fn trace_line(&mut self, seed: [f64; 2]) -> Result<ZeroLine, LineError> {
        self.trace_line_until(seed, &mut |_| false)
    }

    /// Like [`LineTracer::trace_line`]; `stop(c)` ends a half at an accepted point `c`
    /// (reason [`StopReason::NearOtherLine`]).
    pub fn trace_line_until(
        &mut self,
        seed: [f64; 2],
        stop: &mut dyn FnMut([f64; 2]) -> bool,
    ) -> Result<ZeroLine, LineError> {
        if !self.slice.contains(&seed) {
            return Err(LineError::OutsideMap {
                point: seed.to_vec(),
            });
        }
        let l = self.local(seed)?;
        let d = l.null_dir.ok_or(LineError::Degenerate {
            point: seed.to_vec(),
        })?;
        let forward = self.trace_half(seed, d, l.sigma_max, stop)?;
        if forward.stop == StopReason::Closed {
            return Ok(ZeroLine {
                points: forward.points,
                arc: forward.arc,
                sigma_max: forward.sigma,
                seed_index: 0,
                closed: true,
                stops: [StopReason::Closed, StopReason::Closed],
            });
        }
        let backward = self.trace_half(seed, [-d[0], -d[1]], l.sigma_max, stop)?;
        let nb = backward.points.len();
        let mut points = Vec::with_capacity(nb + forward.points.len());
        let mut arc = Vec::with_capacity(points.capacity());
        let mut sigma = Vec::with_capacity(points.capacity());
        for i in (1..nb).rev() {
            points.push(backward.points[i]);
            arc.push(-backward.arc[i]);
            sigma.push(backward.sigma[i]);
        }
        points.extend_from_slice(&forward.points);
        arc.extend_from_slice(&forward.arc);
        sigma.extend_from_slice(&forward.sigma);
        Ok(ZeroLine {
            points,
            arc,
            sigma_max: sigma,
            seed_index: nb - 1,
            closed: false,
            stops: [backward.stop, forward.stop],
        })
    }

    fn trace_half(
        &mut self,
        seed: [f64; 2],
        dir: [f64; 2],
        sigma_seed: f64,
        stop: &mut dyn FnMut([f64; 2]) -> bool,
    ) -> Result<Half, LineError> {
        let opts = self.opts;
        let mut half = Half {
            points: vec![seed],
            arc: vec![0.0],
            sigma: vec![sigma_seed],
            stop: StopReason::Limit,
        };
        let mut c = seed;
        let mut t = dir;
        let mut s = 0.0;
        let mut h = opts.tol.h_max / 10.0;
        let mut far = 0.0f64;
        let mut steps = 0usize;
        loop {
            if steps >= opts.max_steps || s >= opts.max_arc {
                half.stop = StopReason::Limit;
                return Ok(half);
            }
            if h < opts.tol.h_min {
                half.stop = StopReason::StepTooSmall;
                return Ok(half);
            }
            steps += 1;
            let attempt = self.attempt(c, t, h)?;
            let (err, alignment) = match attempt {
                Some(v) => v,
                None => {
                    half.stop = StopReason::Degenerate;
                    return Ok(half);
                }
            };
            if err > 1.0 || alignment < MIN_STAGE_ALIGNMENT {
                h = next_step(h, err.max(2.0), &opts.tol);
                continue;
            }
            let y = self.ode.y_new();
            let mut next = [y[0], y[1]];
            let mut at_edge = false;
            if !self.slice.contains(&next) {
                let alpha = exit_fraction(&self.slice, c, next);
                if alpha * h > opts.edge_tol {
                    h *= alpha;
                    continue;
                }
                next = clamp_to(&self.slice, lerp(c, next, alpha));
                at_edge = true;
            }
            let step_len = if at_edge { dist(c, next) } else { h };
            // Closing: only once the line has been away from its seed (`far` before this step).
            if far > 100.0 * opts.close_tol && segment_distance(seed, c, next) < opts.close_tol {
                half.points.push(seed);
                half.arc.push(s + dist(c, seed));
                half.sigma.push(sigma_seed);
                half.stop = StopReason::Closed;
                return Ok(half);
            }
            far = far.max(dist(seed, next));
            s += step_len;
            let l = self.local(next)?;
            half.points.push(next);
            half.arc.push(s);
            half.sigma.push(l.sigma_max);
            if at_edge {
                half.stop = StopReason::Edge;
                return Ok(half);
            }
            match l.null_dir {
                Some(d) => t = align(d, t),
                None => {
                    half.stop = StopReason::Degenerate;
                    return Ok(half);
                }
            }
            c = next;
            if stop(c) {
                half.stop = StopReason::NearOtherLine;
                return Ok(half);
            }
            h = next_step(h, err, &opts.tol);
        }
    }

    /// One Dormand–Prince attempt from `c` along `t` with step `h`: `(error norm, smallest
    /// alignment of a stage with t)`, or `None` if a stage hit a degenerate point.
    fn attempt(
        &mut self,
        c: [f64; 2],
        t: [f64; 2],
        h: f64,
    ) -> Result<Option<(f64, f64)>, LineError> {
        let LineTracer {
            model,
            slice,
            ws,
            q,
            ode,
            opts,
        } = self;
        let mut alignment = 1.0f64;
        let mut f = |_s: f64, y: &[f64], dy: &mut [f64]| -> Result<(), LineError> {
            let l = local_at(model, slice, ws, q, y)?;
            let d = l
                .null_dir
                .ok_or(LineError::Degenerate { point: y.to_vec() })?;
            let d = align(d, t);
            alignment = alignment.min(d[0] * t[0] + d[1] * t[1]);
            dy[0] = d[0];
            dy[1] = d[1];
            Ok(())
        };
        match ode.try_step(&mut f, 0.0, &c, h, &opts.tol) {
            Ok(err) => Ok(Some((err, alignment))),
            Err(LineError::Degenerate { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Integrates the line from `seed`, starting along `initial` (aligned with the null
    /// direction there), landing exactly on each arc length in `arcs` (increasing, ≥ 0).
    /// Returns the points; no edge or closing checks (the caller knows the line's extent).
    pub fn integrate_arcs(
        &mut self,
        seed: [f64; 2],
        initial: [f64; 2],
        arcs: &[f64],
    ) -> Result<Vec<[f64; 2]>, LineError> {
        let mut out = Vec::with_capacity(arcs.len());
        let mut c = seed;
        let mut t = self.direction_along(seed, initial)?;
        let mut s = 0.0;
        let mut h = self.opts.tol.h_max / 10.0;
        for &target in arcs {
            while target - s > 0.0 {
                let remaining = target - s;
                let step = h.min(remaining);
                let (err, alignment) = self
                    .attempt(c, t, step)?
                    .ok_or(LineError::Degenerate { point: c.to_vec() })?;
                if err > 1.0 || alignment < MIN_STAGE_ALIGNMENT {
                    h = next_step(step, err.max(2.0), &self.opts.tol);
                    if h < self.opts.tol.h_min {
                        return Err(LineError::Degenerate { point: c.to_vec() });
                    }
                    continue;
                }
                let y = self.ode.y_new();
                let next = [y[0], y[1]];
                s = if step >= remaining { target } else { s + step };
                t = self.direction_along(next, t)?;
                c = next;
                h = next_step(step, err, &self.opts.tol).max(if step >= remaining {
                    h
                } else {
                    0.0
                });
            }
            out.push(c);
        }
        Ok(out)
    }
}

fn local_at(
    model: &Model,
    slice: &MapSlice,
    ws: &mut Workspace,
    q: &mut [f64],
    c: &[f64],
) -> Result<Local2, LineError> {
    slice.full_q(c, q);
    disturbance_matrix(model, ws, q)?;
    let cols = slice_columns(ws, slice.joints());
    Ok(local2(&cols[0], &cols[1]))
}

fn align(d: [f64; 2], reference: [f64; 2]) -> [f64; 2] {
    if d[0] * reference[0] + d[1] * reference[1] < 0.0 {
        [-d[0], -d[1]]
    } else {
        d
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// Distance from `p` to the segment `[a, b]`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, lerp(a, b, t))
}

/// Fraction of the chord `a → b` (a inside, b outside) at which it leaves the box.
fn exit_fraction(slice: &MapSlice, a: [f64; 2], b: [f64; 2]) -> f64 {
    let mut alpha = 1.0f64;
    for (axis, &(lo, hi)) in slice.ranges().iter().enumerate() {
        let d = b[axis] - a[axis];
        if b[axis] > hi && d > 0.0 {
            alpha = alpha.min((hi - a[axis]) / d);
        }
        if b[axis] < lo && d < 0.0 {
            alpha = alpha.min((lo - a[axis]) / d);
        }
    }
    alpha.clamp(0.0, 1.0)
}

fn clamp_to(slice: &MapSlice, c: [f64; 2]) -> [f64; 2] {
    let r = slice.ranges();
    [c[0].clamp(r[0].0, r[0].1), c[1].clamp(r[1].0, r[1].1)]
}
