//! Paths joined end to end with a stop at every junction.
//!
//! Each segment is a path parameterised by arc length (`σ ∈ [0, L_k]`, unit speed); the chain
//! uses `s ∈ [0, Σ L_k]` and inside segment `k` maps `u = (s − S_k)/L_k` to
//! `σ = L_k g(u)` with the minimum-jerk blend `g(u) = 10u³ − 15u⁴ + 6u⁵` (`g' = g'' = 0` at
//! both ends). So `dq/ds = (dq/dσ) g'(u)` vanishes at every junction and the joint velocity
//! stays continuous even where two segments meet at an angle;
//! `d²q/ds² = (d²q/dσ²) g'² + (dq/dσ) g''/L_k`. Any velocity profile then traverses the
//! chain coming to rest at the junctions.

use crate::error::PlanError;
use crate::path::{JointPath, PathPoint};

/// Segments traversed one after the other, at rest at every junction.
#[derive(Debug, Clone)]
pub struct RestChain<P: JointPath> {
    segments: Vec<P>,
    /// Where each segment starts in `s`.
    starts: Vec<f64>,
}

/// `(g, g', g'')` of the minimum-jerk blend at `u ∈ [0, 1]`.
fn blend(u: f64) -> (f64, f64, f64) {
    let u = u.clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    (
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
    )
}

impl<P: JointPath> RestChain<P> {
    /// `None` without segments.
    pub fn new(segments: Vec<P>) -> Option<RestChain<P>> {
        if segments.is_empty() {
            return None;
        }
        let mut starts = Vec::with_capacity(segments.len());
        let mut acc = 0.0;
        for s in &segments {
            starts.push(acc);
            acc += s.length();
        }
        Some(RestChain { segments, starts })
    }

    pub fn segments(&self) -> &[P] {
        &self.segments
    }
}

impl<P: JointPath> JointPath for RestChain<P> {
    /// Total arc length (rad).
    fn length(&self) -> f64 {
        self.starts[self.starts.len() - 1] + self.segments[self.segments.len() - 1].length()
    }

    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        let count = self.segments.len();
        // Group the samples by segment (s ascending), sample each segment once.
        let mut out = Vec::with_capacity(s_values.len());
        let mut i = 0;
        for k in 0..count {
            let start = self.starts[k];
            let len = self.segments[k].length();
            let last = k + 1 == count;
            let mut local = Vec::new();
            let mut derivs = Vec::new();
            while i < s_values.len() && (last || s_values[i] < start + len) {
                let u = if len > 0.0 {
                    (s_values[i] - start) / len
                } else {
                    0.0
                };
                let (g, g1, g2) = blend(u);
                local.push(len * g);
                derivs.push((g1, g2));
                i += 1;
            }
            if local.is_empty() {
                continue;
            }
            let points = self.segments[k].sample(&local)?;
            for (p, (g1, g2)) in points.into_iter().zip(derivs) {
                // σ = L g(u), u = (s − S)/L: dσ/ds = g', d²σ/ds² = g''/L.
                let curv = if len > 0.0 { g2 / len } else { 0.0 };
                let ddq = p
                    .ddq
                    .iter()
                    .zip(&p.dq)
                    .map(|(dd, d)| dd * g1 * g1 + d * curv)
                    .collect();
                let dq = p.dq.iter().map(|d| d * g1).collect();
                out.push(PathPoint { q: p.q, dq, ddq });
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::path::StraightPath;

    #[test]
    fn a_chain_of_two_lines_stops_at_the_corner_and_its_derivatives_match_differences() {
        let a = StraightPath {
            from: vec![0.0, 0.0],
            to: vec![1.0, 0.0],
        };
        let b = StraightPath {
            from: vec![1.0, 0.0],
            to: vec![1.0, 2.0],
        };
        let mut c = RestChain::new(vec![a, b]).unwrap();
        assert!((c.length() - 3.0).abs() < 1e-15);
        let corner = c.sample(&[1.0]).unwrap();
        assert!(corner[0].q == vec![1.0, 0.0] || (corner[0].q[0] - 1.0).abs() < 1e-15);
        assert!(corner[0].dq.iter().all(|v| v.abs() < 1e-15));
        let e = 1e-6;
        for s in [0.3, 0.77, 1.4, 2.5] {
            let p = c.sample(&[s - e, s, s + e]).unwrap();
            for j in 0..2 {
                let fd1 = (p[2].q[j] - p[0].q[j]) / (2.0 * e);
                let fd2 = (p[2].dq[j] - p[0].dq[j]) / (2.0 * e);
                assert!((fd1 - p[1].dq[j]).abs() < 1e-7, "{s} {j}");
                assert!((fd2 - p[1].ddq[j]).abs() < 1e-5, "{s} {j}");
            }
        }
    }
}
