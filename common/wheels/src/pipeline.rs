//! The one wheel pipeline: body torque → `u = G⁺ τ` (plus per-wheel torques from outside)
//! → the per-wheel limits at the present rotor momenta → the saturation monitor. The
//! disturbance service (its feedforward command) and the simulator (its wheel controller)
//! both drive their wheels through [`WheelPipeline::command`]; what they do with the
//! results (messages, clip logs) is theirs.
//!
//! Storage is fixed-size ([`MAX_WHEELS`]): no allocation per command.

use nalgebra::Vector3;

use crate::MAX_WHEELS;
use crate::cluster::WheelCluster;
use crate::limits::{LimitFlags, limit_wheel};
use crate::monitor::{SaturationMonitor, Thresholds, Transition, WheelReading};

/// A cluster with its limits and monitor, and the last command's per-wheel results.
#[derive(Debug, Clone)]
pub struct WheelPipeline {
    cluster: WheelCluster,
    monitor: SaturationMonitor,
    commanded: [f64; MAX_WHEELS],
    applied: [f64; MAX_WHEELS],
    flags: [LimitFlags; MAX_WHEELS],
    momentum: [f64; MAX_WHEELS],
}

impl WheelPipeline {
    pub fn new(cluster: WheelCluster, thresholds: Thresholds) -> WheelPipeline {
        WheelPipeline {
            cluster,
            monitor: SaturationMonitor::new(thresholds),
            commanded: [0.0; MAX_WHEELS],
            applied: [0.0; MAX_WHEELS],
            flags: [LimitFlags::NONE; MAX_WHEELS],
            momentum: [0.0; MAX_WHEELS],
        }
    }

    /// Commands the rotor torque `torque_b` (N·m, body axes; the spacecraft feels `−τ`):
    /// `u = G⁺ τ + extra` per wheel (`extra`: N·m added as they are, one per wheel, or empty),
    /// then the limits (torque, minimum torque, power, speed, in that order) at the rotor
    /// momenta `momentum_nms` (N·m·s, one per wheel; speed `Ω = h / J` relative to the
    /// spacecraft), then the monitor, which calls `on_transition` for each severity change.
    pub fn command(
        &mut self,
        torque_b: &Vector3<f64>,
        extra: &[f64],
        momentum_nms: &[f64],
        on_transition: impl FnMut(Transition),
    ) {
        let m = self.cluster.len();
        let commanded = &mut self.commanded[..m];
        self.cluster.distribute(torque_b, commanded);
        for (u, e) in commanded.iter_mut().zip(extra) {
            *u += *e;
        }
        let mut readings = [WheelReading::default(); MAX_WHEELS];
        for (k, spec) in self.cluster.wheels().iter().enumerate() {
            let h = momentum_nms[k];
            let (u, f) = limit_wheel(spec, self.commanded[k], h / spec.rotor_inertia);
            self.applied[k] = u;
            self.flags[k] = f;
            self.momentum[k] = h;
            readings[k] = WheelReading {
                commanded_torque: self.commanded[k],
                applied_torque: u,
                momentum: h,
            };
        }
        self.monitor
            .update(self.cluster.wheels(), &readings[..m], on_transition);
    }

    pub fn cluster(&self) -> &WheelCluster {
        &self.cluster
    }
    pub fn monitor(&self) -> &SaturationMonitor {
        &self.monitor
    }
    /// Pre-limit wheel torques of the last command (N·m).
    pub fn commanded(&self) -> &[f64] {
        &self.commanded[..self.cluster.len()]
    }
    /// Applied wheel torques of the last command (N·m).
    pub fn applied(&self) -> &[f64] {
        &self.applied[..self.cluster.len()]
    }
    /// The limits that acted on each wheel in the last command.
    pub fn flags(&self) -> &[LimitFlags] {
        &self.flags[..self.cluster.len()]
    }
    /// The rotor momenta the last command was limited at (N·m·s).
    pub fn momentum(&self) -> &[f64] {
        &self.momentum[..self.cluster.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cluster::tests::pyramid;
    use edm_codes::{LimitKind, Severity};

    #[test]
    fn torque_is_distributed_limited_and_monitored_per_wheel() {
        let cluster = WheelCluster::new(&pyramid()).unwrap();
        let mut p = WheelPipeline::new(cluster.clone(), Thresholds::default());
        // A body torque large enough to exceed 0.2 N·m on some wheels, wheel 0 spinning at
        // its speed limit (capacity 0.02 kg·m² × 600 rad/s = 12 N·m·s).
        let tau = Vector3::new(0.3, 0.0, 0.25);
        let momentum = [12.0, 0.0, 0.0, 0.0];
        let mut changes = Vec::new();
        p.command(&tau, &[], &momentum, |t| changes.push(t));
        // Independently: G⁺ τ, then the limit of each wheel alone.
        let mut u = [0.0; 4];
        cluster.distribute(&tau, &mut u);
        for k in 0..4 {
            assert_eq!(p.commanded()[k], u[k]);
            let speed = momentum[k] / cluster.wheels()[k].rotor_inertia;
            let (applied, flags) = limit_wheel(&cluster.wheels()[k], u[k], speed);
            assert_eq!((p.applied()[k], p.flags()[k]), (applied, flags));
        }
        assert!(p.flags()[0].has(LimitKind::Speed), "{:?}", p.flags());
        assert!(
            changes.iter().any(|t| t.wheel == 0
                && t.kind == LimitKind::Momentum
                && t.to == Severity::Saturated)
        );
        assert_eq!(p.monitor().worst(), Severity::Saturated);
        // Per-wheel torques from outside are added after G⁺, before the limits.
        p.command(
            &Vector3::zeros(),
            &[0.01, 0.0, 0.0, -0.5],
            &[0.0; 4],
            |_| {},
        );
        assert_eq!(p.commanded(), [0.01, 0.0, 0.0, -0.5]);
        assert_eq!(p.applied(), [0.01, 0.0, 0.0, -0.2]);
        assert!(p.flags()[3].has(LimitKind::Torque));
    }
}
