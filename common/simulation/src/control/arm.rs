//! Computed-torque joint tracking: the desired joint acceleration
//! `q̈* = q̈_d + k_d (q̇_d − q̇) + k_p (q_d − q)` is imposed through the full floating-base
//! dynamics (the efforts that produce exactly `q̈*` with the spacecraft free to react), so the
//! joint error obeys `ë + k_d ė + k_p e = 0` up to the hold over a step and the effort limits.
//!
//! The controller runs at the step rate: once per step, on the state at the step's start
//! (the hybrid dynamics at that state give the efforts), and its efforts are held over the
//! step's RK4 stages, as a real 1 kHz joint controller's are. Re-evaluating it at every
//! stage would model a continuous-time controller that no flight computer runs, and would
//! cost a second dynamics solve per stage.

use edm_model::Model;

#[derive(Debug, Clone)]
pub(crate) struct ComputedTorque {
    /// 1/s²
    pub kp: f64,
    /// 1/s
    pub kd: f64,
    /// Per joint `effort_max` (N·m or N) if limiting is on.
    pub effort_max: Vec<Option<f64>>,
}

impl ComputedTorque {
    pub fn new(model: &Model, bandwidth: f64, damping: f64, limit: bool) -> ComputedTorque {
        ComputedTorque {
            kp: bandwidth * bandwidth,
            kd: 2.0 * damping * bandwidth,
            effort_max: model
                .joints()
                .iter()
                .map(|j| if limit { j.limits.effort } else { None })
                .collect(),
        }
    }

    /// Writes `q̈*` from the desired `(q_d, q̇_d, q̈_d)` and the actual `(q, q̇)`.
    pub fn desired_acceleration(
        &self,
        desired: (&[f64], &[f64], &[f64]),
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) {
        let (qd_d, qdot_d, qdd_d) = desired;
        for j in 0..out.len() {
            out[j] = qdd_d[j] + self.kd * (qdot_d[j] - qd[j]) + self.kp * (qd_d[j] - q[j]);
        }
    }

    /// Clips efforts at the limits; returns how many were clipped.
    pub fn clip(&self, effort: &mut [f64]) -> usize {
        let mut clipped = 0;
        for (e, max) in effort.iter_mut().zip(&self.effort_max) {
            if let Some(max) = max
                && e.abs() > *max
            {
                *e = max.copysign(*e);
                clipped += 1;
            }
        }
        clipped
    }
}
