//! What the simulator reports after each step.

use serde::Serialize;

/// Propellant used (kg).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Fuel {
    /// For the attitude torques: `∫ |τ| / (arm · Isp · g₀) dt` (kg).
    pub rotational_kg: f64,
    /// For the position forces: `∫ |F| / (Isp · g₀) dt` (kg).
    pub translational_kg: f64,
}

impl Fuel {
    pub fn total_kg(&self) -> f64 {
        self.rotational_kg + self.translational_kg
    }
}

/// Work done since the start (J).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Work {
    /// By the joint efforts, `∫ τ·q̇ dt`.
    pub joints_j: f64,
    /// By the wheel motors on the rotors, `∫ u·Ω dt`.
    pub wheel_motors_j: f64,
    /// By the external wrench (jets), `∫ (f_b·v_b + n_b·ω_b) dt`.
    pub external_j: f64,
}

/// The simulated state at the end of the last step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimState {
    /// Simulation time (s).
    pub time_s: f64,
    /// Spacecraft attitude: unit quaternion (w, x, y, z), body axes → inertial axes.
    pub attitude_wxyz: [f64; 4],
    /// Spacecraft frame origin, inertial axes (m).
    pub position_n_m: [f64; 3],
    /// Spacecraft frame origin velocity, body axes (m/s).
    pub velocity_b_m_s: [f64; 3],
    /// Spacecraft angular velocity, body axes (rad/s).
    pub angular_velocity_b_rad_s: [f64; 3],
    /// Joint positions (rad or m), model order.
    pub q: Vec<f64>,
    /// Joint rates (rad/s or m/s).
    pub qd: Vec<f64>,
    /// Joint accelerations at the end of the step (rad/s² or m/s²).
    pub qdd: Vec<f64>,
    /// Joint efforts at the end of the step (N·m or N): what the prescribed motion needs, or
    /// what the tracking controller applied.
    pub joint_effort: Vec<f64>,
    /// Rotor speeds relative to the spacecraft (rad/s).
    pub wheel_speed_rad_s: Vec<f64>,
    /// Rotor momenta `J_k Ω_k` about their axes (N·m·s).
    pub wheel_momentum_n_m_s: Vec<f64>,
    /// Propellant used (kg).
    pub fuel: Fuel,
    /// Total linear momentum, inertial axes (N·s).
    pub linear_momentum_n: [f64; 3],
    /// Total angular momentum about the inertial origin, rotors included, inertial axes (N·m·s).
    pub angular_momentum_n: [f64; 3],
    /// Kinetic energy, rotors included (J).
    pub kinetic_energy_j: f64,
    pub work: Work,
    /// `∫ |ω_b| dt` (rad).
    pub rotational_disturbance_rad: f64,
}

impl SimState {
    pub(crate) fn new(n: usize, m: usize) -> SimState {
        SimState {
            time_s: 0.0,
            attitude_wxyz: [1.0, 0.0, 0.0, 0.0],
            position_n_m: [0.0; 3],
            velocity_b_m_s: [0.0; 3],
            angular_velocity_b_rad_s: [0.0; 3],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            joint_effort: vec![0.0; n],
            wheel_speed_rad_s: vec![0.0; m],
            wheel_momentum_n_m_s: vec![0.0; m],
            fuel: Fuel::default(),
            linear_momentum_n: [0.0; 3],
            angular_momentum_n: [0.0; 3],
            kinetic_energy_j: 0.0,
            work: Work::default(),
            rotational_disturbance_rad: 0.0,
        }
    }
}

/// Running figures of merit over the whole run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Largest attitude error from the reference (rad).
    pub max_attitude_error_rad: f64,
    /// Largest `|q − q_cmd|` over joints and step ends (rad or m).
    pub joint_tracking_error_max: f64,
    /// Largest momentum-balance residual `|p − p₀ − ∫F dt|` (N·s) and the largest linear
    /// momentum scale (N·s): `|A ν_b|_lin + |B q̇|_lin + |∫F dt|`.
    pub linear_residual_max: f64,
    pub linear_scale_max: f64,
    /// The same for angular momentum about the inertial origin (N·m·s); the scale adds the
    /// rotors' `Σ J|Ω|` and `|r_n|` times the linear scale.
    pub angular_residual_max: f64,
    pub angular_scale_max: f64,
    /// Steps in which a tracking effort hit its limit.
    pub effort_clipped_steps: u64,
    /// Steps in which a jet force / torque hit its limit.
    pub jet_force_limited_steps: u64,
    pub jet_torque_limited_steps: u64,
}

impl Metrics {
    /// The relative momentum drift: the larger of the linear and angular residuals, each over
    /// its scale (0 if nothing moved).
    pub fn momentum_drift(&self) -> f64 {
        let rel = |r: f64, s: f64| if s > 0.0 { r / s } else { r };
        rel(self.linear_residual_max, self.linear_scale_max)
            .max(rel(self.angular_residual_max, self.angular_scale_max))
    }
}
