//! Velocity profiles: the normalised path parameter `u(τ) ∈ [0, 1]` over normalised time
//! `τ = t / T ∈ [0, 1]`, with `u(0) = 0`, `u(1) = 1` and zero rate at both ends.

use serde::Serialize;

/// How a path is traversed in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// Constant acceleration to the midpoint, then the same constant deceleration (the
    /// paper's Table 1 runs): `u = 2τ²`, then `1 − 2(1 − τ)²`.
    ConstantAcceleration,
    /// Half-sine velocity (the paper's Table 2 runs): `u = (1 − cos πτ) / 2`.
    HalfSine,
    /// Minimum jerk: `u = 10τ³ − 15τ⁴ + 6τ⁵` (zero acceleration at both ends too).
    MinimumJerk,
}

impl Profile {
    /// `(u, du/dτ, d²u/dτ²)` at `τ` (clamped to [0, 1]).
    pub fn eval(self, tau: f64) -> (f64, f64, f64) {
        let t = tau.clamp(0.0, 1.0);
        match self {
            Profile::ConstantAcceleration => {
                if t < 0.5 {
                    (2.0 * t * t, 4.0 * t, 4.0)
                } else {
                    let r = 1.0 - t;
                    (1.0 - 2.0 * r * r, 4.0 * r, -4.0)
                }
            }
            Profile::HalfSine => {
                let pi = std::f64::consts::PI;
                (
                    0.5 * (1.0 - (pi * t).cos()),
                    0.5 * pi * (pi * t).sin(),
                    0.5 * pi * pi * (pi * t).cos(),
                )
            }
            Profile::MinimumJerk => (
                t * t * t * (10.0 - 15.0 * t + 6.0 * t * t),
                30.0 * t * t * (1.0 - t) * (1.0 - t),
                60.0 * t * (1.0 - t) * (1.0 - 2.0 * t),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_start_and_end_at_rest_and_derivatives_match() {
        for p in [
            Profile::ConstantAcceleration,
            Profile::HalfSine,
            Profile::MinimumJerk,
        ] {
            let (u0, v0, _) = p.eval(0.0);
            let (u1, v1, _) = p.eval(1.0);
            assert!(u0.abs() < 1e-15 && (u1 - 1.0).abs() < 1e-15, "{p:?}");
            assert!(v0.abs() < 1e-12 && v1.abs() < 1e-12, "{p:?}");
            for k in 1..40 {
                let t = k as f64 / 40.0 + 0.003;
                let e = 1e-6;
                let (u, v, a) = p.eval(t);
                let fd_v = (p.eval(t + e).0 - p.eval(t - e).0) / (2.0 * e);
                let fd_a = (p.eval(t + e).1 - p.eval(t - e).1) / (2.0 * e);
                assert!((v - fd_v).abs() < 1e-6, "{p:?} τ={t}: {v} vs {fd_v}");
                assert!((a - fd_a).abs() < 1e-5, "{p:?} τ={t}: {a} vs {fd_a}");
                assert!((0.0..=1.0).contains(&u));
            }
        }
    }
}
