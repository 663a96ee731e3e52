//! Clamped cubic spline through joint-position samples, with zero velocity at both ends.
//!
//! Why this interpolant: the arm starts and ends at rest, the equations of motion need `q̈`,
//! and the simulator's RK4 needs `q̈` continuous inside a maneuver (a jump in `q̈` between two
//! integration stages costs an O(h) local error). A cubic spline is the smoothest
//! interpolant with continuous `q̈` (C²) — it minimises `∫ q̈² dt` among all C² interpolants —
//! and the clamped end conditions `q̇(t₀) = q̇(t_N) = 0` make the arm start and stop at rest.
//! The price: `q̈` is in general not zero at the two ends, so it steps from 0 to `q̈(t₀)` at the
//! start and back to 0 at the end (the simulator evaluates one-sided limits there, see
//! [`crate::Side`]). A quintic with zero end accelerations would remove the steps but
//! overshoots more between samples.
//!
//! Outside `[t₀, t_N]` the first / last sample is held (`q̇ = q̈ = 0`).

use crate::{CurveError, Side};

/// One joint's spline: knot values and the second derivatives at the knots ("moments").
#[derive(Debug, Clone, PartialEq)]
struct JointSpline {
    y: Vec<f64>,
    m: Vec<f64>,
}

/// A C² trajectory through samples `q(tᵢ)`, `i = 0..N`, in the model's joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineTrajectory {
    times: Vec<f64>,
    joints: Vec<JointSpline>,
}

impl SplineTrajectory {
    /// Builds the spline. `times` (s) strictly increasing and finite, at least two;
    /// `samples[i]` is `q(tᵢ)` (rad or m), one value per joint, all finite.
    pub fn new(times: Vec<f64>, samples: &[Vec<f64>]) -> Result<Self, CurveError> {
        if times.len() < 2 || samples.len() != times.len() {
            return Err(CurveError::TooFewSamples(times.len().min(samples.len())));
        }
        for (i, w) in times.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(CurveError::NotIncreasing {
                    row: i + 1,
                    previous: w[0],
                    time: w[1],
                });
            }
        }
        let dof = samples[0].len();
        let mut joints = Vec::with_capacity(dof);
        for j in 0..dof {
            let mut y = Vec::with_capacity(samples.len());
            for (row, s) in samples.iter().enumerate() {
                let v = *s.get(j).ok_or(CurveError::RowLength {
                    row,
                    expected: dof,
                    got: s.len(),
                })?;
                if !v.is_finite() {
                    return Err(CurveError::NonFiniteSample { row, joint: j });
                }
                y.push(v);
            }
            let m = clamped_moments(&times, &y);
            joints.push(JointSpline { y, m });
        }
        Ok(SplineTrajectory { times, joints })
    }

    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// First sample time (s).
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }
    /// Last sample time (s).
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// `q, q̇, q̈` at `t`; at a knot, `side` picks the one-sided limit of `q̈`.
    pub fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let last = self.times.len() - 1;
        let hold = |k: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]| {
            for (j, s) in self.joints.iter().enumerate() {
                q[j] = s.y[k];
                qd[j] = 0.0;
                qdd[j] = 0.0;
            }
        };
        let t0 = self.times[0];
        let tn = self.times[last];
        if t < t0 || (t == t0 && side == Side::Left) {
            return hold(0, q, qd, qdd);
        }
        if t > tn || (t == tn && side == Side::Right) {
            return hold(last, q, qd, qdd);
        }
        // Interval i with tᵢ ≤ t ≤ tᵢ₊₁ (right side: tᵢ ≤ t < tᵢ₊₁; left: tᵢ < t ≤ tᵢ₊₁).
        let upper = match side {
            Side::Right => self.times.partition_point(|&x| x <= t),
            Side::Left => self.times.partition_point(|&x| x < t),
        };
        let i = upper.clamp(1, last) - 1;
        let (ta, tb) = (self.times[i], self.times[i + 1]);
        let h = tb - ta;
        let a = (tb - t) / h;
        let b = (t - ta) / h;
        for (j, s) in self.joints.iter().enumerate() {
            let (ya, yb, ma, mb) = (s.y[i], s.y[i + 1], s.m[i], s.m[i + 1]);
            q[j] = a * ya + b * yb + ((a * a * a - a) * ma + (b * b * b - b) * mb) * h * h / 6.0;
            qd[j] = (yb - ya) / h - (3.0 * a * a - 1.0) / 6.0 * h * ma
                + (3.0 * b * b - 1.0) / 6.0 * h * mb;
            qdd[j] = a * ma + b * mb;
        }
    }
}

/// Second derivatives at the knots of the cubic spline with `S'(t₀) = S'(t_N) = 0`
/// (tridiagonal system, Thomas algorithm; diagonally dominant, so no pivoting).
fn clamped_moments(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sub = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut sup = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    diag[0] = h[0] / 3.0;
    sup[0] = h[0] / 6.0;
    rhs[0] = (y[1] - y[0]) / h[0];
    for i in 1..n - 1 {
        sub[i] = h[i - 1] / 6.0;
        diag[i] = (h[i - 1] + h[i]) / 3.0;
        sup[i] = h[i] / 6.0;
        rhs[i] = (y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1];
    }
    sub[n - 1] = h[n - 2] / 6.0;
    diag[n - 1] = h[n - 2] / 3.0;
    rhs[n - 1] = -(y[n - 1] - y[n - 2]) / h[n - 2];
    for i in 1..n {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - sup[i] * m[i + 1]) / diag[i];
    }
    m
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn eval(s: &SplineTrajectory, t: f64, side: Side) -> (f64, f64, f64) {
        let (mut q, mut qd, mut qdd) = ([0.0], [0.0], [0.0]);
        s.sample(t, side, &mut q, &mut qd, &mut qdd);
        (q[0], qd[0], qdd[0])
    }

    fn example() -> SplineTrajectory {
        let times = vec![0.0, 0.4, 1.0, 1.3, 2.0];
        let ys = [0.0, 0.3, -0.2, 0.5, 1.0];
        SplineTrajectory::new(times, &ys.iter().map(|y| vec![*y]).collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn interpolates_starts_and_ends_at_rest_and_is_c2() {
        let s = example();
        for (t, y) in [(0.0, 0.0), (0.4, 0.3), (1.0, -0.2), (1.3, 0.5), (2.0, 1.0)] {
            assert!((eval(&s, t, Side::Right).0 - y).abs() < 1e-14);
            assert!((eval(&s, t, Side::Left).0 - y).abs() < 1e-14);
        }
        assert!(eval(&s, 0.0, Side::Right).1.abs() < 1e-14);
        assert!(eval(&s, 2.0, Side::Left).1.abs() < 1e-14);
        // q̇ and q̈ continuous across interior knots.
        for knot in [0.4, 1.0, 1.3] {
            let (l, r) = (eval(&s, knot, Side::Left), eval(&s, knot, Side::Right));
            assert!((l.1 - r.1).abs() < 1e-12 && (l.2 - r.2).abs() < 1e-12);
        }
        // Held outside; the one-sided limits at the ends.
        assert_eq!(eval(&s, -1.0, Side::Right), (0.0, 0.0, 0.0));
        assert_eq!(eval(&s, 0.0, Side::Left), (0.0, 0.0, 0.0));
        assert_eq!(eval(&s, 2.0, Side::Right), (1.0, 0.0, 0.0));
        assert!(eval(&s, 2.0, Side::Left).2 != 0.0);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let s = example();
        let d = 1e-6;
        for t in [0.1, 0.55, 0.9, 1.6, 1.95] {
            let (_, qd, qdd) = eval(&s, t, Side::Right);
            let fd1 = (eval(&s, t + d, Side::Right).0 - eval(&s, t - d, Side::Right).0) / (2.0 * d);
            let fd2 = (eval(&s, t + d, Side::Right).1 - eval(&s, t - d, Side::Right).1) / (2.0 * d);
            assert!((qd - fd1).abs() < 1e-8, "{t}: {qd} vs {fd1}");
            assert!((qdd - fd2).abs() < 1e-7, "{t}: {qdd} vs {fd2}");
        }
    }

    #[test]
    fn two_samples_give_a_rest_to_rest_cubic() {
        let s = SplineTrajectory::new(vec![0.0, 2.0], &[vec![0.0], vec![1.0]]).unwrap();
        // The cubic 3τ² − 2τ³.
        let (q, qd, _) = eval(&s, 1.0, Side::Right);
        assert!((q - 0.5).abs() < 1e-15 && (qd - 0.75).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_times() {
        let err = SplineTrajectory::new(vec![0.0, 1.0, 1.0], &[vec![0.0], vec![1.0], vec![2.0]]);
        assert!(matches!(err, Err(CurveError::NotIncreasing { row: 2, .. })));
        let err = SplineTrajectory::new(vec![0.0], &[vec![0.0]]);
        assert!(matches!(err, Err(CurveError::TooFewSamples(1))));
    }
}
