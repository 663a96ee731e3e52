//! Saturation monitoring with hysteresis.
//!
//! For each wheel and each monitored kind ([`LimitKind::MONITORED`]: torque, momentum,
//! speed, power) a usage fraction is
//! computed every update: `|u_cmd| / u_max`, `|h| / (J Ω_max)`, `|Ω| / Ω_max`, `max(u Ω, 0) /
//! P_max`. A severity rises as soon as the fraction crosses its threshold (caution, warning,
//! saturated) and falls only once the fraction is `hysteresis` below the threshold, so a
//! value hovering at a threshold does not chatter. Momentum and speed are the same physical
//! limit seen two ways (`h = J Ω`); both are reported because hardware telemetry gives one or
//! the other. Storage is fixed-size: no allocation per update.

use edm_codes::{LimitKind, Severity};

use crate::MAX_WHEELS;
use crate::cluster::WheelSpec;

/// Where a monitored kind's state is kept ([`LimitKind::MONITORED`] order); `None` for
/// limits that only act ([`LimitKind::MinimumTorque`]).
fn slot(kind: LimitKind) -> Option<usize> {
    LimitKind::MONITORED.iter().position(|k| *k == kind)
}

/// Thresholds as fractions of the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    pub caution: f64,
    pub warning: f64,
    /// Usually 1.0: at the limit.
    pub saturated: f64,
    /// How far below a threshold the fraction must fall to clear it.
    pub hysteresis: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            caution: 0.7,
            warning: 0.85,
            saturated: 1.0,
            hysteresis: 0.05,
        }
    }
}

/// A change of severity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    pub wheel: usize,
    /// One of [`LimitKind::MONITORED`].
    pub kind: LimitKind,
    pub from: Severity,
    pub to: Severity,
    /// `1 − fraction`: what is left of the limit (negative beyond it).
    pub margin: f64,
    /// Predicted seconds until the momentum/speed limit at the present torque; infinity if
    /// not approaching (or for kinds where it does not apply).
    pub time_to_saturation_s: f64,
}

/// The inputs of one update for one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelReading {
    /// Commanded (pre-limit) torque, N·m.
    pub commanded_torque: f64,
    /// Applied torque, N·m.
    pub applied_torque: f64,
    /// Rotor momentum, N·m·s.
    pub momentum: f64,
}

/// Severity state of every wheel and kind.
#[derive(Debug, Clone)]
pub struct SaturationMonitor {
    thresholds: Thresholds,
    state: [[Severity; 4]; MAX_WHEELS],
    fraction: [[f64; 4]; MAX_WHEELS],
}

impl SaturationMonitor {
    pub fn new(thresholds: Thresholds) -> Self {
        SaturationMonitor {
            thresholds,
            state: [[Severity::Info; 4]; MAX_WHEELS],
            fraction: [[0.0; 4]; MAX_WHEELS],
        }
    }

    /// The severity of `kind` at `wheel` ([`Severity::Info`]: nominal, also for a kind that
    /// is not monitored).
    pub fn severity(&self, wheel: usize, kind: LimitKind) -> Severity {
        slot(kind).map_or(Severity::Info, |i| self.state[wheel][i])
    }

    /// The highest severity over all wheels and kinds.
    pub fn worst(&self) -> Severity {
        self.state
            .iter()
            .flatten()
            .copied()
            .max()
            .unwrap_or(Severity::Info)
    }

    /// Updates from one reading per wheel; calls `on_transition` for every change.
    pub fn update(
        &mut self,
        specs: &[WheelSpec],
        readings: &[WheelReading],
        mut on_transition: impl FnMut(Transition),
    ) {
        for (k, (spec, r)) in specs.iter().zip(readings).enumerate() {
            let speed = r.momentum / spec.rotor_inertia;
            let fractions = [
                r.commanded_torque.abs() / spec.torque_max,
                r.momentum.abs() / spec.momentum_capacity(),
                speed.abs() / spec.speed_max,
                (r.applied_torque * speed).max(0.0) / spec.power_max,
            ];
            // Momentum grows at d|h|/dt = sign(h)·u.
            let growth = r.momentum.signum() * r.applied_torque;
            let time_to_saturation = if growth > 0.0 {
                (spec.momentum_capacity() - r.momentum.abs()).max(0.0) / growth
            } else {
                f64::INFINITY
            };
            for (i, kind) in LimitKind::MONITORED.into_iter().enumerate() {
                let f = fractions[i];
                self.fraction[k][i] = f;
                let from = self.state[k][i];
                let to = self.next(from, f);
                if to != from {
                    self.state[k][i] = to;
                    let tts = match kind {
                        LimitKind::Momentum | LimitKind::Speed => time_to_saturation,
                        _ => f64::INFINITY,
                    };
                    on_transition(Transition {
                        wheel: k,
                        kind,
                        from,
                        to,
                        margin: 1.0 - f,
                        time_to_saturation_s: tts,
                    });
                }
            }
        }
    }

    /// The usage fraction of the last update.
    pub fn fraction(&self, wheel: usize, kind: LimitKind) -> f64 {
        slot(kind).map_or(0.0, |i| self.fraction[wheel][i])
    }

    /// Rising follows the thresholds; falling follows them lowered by the hysteresis.
    fn next(&self, current: Severity, f: f64) -> Severity {
        let raw = self.level(f, 0.0);
        if raw >= current {
            raw
        } else {
            current.min(self.level(f, self.thresholds.hysteresis))
        }
    }

    fn level(&self, f: f64, lowered_by: f64) -> Severity {
        let t = &self.thresholds;
        if f >= t.saturated - lowered_by {
            Severity::Saturated
        } else if f >= t.warning - lowered_by {
            Severity::Warning
        } else if f >= t.caution - lowered_by {
            Severity::Caution
        } else {
            Severity::Info
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn spec() -> WheelSpec {
        WheelSpec {
            name: "w".into(),
            axis_b: Vector3::x(),
            rotor_inertia: 0.01,
            torque_max: 0.2,
            torque_min: 0.0,
            power_max: 1000.0,
            speed_max: 500.0, // capacity 5 N·m·s
        }
    }

    fn reading(h: f64, u: f64) -> WheelReading {
        WheelReading {
            commanded_torque: u,
            applied_torque: u,
            momentum: h,
        }
    }

    #[test]
    fn momentum_rises_through_caution_warning_saturated_and_falls_with_hysteresis() {
        let specs = [spec()];
        let mut m = SaturationMonitor::new(Thresholds::default());
        let mut seen = Vec::new();
        for h in [1.0, 3.6, 4.3, 5.0, 4.9, 4.6, 3.4, 3.3, 2.0] {
            m.update(&specs, &[reading(h, 0.1)], |t| {
                if t.kind == LimitKind::Momentum {
                    seen.push((h, t.to, t.time_to_saturation_s));
                }
            });
        }
        let levels: Vec<(f64, Severity)> = seen.iter().map(|(h, s, _)| (*h, *s)).collect();
        assert_eq!(
            levels,
            vec![
                (3.6, Severity::Caution),
                (4.3, Severity::Warning),
                (5.0, Severity::Saturated),
                // 4.9 (0.98) stays saturated: not 0.05 below 1.0.
                (4.6, Severity::Warning),
                // 3.4 (0.68) is below warning − 0.05 but not below caution − 0.05; 3.3 (0.66)
                // stays caution too.
                (3.4, Severity::Caution),
                (2.0, Severity::Info),
            ]
        );
        // Time to saturation at 3.6 N·m·s growing at 0.1 N·m: 14 s.
        assert!((seen[0].2 - 14.0).abs() < 1e-12);
    }

    #[test]
    fn a_torque_command_beyond_the_limit_is_saturated_at_once() {
        let specs = [spec()];
        let mut m = SaturationMonitor::new(Thresholds::default());
        let mut last = None;
        m.update(&specs, &[reading(0.0, 0.5)], |t| {
            if t.kind == LimitKind::Torque {
                last = Some(t);
            }
        });
        let t = last.unwrap();
        assert_eq!(t.to, Severity::Saturated);
        assert!((t.margin - (1.0 - 2.5)).abs() < 1e-12);
        assert_eq!(m.worst(), Severity::Saturated);
    }
}
