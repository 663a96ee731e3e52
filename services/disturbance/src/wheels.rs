//! The service's view of the wheel cluster: body torque to per-wheel commands through the
//! limits, momentum estimates, saturation monitoring.

use edm_msgs::{MAX_WHEELS, WheelTelemetry};
use edm_wheels::limits::limit_wheel;
use edm_wheels::monitor::{Thresholds, WheelReading};
use edm_wheels::{LimitFlags, SaturationMonitor, Transition, WheelCluster};
use nalgebra::Vector3;

use crate::config::SaturationSettings;

const _: () = assert!(MAX_WHEELS == edm_wheels::MAX_WHEELS);

/// Per-wheel state (arrays sized for the largest cluster; no allocation per update).
#[derive(Debug, Clone)]
pub struct WheelState {
    cluster: WheelCluster,
    monitor: SaturationMonitor,
    /// Rotor momentum estimate (N·m·s).
    momentum: [f64; MAX_WHEELS],
    commanded: [f64; MAX_WHEELS],
    applied: [f64; MAX_WHEELS],
    flags: [LimitFlags; MAX_WHEELS],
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
        WheelState {
            monitor: SaturationMonitor::new(Thresholds {
                caution: saturation.caution,
                warning: saturation.warning,
                saturated: 1.0,
                hysteresis: saturation.hysteresis,
            }),
            cluster,
            momentum,
            commanded: [0.0; MAX_WHEELS],
            applied: [0.0; MAX_WHEELS],
            flags: [LimitFlags::NONE; MAX_WHEELS],
            torque_b: Vector3::zeros(),
        }
    }

    pub fn cluster(&self) -> &WheelCluster {
        &self.cluster
    }

    /// Integrates the torque applied since the last command over `dt_s` seconds: the rotors
    /// gained `u·dt`.
    pub fn integrate(&mut self, dt_s: f64) {
        for k in 0..self.cluster.len() {
            self.momentum[k] += self.applied[k] * dt_s;
        }
    }

    /// Replaces the estimate by measured momenta (from the simulator or hardware).
    pub fn follow(&mut self, telemetry: &WheelTelemetry) {
        let m = self.cluster.len().min(telemetry.wheel_count as usize);
        for k in 0..m {
            let h = telemetry.momentum_nms[k];
            if h.is_finite() {
                self.momentum[k] = h;
            }
        }
    }

    /// Commands body torque `torque_b` (N·m, torque on the rotors): `G⁺ τ`, then the limits
    /// at the present speeds, then the saturation monitor; `on_transition` sees each change.
    pub fn command(&mut self, torque_b: &Vector3<f64>, on_transition: impl FnMut(Transition)) {
        let m = self.cluster.len();
        self.torque_b = *torque_b;
        self.cluster.distribute(torque_b, &mut self.commanded[..m]);
        let mut readings = [WheelReading::default(); MAX_WHEELS];
        for (k, spec) in self.cluster.wheels().iter().enumerate() {
            let speed = self.momentum[k] / spec.rotor_inertia;
            let (u, f) = limit_wheel(spec, self.commanded[k], speed);
            self.applied[k] = u;
            self.flags[k] = f;
            readings[k] = WheelReading {
                commanded_torque: self.commanded[k],
                applied_torque: u,
                momentum: self.momentum[k],
            };
        }
        self.monitor
            .update(self.cluster.wheels(), &readings[..m], on_transition);
    }

    pub fn torque_b(&self) -> &Vector3<f64> {
        &self.torque_b
    }
    pub fn commanded(&self) -> &[f64] {
        &self.commanded[..self.cluster.len()]
    }
    pub fn applied(&self) -> &[f64] {
        &self.applied[..self.cluster.len()]
    }
    pub fn flags(&self) -> &[LimitFlags] {
        &self.flags[..self.cluster.len()]
    }
    pub fn momentum(&self) -> &[f64] {
        &self.momentum[..self.cluster.len()]
    }
    /// Rotor speeds relative to the spacecraft (rad/s).
    pub fn speed(&self, k: usize) -> f64 {
        self.momentum[k] / self.cluster.wheels()[k].rotor_inertia
    }
}
