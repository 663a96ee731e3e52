//! The service's view of the wheel cluster: the rotor momentum estimate, and the one
//! `edm-wheels` pipeline (body torque → `G⁺` → limits → saturation monitor) driven at it.

use edm_msgs::{MAX_WHEELS, WheelTelemetry};
use edm_wheels::{LimitFlags, Thresholds, Transition, WheelCluster, WheelPipeline};
use nalgebra::Vector3;

use crate::config::SaturationSettings;

const _: () = assert!(MAX_WHEELS == edm_wheels::MAX_WHEELS);

/// Per-wheel state (arrays sized for the largest cluster; no allocation per update).
#[derive(Debug, Clone)]
pub struct WheelState {
    pipeline: WheelPipeline,
    /// Rotor momentum estimate (N·m·s).
    momentum: [f64; MAX_WHEELS],
    /// The body torque commanded last (N·m).
    torque_b: Vector3<f64>,
}

impl WheelState {
    pub fn new(
        cluster: WheelCluster,
        initial_momentum: &[f64],
        saturation: &SaturationSettings,
    ) -> WheelState {
        let mut momentum = [0.0; MAX_WHEELS];
        momentum[..initial_momentum.len()].copy_from_slice(initial_momentum);
        let thresholds = Thresholds {
            caution: saturation.caution,
            warning: saturation.warning,
            saturated: 1.0,
            hysteresis: saturation.hysteresis,
        };
        WheelState {
            pipeline: WheelPipeline::new(cluster, thresholds),
            momentum,
            torque_b: Vector3::zeros(),
        }
    }

    pub fn cluster(&self) -> &WheelCluster {
        self.pipeline.cluster()
    }

    /// Integrates the torque applied since the last command over `dt_s` seconds: the rotors
    /// gained `u·dt`.
    pub fn integrate(&mut self, dt_s: f64) {
        for (h, u) in self.momentum.iter_mut().zip(self.pipeline.applied()) {
            *h += u * dt_s;
        }
    }

    /// Replaces the estimate by measured momenta (from the simulator or hardware).
    pub fn follow(&mut self, telemetry: &WheelTelemetry) {
        let m = self.cluster().len().min(telemetry.wheel_count as usize);
        for k in 0..m {
            let h = telemetry.momentum_nms[k];
            if h.is_finite() {
                self.momentum[k] = h;
            }
        }
    }

    /// Commands body torque `torque_b` (N·m, torque on the rotors) through the pipeline at
    /// the present momentum estimate; `on_transition` sees each severity change.
    pub fn command(&mut self, torque_b: &Vector3<f64>, on_transition: impl FnMut(Transition)) {
        self.torque_b = *torque_b;
        let m = self.cluster().len();
        self.pipeline
            .command(torque_b, &[], &self.momentum[..m], on_transition);
    }

    pub fn torque_b(&self) -> &Vector3<f64> {
        &self.torque_b
    }
    pub fn commanded(&self) -> &[f64] {
        self.pipeline.commanded()
    }
    pub fn applied(&self) -> &[f64] {
        self.pipeline.applied()
    }
    pub fn flags(&self) -> &[LimitFlags] {
        self.pipeline.flags()
    }
    pub fn momentum(&self) -> &[f64] {
        &self.momentum[..self.cluster().len()]
    }
    /// Rotor speeds relative to the spacecraft (rad/s).
    pub fn speed(&self, k: usize) -> f64 {
        self.momentum[k] / self.cluster().wheels()[k].rotor_inertia
    }
}
