//! The numerical core of the minimum-peak timing: on a uniform grid `s_i = i·ds` of a fixed
//! path, the time-optimal rest-to-rest `x(s) = ṡ²` under `|a(s) s̈ + b(s) ṡ²| ≤ P` (a
//! Euclidean norm of a 3-vector, N·m for the wheel torque) and per-joint bounds
//! `|q'_j ṡ| ≤ v_j`, `|q''_j ṡ² + q'_j s̈| ≤ α_j` (TOPP-RA's reachability passes: a backward
//! pass for the largest `x` from which the end can still be reached at rest, then a greedy
//! forward pass), and the bisection on `P` that makes the duration a given `T`.
//!
//! In the discrete model `s̈` is constant on each interval, `x_{i+1} = x_i + 2 ds u_i`, and the
//! constraints hold at both ends of every interval, `(s_i, x_i, u_i)` and
//! `(s_{i+1}, x_{i+1}, u_i)`. The set of feasible `(u, x)` at a
//! point is convex (a quadratic and linear inequalities), so every controllable set is an
//! interval `[0, β_i]` and the greedy forward pass is time-optimal in the discrete model.

use crate::error::PlanError;

/// The affine coefficients and joint-space derivatives at one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// `∂τ/∂s̈` and `∂τ/∂(ṡ²)` (N·m per rad/s² of `s̈`, resp. per (rad/s)²).
    pub a: [f64; 3],
    pub b: [f64; 3],
    /// `dq/ds`, `d²q/ds²` (per rad of path).
    pub dq: Vec<f64>,
    pub ddq: Vec<f64>,
}

/// Per-joint bounds on `|q̇_j|` and `|q̈_j|` (rad/s, rad/s²; `f64::INFINITY`: none).
#[derive(Debug, Clone, PartialEq)]
pub struct RateBounds {
    pub speed: Vec<f64>,
    pub acceleration: Vec<f64>,
}

/// Below this `|dq_j/ds|` a joint's acceleration bound constrains `ṡ²` only.
const TINY_SLOPE: f64 = 1e-12;
/// Bisection steps on `x` (relative resolution 2⁻⁶⁰) and on `P`.
const X_BISECTIONS: usize = 60;
const P_BISECTIONS: usize = 100;
/// Doublings (and halvings) of the estimate allowed while bracketing `P` (a factor 2⁶⁴
/// each way), and the largest `x` searched when neither a bound nor the torque caps `ṡ²`.
const P_BRACKETS: usize = 64;
const X_SEARCH_LIMIT: f64 = 1e150;
/// Relative slack on the duration while bracketing and bisecting `P`: a timing that the rate
/// bounds allow exactly (a straight line under its own profile's peaks) must not fail by
/// rounding. The final time stretch makes the duration exact and may exceed the bounds by
/// as much (1e-9 relative).
const DURATION_SLACK: f64 = 1e-9;

/// A grid over `s ∈ [0, L]` with spacing `ds` (rad): `points.len() − 1` intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub ds: f64,
    pub points: Vec<GridPoint>,
}

fn dot(u: &[f64; 3], v: &[f64; 3]) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// The interval of `u` with `|a u + b x| ≤ p` and `|q''_j x + q'_j u| ≤ α_j` for every joint;
/// `None` when empty.
fn range_at(
    a: &[f64; 3],
    b: &[f64; 3],
    dq: &[f64],
    ddq: &[f64],
    x: f64,
    p: f64,
    bounds: &RateBounds,
) -> Option<(f64, f64)> {
    let (aa, ab, bb) = (dot(a, a), dot(a, b), dot(b, b));
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    if aa > 0.0 {
        // |a u + b x|² ≤ p²: aa u² + 2 ab x u + bb x² − p² ≤ 0.
        let disc = aa * p * p - (aa * bb - ab * ab).max(0.0) * x * x;
        if disc < 0.0 {
            return None;
        }
        let r = disc.sqrt();
        lo = (-ab * x - r) / aa;
        hi = (-ab * x + r) / aa;
    } else if bb.sqrt() * x > p {
        return None;
    }
    for ((d, dd), bound) in dq.iter().zip(ddq).zip(&bounds.acceleration) {
        if d.abs() > TINY_SLOPE {
            let (u1, u2) = ((-bound - dd * x) / d, (bound - dd * x) / d);
            lo = lo.max(u1.min(u2));
            hi = hi.min(u1.max(u2));
        } else if (dd * x).abs() > *bound {
            return None;
        }
    }
    (lo <= hi).then_some((lo, hi))
}

impl Grid {
    /// The largest `ṡ²` the speed bounds allow at point `i` (may be infinite).
    fn speed_cap(&self, i: usize, bounds: &RateBounds) -> f64 {
        let p = &self.points[i];
        p.dq.iter()
            .zip(&bounds.speed)
            .filter(|(d, _)| d.abs() > 0.0)
            .map(|(d, v)| (v / d).powi(2))
            .fold(f64::INFINITY, f64::min)
    }

    /// The interval of `s̈` allowed on interval `i` (from point `i` to `i + 1`) leaving point
    /// `i` with `ṡ² = x`, under the torque bound `p` and `bounds` at both of its ends (at
    /// `i + 1` with `ṡ² = x + 2 ds s̈`); `None` when empty.
    fn accel_range(&self, i: usize, x: f64, p: f64, bounds: &RateBounds) -> Option<(f64, f64)> {
        let start = &self.points[i];
        let (lo0, hi0) = range_at(&start.a, &start.b, &start.dq, &start.ddq, x, p, bounds)?;
        // At the end, `ṡ² = x + 2 ds u`: the same form with `a + 2 ds b` and `q' + 2 ds q''`.
        let end = &self.points[i + 1];
        let h = 2.0 * self.ds;
        let a = [0, 1, 2].map(|k| end.a[k] + h * end.b[k]);
        let dq: Vec<f64> = end
            .dq
            .iter()
            .zip(&end.ddq)
            .map(|(d, dd)| d + h * dd)
            .collect();
        let (lo1, hi1) = range_at(&a, &end.b, &dq, &end.ddq, x, p, bounds)?;
        let (lo, hi) = (lo0.max(lo1), hi0.min(hi1));
        (lo <= hi).then_some((lo, hi))
    }

    /// Whether from `x` at point `i` some allowed `s̈` lands in `[0, next_max]` at `i + 1`.
    fn controllable(&self, i: usize, x: f64, next_max: f64, p: f64, b: &RateBounds) -> bool {
        match self.accel_range(i, x, p, b) {
            Some((lo, hi)) => x + 2.0 * self.ds * lo <= next_max && x + 2.0 * self.ds * hi >= 0.0,
            None => false,
        }
    }

    /// The time-optimal `x_i = ṡ²(s_i)` under `p` and `bounds`, at rest at both ends.
    pub fn time_optimal(&self, p: f64, bounds: &RateBounds) -> Result<Vec<f64>, PlanError> {
        let n = self.points.len();
        if n < 2 || !(self.ds.is_finite() && self.ds > 0.0) {
            return Err(PlanError::NotPositive("path length"));
        }
        if !(p.is_finite() && p > 0.0) {
            return Err(PlanError::NotPositive("wheel-torque bound"));
        }
        // Backward: beta[i] = the largest controllable x at i (a feasible point).
        let mut beta = vec![0.0; n];
        for i in (0..n - 1).rev() {
            let ok = |x: f64| self.controllable(i, x, beta[i + 1], p, bounds);
            let cap = self.speed_cap(i, bounds);
            let mut hi = if cap.is_finite() {
                cap
            } else {
                // Grow until not controllable (a finite bound exists when a ≠ 0 or b ≠ 0).
                let mut h = (2.0 * beta[i + 1]).max(1.0);
                while ok(h) && h < X_SEARCH_LIMIT {
                    h *= 4.0;
                }
                h
            };
            if ok(hi) {
                if !cap.is_finite() {
                    return Err(PlanError::NotFinite {
                        what: "the path speed (no bound caps it)",
                        index: i,
                    });
                }
                beta[i] = hi;
                continue;
            }
            let mut lo = 0.0;
            for _ in 0..X_BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if ok(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            beta[i] = lo;
        }
        // Forward: the fastest s̈ that stays controllable.
        let mut x = vec![0.0; n];
        for i in 0..n - 1 {
            let (_, hi) = self
                .accel_range(i, x[i], p, bounds)
                .ok_or(PlanError::NotFinite {
                    what: "the forward pass (an uncontrollable state)",
                    index: i,
                })?;
            x[i + 1] = (x[i] + 2.0 * self.ds * hi).min(beta[i + 1]).max(0.0);
        }
        Ok(x)
    }

    /// Duration (s) of the grid timing `x`: `Σ 2 ds / (ṡ_i + ṡ_{i+1})` (exact for constant
    /// `s̈` on each interval); infinite when the path stops on an interval.
    pub fn duration(&self, x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 2.0 * self.ds / (w[0].sqrt() + w[1].sqrt()))
            .sum()
    }

    /// The timing of duration `duration_s` with the lowest torque bound: bisection on `P`
    /// (the duration of the time-optimal timing falls as `P` grows), starting from `p_hint`
    /// (N·m), then an exact time stretch `x → x (T_P/T)²` of the feasible end, which lowers
    /// every constrained quantity. Returns `(x, P)`.
    pub fn min_peak(
        &self,
        duration_s: f64,
        p_hint: f64,
        bounds: &RateBounds,
    ) -> Result<(Vec<f64>, f64), PlanError> {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(PlanError::NotPositive("duration"));
        }
        if !(p_hint.is_finite() && p_hint > 0.0) {
            return Err(PlanError::NotPositive("wheel-torque estimate"));
        }
        let t_of = |p: f64| -> Result<f64, PlanError> {
            let x = self.time_optimal(p, bounds)?;
            Ok(self.duration(&x))
        };
        let target = duration_s * (1.0 + DURATION_SLACK);
        let (mut lo, mut hi) = (p_hint, p_hint);
        let mut brackets = 0;
        while t_of(hi)? > target {
            hi *= 2.0;
            brackets += 1;
            if brackets > P_BRACKETS {
                return Err(PlanError::TooFastForRateBounds { duration_s });
            }
        }
        let mut halvings = 0;
        while t_of(lo)? <= target {
            if halvings == P_BRACKETS {
                // The torque does not bind (it vanishes along the whole path, as on a
                // zero-disturbance path): the rate bounds alone set the timing.
                let x = self.time_optimal(lo, bounds)?;
                let stretch = (self.duration(&x) / duration_s).powi(2);
                return Ok((x.iter().map(|v| v * stretch).collect(), lo * stretch));
            }
            lo *= 0.5;
            halvings += 1;
        }
        for _ in 0..P_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if t_of(mid)? <= target {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let x = self.time_optimal(hi, bounds)?;
        let stretch = (self.duration(&x) / duration_s).powi(2);
        Ok((x.iter().map(|v| v * stretch).collect(), hi * stretch))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A one-joint "path" whose torque is `a s̈` only (a constant inertia, no curvature term).
    fn pure_inertia(a: f64, length: f64, intervals: usize) -> Grid {
        let point = GridPoint {
            a: [0.0, 0.0, a],
            b: [0.0; 3],
            dq: vec![1.0],
            ddq: vec![0.0],
        };
        Grid {
            ds: length / intervals as f64,
            points: vec![point; intervals + 1],
        }
    }

    fn unbounded(n: usize) -> RateBounds {
        RateBounds {
            speed: vec![f64::INFINITY; n],
            acceleration: vec![f64::INFINITY; n],
        }
    }

    /// With `τ = a s̈` the minimum-peak timing is bang-bang: `s̈ = ±P/a` switching at `L/2`,
    /// so `T = 2 √(L a / P)`, i.e. `P = 4 L a / T²` (the constant-acceleration profile), and
    /// `ṡ²` peaks at `P L / a` in the middle.
    #[test]
    fn a_pure_inertia_gives_the_bang_bang_closed_form() {
        let (a, l, t) = (3.0, 2.0, 0.5);
        let grid = pure_inertia(a, l, 400);
        let (x, p) = grid.min_peak(t, 1.0, &unbounded(1)).unwrap();
        let p_closed = 4.0 * l * a / (t * t);
        assert!((p - p_closed).abs() < 1e-9 * p_closed, "{p} vs {p_closed}");
        assert!((grid.duration(&x) - t).abs() < 1e-12);
        assert!((x[200] - p * l / a).abs() < 1e-9 * x[200]);
        assert_eq!((x[0], x[400]), (0.0, 0.0));
    }

    /// A speed bound turns the bang-bang into a trapezoid: with `ṡ ≤ v`, `τ = a s̈`, the
    /// time-optimal duration under `P` is `L/v + v a/P` (accelerate, cruise, brake).
    #[test]
    fn a_speed_bound_gives_the_trapezoid_closed_form() {
        let (a, l, v, p) = (2.0, 3.0, 2.0, 10.0);
        let grid = pure_inertia(a, l, 3000);
        let bounds = RateBounds {
            speed: vec![v],
            acceleration: vec![f64::INFINITY],
        };
        let x = grid.time_optimal(p, &bounds).unwrap();
        let t_closed = l / v + v * a / p;
        assert!(
            (grid.duration(&x) - t_closed).abs() < 1e-9,
            "{}",
            grid.duration(&x)
        );
        assert!(x.iter().all(|x| x.sqrt() <= v * (1.0 + 1e-12)));
        // Inverting: the lowest P for that duration is the P we started from.
        let (_, p_back) = grid.min_peak(t_closed, 1.0, &bounds).unwrap();
        assert!((p_back - p).abs() < 1e-8 * p, "{p_back}");
    }

    /// Every grid point of the result keeps the torque bound, both rate bounds and its end
    /// conditions, on a curved two-joint grid with a curvature term.
    #[test]
    fn the_result_keeps_every_bound_at_every_grid_point() {
        let n = 500;
        let ds = 4.0 / n as f64;
        let points: Vec<GridPoint> = (0..=n)
            .map(|i| {
                let s = i as f64 * ds;
                GridPoint {
                    a: [0.0, 0.0, 1.0 + 0.8 * (2.0 * s).sin()],
                    b: [0.0, 0.0, 3.0 * (3.0 * s).cos()],
                    dq: vec![s.cos(), s.sin()],
                    ddq: vec![-s.sin(), s.cos()],
                }
            })
            .collect();
        let grid = Grid { ds, points };
        let bounds = RateBounds {
            speed: vec![3.0, 2.5],
            acceleration: vec![20.0, 15.0],
        };
        let (x, p) = grid.min_peak(3.0, 5.0, &bounds).unwrap();
        assert!((grid.duration(&x) - 3.0).abs() < 1e-9);
        for i in 0..n {
            let u = (x[i + 1] - x[i]) / (2.0 * ds);
            let pt = &grid.points[i];
            let tau = pt.a[2] * u + pt.b[2] * x[i];
            assert!(tau.abs() <= p * (1.0 + 1e-9), "{i}: {tau} > {p}");
            for j in 0..2 {
                assert!((pt.dq[j] * x[i].sqrt()).abs() <= 3.0 * (1.0 + 1e-9));
                let qdd = pt.ddq[j] * x[i] + pt.dq[j] * u;
                assert!(
                    qdd.abs() <= bounds.acceleration[j] * (1.0 + 1e-9),
                    "{i} {j}"
                );
            }
        }
        assert_eq!((x[0], x[n]), (0.0, 0.0));
    }

    /// A spatial arm's torque is a 3-vector with `a` and `b` not parallel: the Euclidean
    /// bound holds at both ends of every interval, and it is reached (the timing is tight).
    #[test]
    fn a_vector_torque_keeps_its_euclidean_bound() {
        let n = 400;
        let ds = 3.0 / n as f64;
        let points: Vec<GridPoint> = (0..=n)
            .map(|i| {
                let s = i as f64 * ds;
                GridPoint {
                    a: [1.0 + 0.5 * s.cos(), 0.3 * s.sin(), 0.2],
                    b: [0.1 * s, -0.7 * (2.0 * s).cos(), 0.4 * s.sin()],
                    dq: vec![1.0],
                    ddq: vec![0.0],
                }
            })
            .collect();
        let grid = Grid { ds, points };
        let bounds = RateBounds {
            speed: vec![5.0],
            acceleration: vec![50.0],
        };
        let (x, p) = grid.min_peak(2.0, 1.0, &bounds).unwrap();
        assert!((grid.duration(&x) - 2.0).abs() < 1e-9);
        let mut worst = 0.0_f64;
        for i in 0..n {
            let u = (x[i + 1] - x[i]) / (2.0 * ds);
            for k in [i, i + 1] {
                let pt = &grid.points[k];
                let tau: f64 = (0..3)
                    .map(|c| (pt.a[c] * u + pt.b[c] * x[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(tau <= p * (1.0 + 1e-9), "{i} {k}: {tau} > {p}");
                worst = worst.max(tau);
            }
        }
        assert!(worst > p * (1.0 - 1e-6), "{worst} vs {p}");
    }

    /// No torque anywhere (a zero-disturbance path): the rate bounds alone set the timing,
    /// the bound found is negligible, and the duration is still the one asked for.
    #[test]
    fn a_torque_free_path_is_timed_by_its_rate_bounds() {
        let mut grid = pure_inertia(1.0, 2.0, 200);
        for p in &mut grid.points {
            p.a = [0.0; 3];
        }
        let bounds = RateBounds {
            speed: vec![4.0],
            acceleration: vec![16.0],
        };
        let (x, p) = grid.min_peak(1.5, 10.0, &bounds).unwrap();
        assert!((grid.duration(&x) - 1.5).abs() < 1e-12);
        assert!(p < 1e-15, "{p}");
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let grid = pure_inertia(1.0, 1.0, 10);
        let b = unbounded(1);
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(grid.min_peak(t, 1.0, &b).is_err());
        }
        assert!(grid.min_peak(1.0, f64::NAN, &b).is_err());
        assert!(grid.time_optimal(0.0, &b).is_err());
        // Rate bounds too tight for the duration.
        let slow = RateBounds {
            speed: vec![0.1],
            acceleration: vec![f64::INFINITY],
        };
        assert!(matches!(
            grid.min_peak(1.0, 1.0, &slow),
            Err(PlanError::TooFastForRateBounds { .. })
        ));
        // Nothing caps the speed: no torque and no bounds.
        let free = Grid {
            ds: 0.1,
            points: vec![
                GridPoint {
                    a: [0.0; 3],
                    b: [0.0; 3],
                    dq: vec![1.0],
                    ddq: vec![0.0],
                };
                11
            ],
        };
        assert!(free.time_optimal(1.0, &b).is_err());
    }
}
