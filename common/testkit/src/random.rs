//! Seeded random joint states (reproducible across runs and machines).

use edm_model::{JointKind, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A seeded stream of raw 64-bit words, for generated-input tests: a failure replays from
/// its seed.
#[derive(Debug)]
pub struct Seeded(ChaCha8Rng);

impl Seeded {
    pub fn new(seed: u64) -> Seeded {
        Seeded(rng(seed))
    }

    /// The next raw word (every bit pattern, so `f64::from_bits` gives NaNs and infinities too).
    pub fn word(&mut self) -> u64 {
        self.0.random()
    }

    /// An index in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        self.0.random_range(0..n)
    }
}

/// Uniform in `[-scale, scale]`.
pub fn symmetric(rng: &mut ChaCha8Rng, scale: f64) -> f64 {
    rng.random_range(-scale..=scale)
}

/// A random configuration inside the joint limits (rotational joints without limits: ±π;
/// prismatic joints without limits: ±0.5 m).
pub fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| match j.limits.position {
            Some((lo, hi)) if hi > lo => rng.random_range(lo..=hi),
            Some((lo, _)) => lo,
            None if j.kind == JointKind::Prismatic => symmetric(rng, 0.5),
            None => symmetric(rng, std::f64::consts::PI),
        })
        .collect()
}

/// A random vector of `n` values in `[-scale, scale]`.
pub fn random_vector(n: usize, rng: &mut ChaCha8Rng, scale: f64) -> Vec<f64> {
    (0..n).map(|_| symmetric(rng, scale)).collect()
}

/// `count` waypoints of `n` joints, `0.6 sin(0.7 k + 1.3 j)` rad for waypoint k, joint j:
/// deterministic, and between any two of them every joint moves (a simulator workload).
pub fn sweeping_waypoints(n: usize, count: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|k| {
            (0..n)
                .map(|j| 0.6 * ((k as f64) * 0.7 + j as f64 * 1.3).sin())
                .collect()
        })
        .collect()
}
