//! Seeded random joint states (reproducible across runs and machines).

use edm_model::{JointKind, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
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
