//! The hot-spot method, automated: the path between two joint configurations that minimises
//! `J = ∫ |Z2(q) dq| + λ ∫ |dq|` — total rotational disturbance (rad) plus a small length
//! weight `λ` (rad of disturbance per rad of joint motion; by default 2 % of the mean σmax
//! over the grid, so that among near-equal disturbances the shorter path wins and zero-cost
//! detours along zero-disturbance lines stay bounded).
//!
//! 1. Dijkstra on a regular grid over the joints' ranges; edges to every neighbour offset with
//!    entries in `[−K, K]` and coprime entries (K = 3 in 2-D: 32 directions; K = 2 in 3-D),
//!    edge cost by the trapezoid rule from `Z2` precomputed at the nodes.
//! 2. The grid path, resampled to a few waypoints by arc length, becomes a natural cubic
//!    spline (C², so that wheel torques stay finite); a pattern search moves the interior
//!    waypoints while the exact `J` of the spline (composite Simpson) decreases.
//!    The spline must stay in the search box (by default the joint limits). The cool band
//!    of a planar arm is the folded arm, at the elbow's limit, so a spline through waypoints
//!    along it overshoots: the interior waypoints are then pulled inside the box by a
//!    growing margin (1 mrad … 0.3 rad) until the spline, checked densely, stays in it; one
//!    that cannot is not returned.
//! 3. The result is compared with the straight line by the same `J`; the better one is
//!    returned, and the report says which. (Since the straight line is the shortest, a lower
//!    `J` also means a lower disturbance.)

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use serde::Serialize;

use crate::error::PlanError;
use crate::path::{JointPath, PathPoint, SplinePath, StraightPath, dist};

/// Settings of the hot-spot search.
#[derive(Debug, Clone, PartialEq)]
pub struct HotSpotOptions {
    /// Grid nodes per joint (0: 121 for 2 joints, 31 for 3).
    pub resolution: usize,
    /// `λ` as a fraction of the mean σmax over the grid.
    pub length_weight_ratio: f64,
    /// Waypoints of the refined spline, ends included.
    pub waypoints: usize,
    /// Pattern-search sweeps (the step halves every sweep).
    pub sweeps: usize,
    /// Search box per joint (rad or m); default: the joint limits, else ±π.
    pub ranges: Option<Vec<(f64, f64)>>,
}

impl Default for HotSpotOptions {
    fn default() -> Self {
        HotSpotOptions {
            resolution: 0,
            length_weight_ratio: 0.02,
            waypoints: 16,
            sweeps: 8,
            ranges: None,
        }
    }
}

/// Which path the method returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HotSpotChoice {
    /// The refined graph-search path.
    Searched,
    /// The straight line (the search found nothing better).
    Straight,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HotSpotReport {
    pub chosen: HotSpotChoice,
    /// `λ` (rad per rad).
    pub length_weight: f64,
    /// The search's own estimates of `∫|Z2 dq|` (rad, a quadrature along the geometric
    /// path, used to choose it) and `J` of the refined search path and of the straight line.
    /// The disturbance of the returned trajectory is `Metrics::rotational_disturbance_rad`
    /// (Simpson over the timed samples); the two agree to the quadratures' accuracy.
    #[serde(rename = "search_estimate_disturbance_rad")]
    pub searched_disturbance_rad: f64,
    #[serde(rename = "search_estimate_cost")]
    pub searched_cost: f64,
    #[serde(rename = "straight_estimate_disturbance_rad")]
    pub straight_disturbance_rad: f64,
    #[serde(rename = "straight_estimate_cost")]
    pub straight_cost: f64,
    /// `J` of the raw grid path (trapezoid rule on the grid).
    pub grid_cost: f64,
    pub grid_resolution: usize,
    /// The refined spline's waypoints (rad).
    pub waypoints: Vec<Vec<f64>>,
    /// Whether the refined spline stays in the search box (else the straight line is
    /// returned).
    pub searched_within_box: bool,
}

/// The returned path.
#[derive(Debug, Clone, PartialEq)]
pub enum HotSpotPath {
    Searched(SplinePath),
    Straight(StraightPath),
}

impl JointPath for HotSpotPath {
    fn length(&self) -> f64 {
        match self {
            HotSpotPath::Searched(p) => p.length(),
            HotSpotPath::Straight(p) => p.length(),
        }
    }
    fn sample(&mut self, s: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        match self {
            HotSpotPath::Searched(p) => p.sample(s),
            HotSpotPath::Straight(p) => p.sample(s),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    cost: f64,
    node: usize,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost)
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Evaluates `J` and the disturbance of paths with the kernel.
struct CostEval<'m> {
    model: &'m Model,
    ws: Workspace,
    lambda: f64,
    /// The search box per joint (rad or m).
    ranges: Vec<(f64, f64)>,
}

impl CostEval<'_> {
    /// How far `q` lies outside the search box shrunk by `inset` on every side (sum over
    /// joints, rad or m; 0 inside).
    fn outside(&self, q: &[f64], inset: f64) -> f64 {
        q.iter()
            .zip(&self.ranges)
            .map(|(&x, &(lo, hi))| (lo + inset - x).max(0.0) + (x - hi + inset).max(0.0))
            .sum()
    }

    /// How far a spline leaves the box; 0 proves it stays inside. Sampled `per_knot` times
    /// per span against the box shrunk by `max|q''| h²/8` — the most a function with that
    /// curvature can bulge between samples `h` apart (`q''` is linear in a span, so its
    /// largest magnitude is at a knot).
    fn largest_outside(&self, sp: &SplinePath, per_knot: usize) -> f64 {
        let knots = knots_of(sp);
        let mut worst = 0.0_f64;
        for k in 0..knots.len() - 1 {
            let curvature = [knots[k], knots[k + 1]]
                .iter()
                .flat_map(|&s| sp.eval(s).ddq)
                .fold(0.0_f64, |a, v| a.max(v.abs()));
            let h = (knots[k + 1] - knots[k]) / per_knot as f64;
            let slack = curvature * h * h / 8.0;
            for i in 0..=per_knot {
                let s = knots[k] + h * i as f64;
                worst = worst.max(self.outside(&sp.eval(s).q, slack));
            }
        }
        worst
    }

    /// `|Z2(q) v|` (rad per unit of the path parameter).
    fn rate(&mut self, q: &[f64], v: &[f64]) -> Result<f64, PlanError> {
        disturbance_matrix(self.model, &mut self.ws, q)?;
        let z2 = self.ws.z2();
        let mut w = [0.0; 3];
        for (r, wr) in w.iter_mut().enumerate() {
            *wr = (0..q.len()).map(|j| z2[(r, j)] * v[j]).sum();
        }
        Ok((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt())
    }

    /// `(∫|Z2 q'| ds, J)` of a spline, composite Simpson with `per_knot` intervals per knot
    /// span.
    fn spline(&mut self, sp: &SplinePath, per_knot: usize) -> Result<(f64, f64), PlanError> {
        let knots = knots_of(sp);
        let (mut d, mut l) = (0.0, 0.0);
        for k in 0..knots.len() - 1 {
            let (a, b) = (knots[k], knots[k + 1]);
            let m = 2 * per_knot.div_ceil(2);
            let h = (b - a) / m as f64;
            for i in 0..=m {
                let wgt = if i == 0 || i == m {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                } * h
                    / 3.0;
                let p = sp.eval(a + i as f64 * h);
                d += wgt * self.rate(&p.q, &p.dq)?;
                l += wgt * p.dq.iter().map(|x| x * x).sum::<f64>().sqrt();
            }
        }
        Ok((d, d + self.lambda * l))
    }

    /// `(∫|Z2 dq|, J)` of the straight segment, composite Simpson with `m` intervals.
    fn straight(&mut self, a: &[f64], b: &[f64], m: usize) -> Result<(f64, f64), PlanError> {
        let l = dist(a, b);
        if l == 0.0 {
            return Ok((0.0, 0.0));
        }
        let v: Vec<f64> = a.iter().zip(b).map(|(x, y)| (y - x) / l).collect();
        let m = 2 * m.div_ceil(2);
        let h = l / m as f64;
        let mut d = 0.0;
        let mut q = vec![0.0; a.len()];
        for i in 0..=m {
            let wgt = if i == 0 || i == m {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            } * h
                / 3.0;
            for j in 0..a.len() {
                q[j] = a[j] + i as f64 * h * v[j];
            }
            d += wgt * self.rate(&q, &v)?;
        }
        Ok((d, d + self.lambda * l))
    }
}

/// Spline samples per knot span for the cost (Simpson) and for the box checks (both
/// rigorous, see [`CostEval::largest_outside`]): while searching and, less conservative, for
/// a spline about to be searched from.
const PER_KNOT: usize = 8;
const BOX_CHECK_PER_KNOT: usize = 16;
const DENSE_PER_KNOT: usize = 64;

/// The refined path so far: waypoints, their spline (if they make one) and its cost.
struct Refined {
    waypoints: Vec<Vec<f64>>,
    spline: Option<SplinePath>,
    /// `(∫|Z2 dq|, J)`
    cost: (f64, f64),
}

impl Refined {
    fn new(eval: &mut CostEval<'_>, waypoints: Vec<Vec<f64>>) -> Result<Refined, PlanError> {
        let spline = SplinePath::new(&waypoints);
        let cost = match &spline {
            Some(sp) => eval.spline(sp, PER_KNOT)?,
            None => (f64::INFINITY, f64::INFINITY),
        };
        Ok(Refined {
            waypoints,
            spline,
            cost,
        })
    }

    /// Whether the spline provably stays in the search box (checked densely).
    fn within_box(&self, eval: &CostEval<'_>) -> bool {
        self.spline
            .as_ref()
            .is_some_and(|sp| eval.largest_outside(sp, DENSE_PER_KNOT) == 0.0)
    }

    /// Moves each interior waypoint by ±`delta` along each joint while `J` decreases, the
    /// step halving every sweep; with `in_box`, only to splines that stay in the box.
    fn pattern_search(
        &mut self,
        eval: &mut CostEval<'_>,
        mut delta: f64,
        sweeps: usize,
        in_box: bool,
    ) -> Result<(), PlanError> {
        let m = self.waypoints.len();
        let n = self.waypoints.first().map_or(0, Vec::len);
        for _ in 0..sweeps {
            for k in 1..m.saturating_sub(1) {
                for j in 0..n {
                    for sign in [1.0, -1.0] {
                        let mut trial = self.waypoints.clone();
                        trial[k][j] += sign * delta;
                        let Some(sp) = SplinePath::new(&trial) else {
                            continue;
                        };
                        if in_box && eval.largest_outside(&sp, BOX_CHECK_PER_KNOT) > 0.0 {
                            continue;
                        }
                        let c = eval.spline(&sp, PER_KNOT)?;
                        if c.1 < self.cost.1 {
                            self.cost = c;
                            self.waypoints = trial;
                            self.spline = Some(sp);
                            break;
                        }
                    }
                }
            }
            delta *= 0.5;
        }
        Ok(())
    }
}

/// The spline's knots: cumulative chord lengths of its waypoints.
fn knots_of(sp: &SplinePath) -> Vec<f64> {
    let w = sp.waypoints();
    let mut knots = vec![0.0];
    for k in 1..w.len() {
        knots.push(knots[k - 1] + dist(&w[k - 1], &w[k]));
    }
    knots
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

/// Neighbour offsets with entries in `[−k, k]`, not all zero, coprime.
fn offsets(dims: usize, k: i64) -> Vec<Vec<i64>> {
    let mut out = Vec::new();
    let span = (2 * k + 1) as usize;
    for code in 0..span.pow(dims as u32) {
        let mut c = code;
        let mut v = Vec::with_capacity(dims);
        for _ in 0..dims {
            v.push((c % span) as i64 - k);
            c /= span;
        }
        let g = v.iter().fold(0, |g, &x| gcd(g, x));
        if g == 1 {
            out.push(v);
        }
    }
    out
}

/// Default search box: the joint limits, else ±π (rad) / ±0.5 m.
fn default_ranges(model: &Model) -> Vec<(f64, f64)> {
    model
        .joints()
        .iter()
        .map(|j| match j.limits.position {
            Some((lo, hi)) if hi > lo => (lo, hi),
            _ if j.kind.is_rotational() => (-std::f64::consts::PI, std::f64::consts::PI),
            _ => (-0.5, 0.5),
        })
        .collect()
}

/// The hot-spot path from `from` to `to` (all joints of the model; 2 or 3 of them).
pub fn hot_spot_path(
    model: &Model,
    from: &[f64],
    to: &[f64],
    opts: &HotSpotOptions,
) -> Result<(HotSpotPath, HotSpotReport), PlanError> {
    let n = model.dof();
    if !(2..=3).contains(&n) {
        return Err(PlanError::Unsupported {
            method: "hot-spot",
            needs: format!("a model with 2 or 3 joints (a map), this one has {n}"),
        });
    }
    for v in [from, to] {
        if v.len() != n {
            return Err(PlanError::WrongLength {
                what: "configuration",
                expected: n,
                got: v.len(),
            });
        }
    }
    let res = if opts.resolution >= 3 {
        opts.resolution
    } else if n == 2 {
        121
    } else {
        31
    };
    let mut ranges = opts.ranges.clone().unwrap_or_else(|| default_ranges(model));
    // The box must hold both ends.
    for j in 0..n {
        ranges[j].0 = ranges[j].0.min(from[j]).min(to[j]);
        ranges[j].1 = ranges[j].1.max(from[j]).max(to[j]);
    }
    let step: Vec<f64> = ranges
        .iter()
        .map(|(lo, hi)| (hi - lo) / (res - 1) as f64)
        .collect();
    let total = res.pow(n as u32);
    let coord = |node: usize| -> Vec<f64> {
        let mut c = node;
        (0..n)
            .map(|j| {
                let i = c % res;
                c /= res;
                ranges[j].0 + i as f64 * step[j]
            })
            .collect()
    };

    // Z2 at every node.
    let mut ws = Workspace::new(model);
    let mut z2 = vec![0.0; total * 3 * n];
    let mut sigma_sum = 0.0;
    for node in 0..total {
        disturbance_matrix(model, &mut ws, &coord(node))?;
        let z = ws.z2();
        let mut fro = 0.0;
        for r in 0..3 {
            for j in 0..n {
                z2[node * 3 * n + r * n + j] = z[(r, j)];
                fro += z[(r, j)] * z[(r, j)];
            }
        }
        sigma_sum += fro.sqrt(); // ≥ σmax, = σmax for rank-1 (planar) Z2
    }
    let lambda = opts.length_weight_ratio * sigma_sum / total as f64;
    let rate_at = |node: usize, d: &[f64]| -> f64 {
        let base = node * 3 * n;
        let mut s = 0.0;
        for r in 0..3 {
            let w: f64 = (0..n).map(|j| z2[base + r * n + j] * d[j]).sum();
            s += w * w;
        }
        s.sqrt()
    };

    // Dijkstra.
    let nearest = |q: &[f64]| -> usize {
        let mut node = 0;
        let mut mul = 1;
        for j in 0..n {
            let i = ((q[j] - ranges[j].0) / step[j])
                .round()
                .clamp(0.0, (res - 1) as f64) as usize;
            node += i * mul;
            mul *= res;
        }
        node
    };
    let (start, goal) = (nearest(from), nearest(to));
    let offs = offsets(n, if n == 2 { 3 } else { 2 });
    let mut best = vec![f64::INFINITY; total];
    let mut prev = vec![usize::MAX; total];
    let mut heap = BinaryHeap::new();
    best[start] = 0.0;
    heap.push(Entry {
        cost: 0.0,
        node: start,
    });
    let mut idx = vec![0i64; n];
    let mut d = vec![0.0; n];
    while let Some(Entry { cost, node }) = heap.pop() {
        if node == goal {
            break;
        }
        if cost > best[node] {
            continue;
        }
        let mut c = node;
        for v in idx.iter_mut() {
            *v = (c % res) as i64;
            c /= res;
        }
        'next: for o in &offs {
            let mut nb = 0usize;
            let mut mul = 1usize;
            for j in 0..n {
                let i = idx[j] + o[j];
                if i < 0 || i >= res as i64 {
                    continue 'next;
                }
                nb += i as usize * mul;
                mul *= res;
                d[j] = o[j] as f64 * step[j];
            }
            let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let edge = 0.5 * (rate_at(node, &d) + rate_at(nb, &d)) + lambda * len;
            let nc = cost + edge;
            if nc < best[nb] {
                best[nb] = nc;
                prev[nb] = node;
                heap.push(Entry { cost: nc, node: nb });
            }
        }
    }
    if !best[goal].is_finite() {
        return Err(PlanError::NoGraphPath);
    }
    let mut nodes = vec![goal];
    while let Some(&last) = nodes.last() {
        if last == start {
            break;
        }
        nodes.push(prev[last]);
    }
    nodes.reverse();
    let mut poly: Vec<Vec<f64>> = vec![from.to_vec()];
    for &nd in nodes.iter().take(nodes.len().saturating_sub(1)).skip(1) {
        poly.push(coord(nd));
    }
    poly.push(to.to_vec());

    // Resample to waypoints by arc length.
    let m = opts.waypoints.max(2);
    let mut cum = vec![0.0];
    for k in 1..poly.len() {
        cum.push(cum[k - 1] + dist(&poly[k - 1], &poly[k]));
    }
    let total_len = cum[cum.len() - 1];
    let mut waypoints = Vec::with_capacity(m);
    for k in 0..m {
        let s = total_len * k as f64 / (m - 1) as f64;
        let i = cum.partition_point(|&c| c <= s).clamp(1, poly.len() - 1);
        let (a, b) = (&poly[i - 1], &poly[i]);
        let seg = cum[i] - cum[i - 1];
        let f = if seg > 0.0 {
            ((s - cum[i - 1]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        waypoints.push(
            (0..n)
                .map(|j| a[j] + f * (b[j] - a[j]))
                .collect::<Vec<f64>>(),
        );
    }
    waypoints[0] = from.to_vec();
    waypoints[m - 1] = to.to_vec();

    // Pattern search on the spline's exact cost, then inside the box if it left it.
    let mut eval = CostEval {
        model,
        ws: Workspace::new(model),
        lambda,
        ranges: ranges.clone(),
    };
    let delta = 2.0 * step.iter().copied().fold(0.0, f64::max);
    let mut refined = Refined::new(&mut eval, waypoints)?;
    refined.pattern_search(&mut eval, delta, opts.sweeps, false)?;
    let mut within_box = refined.within_box(&eval);
    // Pull the interior waypoints inside by a growing margin, then search again inside.
    for margin in [1e-3_f64, 3e-3, 1e-2, 3e-2, 0.1, 0.3] {
        if within_box || refined.spline.is_none() {
            break;
        }
        let mut pulled = refined.waypoints.clone();
        for w in pulled.iter_mut().take(m - 1).skip(1) {
            for (x, &(lo, hi)) in w.iter_mut().zip(&ranges) {
                let inset = margin.min(0.25 * (hi - lo));
                *x = x.clamp(lo + inset, hi - inset);
            }
        }
        let candidate = Refined::new(&mut eval, pulled)?;
        if candidate.within_box(&eval) {
            refined = candidate;
            refined.pattern_search(&mut eval, delta, opts.sweeps, true)?;
            within_box = true;
        }
    }
    let (waypoints, current, cost) = (refined.waypoints, refined.spline, refined.cost);
    let straight_cost = eval.straight(from, to, 64)?;
    let searched_better = within_box && cost.1 < straight_cost.1 * (1.0 - 1e-4);
    let report = HotSpotReport {
        chosen: if searched_better {
            HotSpotChoice::Searched
        } else {
            HotSpotChoice::Straight
        },
        length_weight: lambda,
        searched_disturbance_rad: cost.0,
        searched_cost: cost.1,
        straight_disturbance_rad: straight_cost.0,
        straight_cost: straight_cost.1,
        grid_cost: best[goal],
        grid_resolution: res,
        waypoints: waypoints.clone(),
        searched_within_box: within_box,
    };
    let path = match current {
        Some(sp) if searched_better => HotSpotPath::Searched(sp),
        _ => HotSpotPath::Straight(StraightPath {
            from: from.to_vec(),
            to: to.to_vec(),
        }),
    };
    Ok((path, report))
}
