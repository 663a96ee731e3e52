//! Reparameterisation of a joint path by its joint-space arc length, so that a velocity
//! profile is the profile of the joint speed `|q̇|` (the paper's "velocity along the path").
//!
//! A table of `(s, σ)` is built from `N` samples of the inner path (`σ` by the composite
//! Simpson rule on `|dq/ds|`, with the midpoints sampled too); `s(σ)` is then a cubic Hermite
//! interpolant of the table using the exact slope `ds/dσ = 1/|dq/ds|`. At each requested `σ`
//! the inner path is sampled at `s(σ)` and its derivatives are converted exactly:
//! `dq/dσ = q'/|q'|`, `d²q/dσ² = (q'' − t (t·q''))/|q'|²` with `t = q'/|q'|` — so the
//! direction of motion is the inner path's own (a horizontal path stays horizontal); only
//! the time law carries the ≈1e-12 interpolation error of `s(σ)`.

use crate::error::PlanError;
use crate::path::{JointPath, PathPoint};

/// An inner path with `|dq/ds|` below this fraction of its mean somewhere cannot be
/// reparameterised (a cusp: the direction would turn in no time).
pub const MIN_SPEED_RATIO: f64 = 1e-6;

/// A path traversed by arc length.
#[derive(Debug, Clone)]
pub struct ArcLengthPath<P: JointPath> {
    inner: P,
    /// `s` at the table nodes.
    s: Vec<f64>,
    /// `σ` at the table nodes (rad).
    sigma: Vec<f64>,
    /// `ds/dσ` at the table nodes.
    slope: Vec<f64>,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl<P: JointPath> ArcLengthPath<P> {
    /// Tabulates `inner` with `intervals` table intervals (each Simpson-integrated).
    pub fn new(mut inner: P, intervals: usize) -> Result<ArcLengthPath<P>, PlanError> {
        let intervals = intervals.max(2);
        let l = inner.length();
        let fine: Vec<f64> = (0..=2 * intervals)
            .map(|i| l * i as f64 / (2 * intervals) as f64)
            .collect();
        let points = inner.sample(&fine)?;
        let speed: Vec<f64> = points.iter().map(|p| norm(&p.dq)).collect();
        let mean = speed.iter().sum::<f64>() / speed.len() as f64;
        let smin = speed.iter().copied().fold(f64::INFINITY, f64::min);
        if !(mean.is_finite() && mean > 0.0 && smin > MIN_SPEED_RATIO * mean) {
            return Err(PlanError::Cusp {
                min_speed: smin,
                mean_speed: mean,
            });
        }
        let mut s = Vec::with_capacity(intervals + 1);
        let mut sigma = Vec::with_capacity(intervals + 1);
        let mut slope = Vec::with_capacity(intervals + 1);
        let mut acc = 0.0;
        for i in 0..=intervals {
            if i > 0 {
                let h = fine[2 * i] - fine[2 * i - 2];
                acc += h / 6.0 * (speed[2 * i - 2] + 4.0 * speed[2 * i - 1] + speed[2 * i]);
            }
            s.push(fine[2 * i]);
            sigma.push(acc);
            slope.push(1.0 / speed[2 * i]);
        }
        Ok(ArcLengthPath {
            inner,
            s,
            sigma,
            slope,
        })
    }

    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// `s(σ)` by cubic Hermite interpolation of the table.
    fn s_of(&self, sig: f64) -> f64 {
        let last = self.sigma.len() - 1;
        let sig = sig.clamp(0.0, self.sigma[last]);
        let i = match self.sigma.partition_point(|&x| x <= sig) {
            0 => 0,
            p => (p - 1).min(last - 1),
        };
        let h = self.sigma[i + 1] - self.sigma[i];
        if h <= 0.0 {
            return self.s[i];
        }
        let t = (sig - self.sigma[i]) / h;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * self.s[i]
            + h10 * h * self.slope[i]
            + h01 * self.s[i + 1]
            + h11 * h * self.slope[i + 1]
    }
}

impl<P: JointPath> JointPath for ArcLengthPath<P> {
    /// Joint-space arc length (rad).
    fn length(&self) -> f64 {
        self.sigma[self.sigma.len() - 1]
    }

    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        let inner_s: Vec<f64> = s_values.iter().map(|&sig| self.s_of(sig)).collect();
        let points = self.inner.sample(&inner_s)?;
        Ok(points
            .into_iter()
            .map(|p| {
                let v = norm(&p.dq);
                let t: Vec<f64> = p.dq.iter().map(|d| d / v).collect();
                let along: f64 = t.iter().zip(&p.ddq).map(|(a, b)| a * b).sum();
                let ddq = p
                    .ddq
                    .iter()
                    .zip(&t)
                    .map(|(dd, ti)| (dd - ti * along) / (v * v))
                    .collect();
                PathPoint { q: p.q, dq: t, ddq }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A circle of radius 2 traversed with a non-uniform speed: `θ(s) = π s²`.
    struct Circle;
    impl JointPath for Circle {
        fn length(&self) -> f64 {
            1.0
        }
        fn sample(&mut self, s: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
            use std::f64::consts::PI;
            Ok(s.iter()
                .map(|&s| {
                    let (th, dth, ddth) = (PI * s * s, 2.0 * PI * s + 0.1, 2.0 * PI);
                    let th = th + 0.1 * s;
                    let (sn, cs) = th.sin_cos();
                    PathPoint {
                        q: vec![2.0 * cs, 2.0 * sn],
                        dq: vec![-2.0 * sn * dth, 2.0 * cs * dth],
                        ddq: vec![
                            -2.0 * cs * dth * dth - 2.0 * sn * ddth,
                            -2.0 * sn * dth * dth + 2.0 * cs * ddth,
                        ],
                    }
                })
                .collect())
        }
    }

    #[test]
    fn a_circle_reparameterised_by_arc_length_has_unit_speed_and_curvature_one_half() {
        let mut p = ArcLengthPath::new(Circle, 400).unwrap();
        // θ(1) = π + 0.1: arc length 2(π + 0.1).
        let l = p.length();
        assert!(
            (l - 2.0 * (std::f64::consts::PI + 0.1)).abs() < 1e-10,
            "{l}"
        );
        let sig: Vec<f64> = (0..=50).map(|i| l * i as f64 / 50.0).collect();
        let pts = p.sample(&sig).unwrap();
        for (k, pt) in pts.iter().enumerate() {
            // Position: the point at angle σ/2 on the circle.
            let th = sig[k] / 2.0;
            assert!((pt.q[0] - 2.0 * th.cos()).abs() < 1e-9, "{k}");
            assert!((pt.q[1] - 2.0 * th.sin()).abs() < 1e-9, "{k}");
            assert!((norm(&pt.dq) - 1.0).abs() < 1e-12);
            assert!((norm(&pt.ddq) - 0.5).abs() < 1e-9, "{}", norm(&pt.ddq));
        }
    }
}
