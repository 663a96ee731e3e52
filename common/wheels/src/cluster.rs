//! Wheel cluster geometry and limits.

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

use crate::MAX_WHEELS;

/// One wheel as written in a config file (`[[wheels.wheel]]`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WheelConfig {
    pub name: String,
    /// Spin axis in spacecraft body axes (normalised on load).
    pub axis_b: [f64; 3],
    /// Rotor inertia about the spin axis (kg·m²).
    pub rotor_inertia_kg_m2: f64,
    /// Largest motor torque magnitude (N·m).
    pub torque_max_nm: f64,
    /// Commands below this magnitude are not executed (N·m); 0 disables.
    #[serde(default)]
    pub torque_min_nm: f64,
    /// Largest mechanical power the motor may deliver to the rotor, `u·Ω` (W).
    pub power_max_w: f64,
    /// Largest rotor speed magnitude relative to the spacecraft (rad/s).
    pub speed_max_rad_s: f64,
}

/// A cluster as written in a config file: `[wheels] wheel = [...]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WheelClusterConfig {
    #[serde(rename = "wheel")]
    pub wheels: Vec<WheelConfig>,
}

/// A validated wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelSpec {
    pub name: String,
    /// Unit spin axis, body axes.
    pub axis_b: Vector3<f64>,
    /// kg·m²
    pub rotor_inertia: f64,
    /// N·m
    pub torque_max: f64,
    /// N·m
    pub torque_min: f64,
    /// W
    pub power_max: f64,
    /// rad/s
    pub speed_max: f64,
}

impl WheelSpec {
    /// Momentum capacity `J·Ω_max` (N·m·s).
    pub fn momentum_capacity(&self) -> f64 {
        self.rotor_inertia * self.speed_max
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClusterError {
    #[error("wheel cluster: {0} wheels; between 3 and {MAX_WHEELS} are supported")]
    WheelCount(usize),
    #[error("wheel '{wheel}': {what} must be {rule} (got {value})")]
    BadValue {
        wheel: String,
        what: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error("wheel '{0}': the spin axis is zero")]
    ZeroAxis(String),
    #[error(
        "the wheel axes do not span 3-D space (smallest singular value of G is {0:e}): some \
         body axis cannot be controlled"
    )]
    Degenerate(f64),
    #[error("wheel cluster config: {0}")]
    Syntax(String),
}

/// A validated cluster with `G` and its pseudo-inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelCluster {
    wheels: Vec<WheelSpec>,
    /// `(G Gᵀ)⁻¹`, so that `G⁺ τ = Gᵀ (G Gᵀ)⁻¹ τ`.
    gram_inverse: Matrix3<f64>,
}

impl WheelCluster {
    /// Validates a config: 3..=8 wheels, unit axes spanning 3-D, positive limits.
    pub fn new(config: &WheelClusterConfig) -> Result<WheelCluster, ClusterError> {
        let m = config.wheels.len();
        if !(3..=MAX_WHEELS).contains(&m) {
            return Err(ClusterError::WheelCount(m));
        }
        let mut wheels = Vec::with_capacity(m);
        for w in &config.wheels {
            let positive = |what: &'static str, value: f64| {
                if value.is_finite() && value > 0.0 {
                    Ok(value)
                } else {
                    Err(ClusterError::BadValue {
                        wheel: w.name.clone(),
                        what,
                        rule: "positive and finite",
                        value,
                    })
                }
            };
            let axis = Vector3::from(w.axis_b);
            if !axis.iter().all(|x| x.is_finite()) || axis.norm() < 1e-12 {
                return Err(ClusterError::ZeroAxis(w.name.clone()));
            }
            let torque_max = positive("torque_max_nm", w.torque_max_nm)?;
            if !(w.torque_min_nm.is_finite() && (0.0..torque_max).contains(&w.torque_min_nm)) {
                return Err(ClusterError::BadValue {
                    wheel: w.name.clone(),
                    what: "torque_min_nm",
                    rule: "at least 0 and below torque_max_nm",
                    value: w.torque_min_nm,
                });
            }
            wheels.push(WheelSpec {
                name: w.name.clone(),
                axis_b: axis.normalize(),
                rotor_inertia: positive("rotor_inertia_kg_m2", w.rotor_inertia_kg_m2)?,
                torque_max,
                torque_min: w.torque_min_nm,
                power_max: positive("power_max_w", w.power_max_w)?,
                speed_max: positive("speed_max_rad_s", w.speed_max_rad_s)?,
            });
        }
        let gram: Matrix3<f64> = wheels.iter().map(|w| w.axis_b * w.axis_b.transpose()).sum();
        let smallest = gram.symmetric_eigenvalues().min().max(0.0).sqrt();
        if smallest < 1e-6 {
            return Err(ClusterError::Degenerate(smallest));
        }
        let gram_inverse = gram
            .try_inverse()
            .ok_or(ClusterError::Degenerate(smallest))?;
        Ok(WheelCluster {
            wheels,
            gram_inverse,
        })
    }

    /// Parses `[[wheel]]` tables from TOML text (the `[wheels]` table of a config).
    pub fn from_toml_str(text: &str) -> Result<WheelCluster, ClusterError> {
        let config: WheelClusterConfig =
            toml::from_str(text).map_err(|e| ClusterError::Syntax(e.to_string()))?;
        WheelCluster::new(&config)
    }

    pub fn wheels(&self) -> &[WheelSpec] {
        &self.wheels
    }

    pub fn len(&self) -> usize {
        self.wheels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.wheels.is_empty()
    }

    /// Minimum-norm wheel torques for a body torque: `u = G⁺ τ` (N·m). `out` has one entry per
    /// wheel.
    pub fn distribute(&self, torque_b: &Vector3<f64>, out: &mut [f64]) {
        let y = self.gram_inverse * torque_b;
        for (u, w) in out.iter_mut().zip(&self.wheels) {
            *u = w.axis_b.dot(&y);
        }
    }

    /// The body-axes vector `G u` of per-wheel values (torques or momenta).
    pub fn combine(&self, per_wheel: &[f64]) -> Vector3<f64> {
        self.wheels
            .iter()
            .zip(per_wheel)
            .map(|(w, u)| w.axis_b * *u)
            .sum()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn pyramid() -> WheelClusterConfig {
        let beta: f64 = 54.74_f64.to_radians();
        let (s, c) = beta.sin_cos();
        let axes = [[s, 0.0, c], [0.0, s, c], [-s, 0.0, c], [0.0, -s, c]];
        WheelClusterConfig {
            wheels: axes
                .iter()
                .enumerate()
                .map(|(i, a)| WheelConfig {
                    name: format!("w{i}"),
                    axis_b: *a,
                    rotor_inertia_kg_m2: 0.02,
                    torque_max_nm: 0.2,
                    torque_min_nm: 0.0,
                    power_max_w: 50.0,
                    speed_max_rad_s: 600.0,
                })
                .collect(),
        }
    }

    #[test]
    fn distribute_reproduces_the_torque_with_minimum_norm() {
        let cluster = WheelCluster::new(&pyramid()).unwrap();
        let tau = Vector3::new(0.03, -0.05, 0.07);
        let mut u = [0.0; 4];
        cluster.distribute(&tau, &mut u);
        assert!((cluster.combine(&u) - tau).norm() < 1e-15);
        // Minimum norm: u is orthogonal to the null space of G (here (1, -1, 1, -1)).
        let null = [1.0, -1.0, 1.0, -1.0];
        let dot: f64 = u.iter().zip(null).map(|(a, b)| a * b).sum();
        assert!(dot.abs() < 1e-15);
    }

    #[test]
    fn degenerate_or_bad_clusters_are_rejected() {
        let mut planar = pyramid();
        for w in &mut planar.wheels {
            w.axis_b[2] = 0.0;
        }
        assert!(matches!(
            WheelCluster::new(&planar),
            Err(ClusterError::Degenerate(_))
        ));
        let mut bad = pyramid();
        bad.wheels[1].torque_max_nm = -1.0;
        let err = WheelCluster::new(&bad).unwrap_err();
        assert!(err.to_string().contains("w1") && err.to_string().contains("torque_max_nm"));
        let mut two = pyramid();
        two.wheels.truncate(2);
        assert_eq!(WheelCluster::new(&two), Err(ClusterError::WheelCount(2)));
    }
}
