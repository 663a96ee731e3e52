//! Reaction-jet attitude and position control with fuel accounting.
//!
//! The jets act on the spacecraft's centroid (its own centre of mass `c₀`, the paper's
//! convention): a force `F_b` through `c₀` and a pure torque `τ_b` from thruster couples. The
//! kernel's base wrench is taken at the spacecraft frame origin, so it is
//! `f_b = F_b`, `n_b = τ_b + c₀ × F_b`.
//!
//! PD laws (body axes), sampled at the start of a step and held over it:
//! `τ_b = −K_p φ − K_d ω_b` with `φ` the attitude error rotation vector and
//! `F_n = −K_p,pos (r_c − r_c,ref) − K_d,pos ṙ_c` for the centroid position `r_c` (inertial),
//! `F_b = Rᵀ F_n`. Limits keep the direction and scale the magnitude down: `|F| ≤ F_max`,
//! `|τ| ≤ τ_max`. A minimum impulse bit `I_min`: a step whose commanded impulse is below it
//! fires nothing (`|F| Δt < I_min`, `|τ| Δt / arm < I_min`).
//!
//! Fuel (kg of propellant), kept apart for the two parts as the paper does, with the
//! idealised throttled jets producing exactly the commanded force (`|·|` the Euclidean norm):
//! - translational: `ṁ = |F| / (Isp g₀)`;
//! - rotational: a torque comes from couples of thrusters at distance `arm` from the centroid
//!   on opposite sides, total thrust `|τ|/arm`, so `ṁ = |τ| / (arm · Isp · g₀)`.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Standard gravity (m/s²), the `g₀` of the specific impulse.
pub const G0_M_S2: f64 = 9.80665;

/// Gains and limits, validated by the simulator.
#[derive(Debug, Clone)]
pub(crate) struct JetController {
    pub kp_att: Matrix3<f64>,
    pub kd_att: Matrix3<f64>,
    pub kp_pos: f64,
    pub kd_pos: f64,
    pub force_max: f64,
    pub torque_max: f64,
    pub min_impulse: f64,
    pub moment_arm: f64,
    pub isp: f64,
    /// Attitude errors below this fire no attitude jets (rad).
    pub deadband: f64,
}

/// One step's jet command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JetOutput {
    /// Force through the spacecraft centroid (N, body axes).
    pub force_b: Vector3<f64>,
    /// Couple torque (N·m, body axes).
    pub torque_b: Vector3<f64>,
    /// Propellant mass flow for the torque (kg/s).
    pub rotational_flow_kg_s: f64,
    /// Propellant mass flow for the force (kg/s).
    pub translational_flow_kg_s: f64,
    /// The force / torque limit acted this step.
    pub force_limited: bool,
    pub torque_limited: bool,
}

impl JetController {
    /// `att_err_b`: attitude error rotation vector (rad, body axes); `omega_b` (rad/s);
    /// `pos_err_n` (m) and `vel_n` (m/s): the centroid's, inertial; `rot`: body → inertial;
    /// `dt`: how long the command is held (s).
    pub fn command(
        &self,
        att_err_b: &Vector3<f64>,
        omega_b: &Vector3<f64>,
        pos_err_n: &Vector3<f64>,
        vel_n: &Vector3<f64>,
        rot: &Rotation3<f64>,
        dt: f64,
    ) -> JetOutput {
        let mut torque = if att_err_b.norm() < self.deadband {
            Vector3::zeros()
        } else {
            -(self.kp_att * att_err_b) - self.kd_att * omega_b
        };
        let force_n = -(pos_err_n * self.kp_pos) - vel_n * self.kd_pos;
        let mut force = rot.inverse_transform_vector(&force_n);
        let mut out = JetOutput::default();
        let tn = torque.norm();
        if tn > self.torque_max {
            torque *= self.torque_max / tn;
            out.torque_limited = true;
        }
        let fnorm = force.norm();
        if fnorm > self.force_max {
            force *= self.force_max / fnorm;
            out.force_limited = true;
        }
        if force.norm() * dt < self.min_impulse {
            force = Vector3::zeros();
        }
        if torque.norm() * dt / self.moment_arm < self.min_impulse {
            torque = Vector3::zeros();
        }
        out.force_b = force;
        out.torque_b = torque;
        out.translational_flow_kg_s = force.norm() / (self.isp * G0_M_S2);
        out.rotational_flow_kg_s = torque.norm() / (self.moment_arm * self.isp * G0_M_S2);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> JetController {
        JetController {
            kp_att: Matrix3::identity() * 4.0,
            kd_att: Matrix3::identity() * 2.0,
            kp_pos: 10.0,
            kd_pos: 5.0,
            force_max: 1.0,
            torque_max: 0.5,
            min_impulse: 0.0,
            moment_arm: 0.5,
            isp: 200.0,
            deadband: 0.0,
        }
    }

    #[test]
    fn pd_limits_and_fuel() {
        let c = controller();
        let rot = Rotation3::identity();
        let z = Vector3::zeros();
        let out = c.command(&Vector3::new(0.01, 0.0, 0.0), &z, &z, &z, &rot, 1e-3);
        assert!((out.torque_b - Vector3::new(-0.04, 0.0, 0.0)).norm() < 1e-15);
        // 0.04 N·m on a 0.5 m arm is 0.08 N of thrust.
        assert!((out.rotational_flow_kg_s - 0.08 / (200.0 * G0_M_S2)).abs() < 1e-18);
        assert_eq!(out.translational_flow_kg_s, 0.0);
        let out = c.command(&z, &z, &Vector3::new(0.0, 1.0, 0.0), &z, &rot, 1e-3);
        assert!(out.force_limited && (out.force_b.norm() - 1.0).abs() < 1e-15);
        assert!(out.force_b.y < 0.0);
    }

    #[test]
    fn minimum_impulse_and_deadband_suppress_small_commands() {
        let mut c = controller();
        c.min_impulse = 1e-4;
        let rot = Rotation3::identity();
        let z = Vector3::zeros();
        // 0.04 N·m → 0.08 N for 1 ms: 8e-5 N·s < 1e-4.
        let out = c.command(&Vector3::new(0.01, 0.0, 0.0), &z, &z, &z, &rot, 1e-3);
        assert_eq!(out.torque_b, z);
        c.min_impulse = 0.0;
        c.deadband = 0.02;
        let out = c.command(&Vector3::new(0.01, 0.0, 0.0), &z, &z, &z, &rot, 1e-3);
        assert_eq!(out.torque_b, z);
    }
}
