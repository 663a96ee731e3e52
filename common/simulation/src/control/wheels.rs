//! The wheel command of one step: feedforward (from the kernel or from outside) plus an
//! optional attitude PD, through the one `edm_wheels::WheelPipeline` (`u = G⁺ τ`, the limits
//! torque, minimum torque, power, speed — in that order — and the saturation monitor), as
//! the disturbance service's command goes. Every clip and every severity change is recorded
//! with its time.
//!
//! Sign: `τ` here is the torque the motors apply to the rotors (`G u`); the spacecraft feels
//! `−G u`. To produce a body torque `−K_p φ − K_d ω` the wheels are commanded
//! `τ_fb = K_p φ + K_d ω`.

use edm_wheels::{LimitFlags, LimitKind, MAX_WHEELS, Severity, WheelPipeline};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Most clip episodes and severity changes kept; later ones are counted, not stored.
pub const EVENT_CAPACITY: usize = 1024;

/// A run of consecutive steps in which one limit clipped one wheel's torque.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClipEpisode {
    pub wheel: usize,
    /// One of [`LimitKind::APPLIED`] (serialised by name).
    pub limit: LimitKind,
    /// Start of the first clipped step (s).
    pub start_s: f64,
    /// End of the last clipped step so far (s).
    pub end_s: f64,
    pub steps: u64,
    /// Largest `|commanded − applied|` in the episode (N·m).
    pub max_clipped_nm: f64,
}

/// A change of saturation severity reported by the monitor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeverityChange {
    pub time_s: f64,
    pub wheel: usize,
    /// The [`LimitKind`] name: `torque`, `momentum`, `speed` or `power`.
    pub kind: &'static str,
    /// [`Severity`] names: `info` (nominal), `caution`, `warning`, `saturated`.
    pub from: &'static str,
    pub to: &'static str,
    /// What is left of the limit, `1 − fraction` (negative beyond it).
    pub margin: f64,
    /// Predicted time to the momentum/speed limit at the present torque (s; infinite if not
    /// approaching).
    pub time_to_saturation_s: f64,
}

/// Per-step wheel telemetry (fixed size; entries `..count` are valid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelTelemetry {
    pub count: usize,
    /// Pre-limit motor torques (N·m).
    pub commanded_nm: [f64; MAX_WHEELS],
    /// Applied motor torques (N·m).
    pub applied_nm: [f64; MAX_WHEELS],
    /// The limits that acted on each wheel this step.
    pub limits: [LimitFlags; MAX_WHEELS],
    /// Rotor speeds relative to the spacecraft at the start of the step (rad/s).
    pub speed_rad_s: [f64; MAX_WHEELS],
    /// Rotor momenta `J Ω` at the start of the step (N·m·s).
    pub momentum_n_m_s: [f64; MAX_WHEELS],
    /// Feedforward and feedback parts of the commanded rotor torque `G u` (N·m, body axes).
    pub feedforward_b_nm: [f64; 3],
    pub feedback_b_nm: [f64; 3],
    /// The monitor's worst severity over wheels and kinds.
    pub worst: Severity,
}

impl Default for WheelTelemetry {
    fn default() -> Self {
        WheelTelemetry {
            count: 0,
            commanded_nm: [0.0; MAX_WHEELS],
            applied_nm: [0.0; MAX_WHEELS],
            limits: [LimitFlags::NONE; MAX_WHEELS],
            speed_rad_s: [0.0; MAX_WHEELS],
            momentum_n_m_s: [0.0; MAX_WHEELS],
            feedforward_b_nm: [0.0; 3],
            feedback_b_nm: [0.0; 3],
            worst: Severity::Info,
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct WheelController {
    pub pipeline: WheelPipeline,
    pub kp: Matrix3<f64>,
    pub kd: Matrix3<f64>,
    pub feedback: bool,
    /// Rotor momenta `J Ω` at the start of the step (N·m·s).
    momentum: [f64; MAX_WHEELS],
    open: [[Option<usize>; 4]; MAX_WHEELS],
    pub episodes: Vec<ClipEpisode>,
    pub changes: Vec<SeverityChange>,
    pub dropped_events: u64,
    pub telemetry: WheelTelemetry,
}

impl WheelController {
    pub fn new(
        pipeline: WheelPipeline,
        kp: Matrix3<f64>,
        kd: Matrix3<f64>,
        feedback: bool,
    ) -> WheelController {
        let m = pipeline.cluster().len();
        WheelController {
            pipeline,
            kp,
            kd,
            feedback,
            momentum: [0.0; MAX_WHEELS],
            open: [[None; 4]; MAX_WHEELS],
            episodes: Vec::with_capacity(EVENT_CAPACITY),
            changes: Vec::with_capacity(EVENT_CAPACITY),
            dropped_events: 0,
            telemetry: WheelTelemetry {
                count: m,
                ..WheelTelemetry::default()
            },
        }
    }

    /// The applied torques of the last [`WheelController::command`] (N·m).
    pub fn applied(&self) -> &[f64] {
        self.pipeline.applied()
    }

    /// Computes the step's wheel torques. `feedforward_b`: rotor torque `G u` wanted (N·m,
    /// body axes); `external`: per-wheel torques added as they are (N·m), or empty;
    /// `att_err_b` (rad), `omega_b` (rad/s); `speeds` (rad/s); the step spans `[t, t + dt]`.
    #[allow(clippy::too_many_arguments)]
    pub fn command(
        &mut self,
        t: f64,
        dt: f64,
        feedforward_b: &Vector3<f64>,
        external: &[f64],
        att_err_b: &Vector3<f64>,
        omega_b: &Vector3<f64>,
        speeds: &[f64],
    ) {
        let feedback = if self.feedback {
            self.kp * att_err_b + self.kd * omega_b
        } else {
            Vector3::zeros()
        };
        let m = self.pipeline.cluster().len();
        for (k, spec) in self.pipeline.cluster().wheels().iter().enumerate() {
            self.momentum[k] = spec.rotor_inertia * speeds[k];
        }
        let (changes, dropped) = (&mut self.changes, &mut self.dropped_events);
        let total = feedforward_b + feedback;
        self.pipeline
            .command(&total, external, &self.momentum[..m], |tr| {
                if changes.len() < EVENT_CAPACITY {
                    changes.push(SeverityChange {
                        time_s: t,
                        wheel: tr.wheel,
                        kind: tr.kind.name(),
                        from: tr.from.name(),
                        to: tr.to.name(),
                        margin: tr.margin,
                        time_to_saturation_s: tr.time_to_saturation_s,
                    });
                } else {
                    *dropped += 1;
                }
            });
        self.record_clips(t, dt);
        let p = &self.pipeline;
        let tel = &mut self.telemetry;
        tel.commanded_nm[..m].copy_from_slice(p.commanded());
        tel.applied_nm[..m].copy_from_slice(p.applied());
        tel.limits[..m].copy_from_slice(p.flags());
        tel.speed_rad_s[..m].copy_from_slice(&speeds[..m]);
        tel.momentum_n_m_s[..m].copy_from_slice(&self.momentum[..m]);
        tel.feedforward_b_nm = [feedforward_b.x, feedforward_b.y, feedforward_b.z];
        tel.feedback_b_nm = [feedback.x, feedback.y, feedback.z];
        tel.worst = p.monitor().worst();
    }

    /// Opens, extends or closes clip episodes from this step's flags.
    fn record_clips(&mut self, t: f64, dt: f64) {
        let p = &self.pipeline;
        for k in 0..p.cluster().len() {
            let clipped = (p.commanded()[k] - p.applied()[k]).abs();
            for (li, limit) in LimitKind::APPLIED.iter().enumerate() {
                let acted = p.flags()[k].has(*limit);
                match (acted, self.open[k][li]) {
                    (true, Some(i)) => {
                        let e = &mut self.episodes[i];
                        e.end_s = t + dt;
                        e.steps += 1;
                        e.max_clipped_nm = e.max_clipped_nm.max(clipped);
                    }
                    (true, None) => {
                        if self.episodes.len() < EVENT_CAPACITY {
                            self.open[k][li] = Some(self.episodes.len());
                            self.episodes.push(ClipEpisode {
                                wheel: k,
                                limit: *limit,
                                start_s: t,
                                end_s: t + dt,
                                steps: 1,
                                max_clipped_nm: clipped,
                            });
                        } else {
                            self.dropped_events += 1;
                        }
                    }
                    (false, Some(_)) => self.open[k][li] = None,
                    (false, None) => {}
                }
            }
        }
    }
}
