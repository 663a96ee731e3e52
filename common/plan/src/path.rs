//! Geometric joint paths `q(s)`, `s ∈ [0, L]`, sampled with their first and second
//! derivatives; time comes later ([`crate::trajectory`]).

use edm_numeric::ode::{Dopri5, Tolerances};

use crate::error::PlanError;

/// `q(s)`, `dq/ds` and `d²q/ds²` at one path parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub ddq: Vec<f64>,
}

/// A path in joint space over `s ∈ [0, length]` (the parameter is joint arc length in rad —
/// or m for prismatic joints — exactly for straight and curve paths, approximately for splines).
pub trait JointPath {
    fn length(&self) -> f64;
    /// The path at every `s` of `s_values` (ascending, within `[0, length]`).
    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError>;
}

/// The straight joint-space segment from `from` to `to`.
#[derive(Debug, Clone, PartialEq)]
pub struct StraightPath {
    pub from: Vec<f64>,
    pub to: Vec<f64>,
}

impl JointPath for StraightPath {
    fn length(&self) -> f64 {
        dist(&self.from, &self.to)
    }
    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        let l = self.length();
        let n = self.from.len();
        let dir: Vec<f64> = if l > 0.0 {
            (0..n).map(|i| (self.to[i] - self.from[i]) / l).collect()
        } else {
            vec![0.0; n]
        };
        Ok(s_values
            .iter()
            .map(|&s| PathPoint {
                q: (0..n).map(|i| self.from[i] + s * dir[i]).collect(),
                dq: dir.clone(),
                ddq: vec![0.0; n],
            })
            .collect())
    }
}

/// A natural cubic spline through waypoints, parameterised by cumulative chord length (C²).
#[derive(Debug, Clone, PartialEq)]
pub struct SplinePath {
    knots: Vec<f64>,
    points: Vec<Vec<f64>>,
    /// Second derivatives at the knots, per knot, per joint.
    m: Vec<Vec<f64>>,
}

impl SplinePath {
    /// Needs at least 2 distinct waypoints; repeated consecutive points are dropped.
    pub fn new(waypoints: &[Vec<f64>]) -> Option<SplinePath> {
        let mut points: Vec<Vec<f64>> = Vec::with_capacity(waypoints.len());
        for w in waypoints {
            if points.last().is_none_or(|p| dist(p, w) > 1e-12) {
                points.push(w.clone());
            }
        }
        if points.len() < 2 {
            return None;
        }
        let mut knots = vec![0.0];
        for k in 1..points.len() {
            knots.push(knots[k - 1] + dist(&points[k - 1], &points[k]));
        }
        let n = points[0].len();
        let count = points.len();
        let mut m = vec![vec![0.0; n]; count];
        if count > 2 {
            // Tridiagonal system for interior second derivatives (natural ends: m = 0).
            let k = count - 2;
            for j in 0..n {
                let mut diag = vec![0.0; k];
                let mut upper = vec![0.0; k];
                let mut rhs = vec![0.0; k];
                for i in 1..count - 1 {
                    let h0 = knots[i] - knots[i - 1];
                    let h1 = knots[i + 1] - knots[i];
                    diag[i - 1] = 2.0 * (h0 + h1);
                    upper[i - 1] = h1;
                    rhs[i - 1] = 6.0
                        * ((points[i + 1][j] - points[i][j]) / h1
                            - (points[i][j] - points[i - 1][j]) / h0);
                }
                // Thomas algorithm (lower = upper shifted: symmetric).
                for i in 1..k {
                    let lower = knots[i + 1] - knots[i];
                    let w = lower / diag[i - 1];
                    diag[i] -= w * upper[i - 1];
                    rhs[i] -= w * rhs[i - 1];
                }
                let mut x = vec![0.0; k];
                x[k - 1] = rhs[k - 1] / diag[k - 1];
                for i in (0..k - 1).rev() {
                    x[i] = (rhs[i] - upper[i] * x[i + 1]) / diag[i];
                }
                for i in 0..k {
                    m[i + 1][j] = x[i];
                }
            }
        }
        Some(SplinePath { knots, points, m })
    }

    /// The waypoints the spline passes through.
    pub fn waypoints(&self) -> &[Vec<f64>] {
        &self.points
    }

    /// `(q, dq/ds, d²q/ds²)` at `s`.
    pub fn eval(&self, s: f64) -> PathPoint {
        let last = self.knots.len() - 1;
        let s = s.clamp(0.0, self.knots[last]);
        let i = match self.knots.partition_point(|&k| k <= s) {
            0 => 0,
            p => (p - 1).min(last - 1),
        };
        let h = self.knots[i + 1] - self.knots[i];
        let a = (self.knots[i + 1] - s) / h;
        let b = (s - self.knots[i]) / h;
        let n = self.points[0].len();
        let mut out = PathPoint {
            q: vec![0.0; n],
            dq: vec![0.0; n],
            ddq: vec![0.0; n],
        };
        for j in 0..n {
            let (y0, y1) = (self.points[i][j], self.points[i + 1][j]);
            let (m0, m1) = (self.m[i][j], self.m[i + 1][j]);
            out.q[j] =
                a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
            out.dq[j] = (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0
                + (3.0 * b * b - 1.0) * h * m1 / 6.0;
            out.ddq[j] = a * m0 + b * m1;
        }
        out
    }
}

impl JointPath for SplinePath {
    fn length(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }
    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        Ok(s_values.iter().map(|&s| self.eval(s)).collect())
    }
}

/// A boxed right-hand side `dq/ds = f(q)` of an [`OdePath`].
pub type Rhs<'m> = Box<dyn FnMut(&[f64], &mut [f64]) -> Result<(), PlanError> + 'm>;

/// A path defined by an autonomous ODE `dq/ds = f(q)` from `start` over `[0, length]`,
/// integrated (Dormand–Prince, tight tolerances) so that it lands exactly on every sample;
/// `d²q/ds²` is `Df·f` by a central difference along `f`. An optional `finish` replaces the
/// last sample's `q` (a Newton correction onto the goal).
pub struct OdePath<F>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), PlanError>,
{
    pub start: Vec<f64>,
    pub length: f64,
    pub rhs: F,
    pub tol: Tolerances,
    pub finish: Option<Vec<f64>>,
}

impl<F> std::fmt::Debug for OdePath<F>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), PlanError>,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OdePath")
            .field("start", &self.start)
            .field("length", &self.length)
            .finish()
    }
}

impl<F> JointPath for OdePath<F>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), PlanError>,
{
    fn length(&self) -> f64 {
        self.length
    }
    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        let n = self.start.len();
        let mut ode = Dopri5::new(n);
        let mut y = self.start.clone();
        let mut s = 0.0;
        let mut h = self.tol.h_max;
        let rhs = &mut self.rhs;
        let mut f = |_s: f64, y: &[f64], dy: &mut [f64]| rhs(y, dy);
        let mut out = Vec::with_capacity(s_values.len());
        let mut dq = vec![0.0; n];
        let mut fa = vec![0.0; n];
        let mut fb = vec![0.0; n];
        let mut probe = vec![0.0; n];
        for &target in s_values {
            if target > s {
                h = ode
                    .integrate_to(&mut f, s, &mut y, target, h, &self.tol)?
                    .ok_or(PlanError::IntegrationFailed { s })?;
                s = target;
            }
            f(s, &y, &mut dq)?;
            let norm = dq.iter().map(|v| v * v).sum::<f64>().sqrt();
            let eps = 1e-6 / norm.max(1e-12);
            for i in 0..n {
                probe[i] = y[i] + eps * dq[i];
            }
            f(s, &probe, &mut fa)?;
            for i in 0..n {
                probe[i] = y[i] - eps * dq[i];
            }
            f(s, &probe, &mut fb)?;
            let ddq = (0..n).map(|i| (fa[i] - fb[i]) / (2.0 * eps)).collect();
            out.push(PathPoint {
                q: y.clone(),
                dq: dq.clone(),
                ddq,
            });
        }
        if let (Some(last), Some(q)) = (out.last_mut(), &self.finish) {
            last.q.clone_from(q);
        }
        Ok(out)
    }
}

pub(crate) fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_interpolates_and_its_derivatives_match_differences() {
        let w = vec![
            vec![0.0, 0.0],
            vec![1.0, 0.5],
            vec![1.5, 2.0],
            vec![3.0, 2.5],
        ];
        let sp = SplinePath::new(&w).unwrap();
        for (k, p) in w.iter().enumerate() {
            let s = sp.knots[k];
            assert!(dist(&sp.eval(s).q, p) < 1e-12);
        }
        let l = sp.length();
        for k in 1..50 {
            let s = l * k as f64 / 50.0;
            let e = 1e-6;
            let (a, b, c) = (sp.eval(s - e), sp.eval(s), sp.eval(s + e));
            for j in 0..2 {
                assert!(((c.q[j] - a.q[j]) / (2.0 * e) - b.dq[j]).abs() < 1e-6);
                assert!(((c.dq[j] - a.dq[j]) / (2.0 * e) - b.ddq[j]).abs() < 1e-5);
            }
        }
    }
}
