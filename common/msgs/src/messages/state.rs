//! The simulated system's state and the measured wheel state.

use iceoryx2::prelude::ZeroCopySend;

use super::{J, W, live};

/// The simulated system's state.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::SimState::v2")]
pub struct SimState {
    pub stamp_ns: u64,
    pub step: u64,
    /// Joint commands accepted so far; 0: none yet (then `command_sequence` means nothing).
    pub commands_accepted: u64,
    /// Sequence number of the last accepted joint command: in lockstep, the command this
    /// state is the result of.
    pub command_sequence: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// How far behind the wall clock the simulation runs in real-time mode (ns); 0 in lockstep.
    pub lag_ns: i64,
    /// Spacecraft attitude, body to inertial, unit quaternion (w, x, y, z).
    pub attitude_wxyz: [f64; 4],
    /// Spacecraft frame origin in inertial axes (m).
    pub position_n_m: [f64; 3],
    /// Spacecraft velocity, body axes (m/s).
    pub velocity_b_m_s: [f64; 3],
    /// Spacecraft angular velocity, body axes (rad/s).
    pub omega_b_rad_s: [f64; 3],
    pub dof: u32,
    pub wheel_count: u32,
    pub q: [f64; J],
    pub qd: [f64; J],
    pub wheel_speed_rad_s: [f64; W],
    pub wheel_momentum_nms: [f64; W],
    /// Propellant used for attitude and for position (kg).
    pub fuel_rotational_kg: f64,
    pub fuel_translational_kg: f64,
    /// Total linear (kg·m/s) and angular (N·m·s, about the inertial origin) momentum, inertial axes.
    pub linear_momentum_n: [f64; 3],
    pub angular_momentum_n: [f64; 3],
    /// J
    pub kinetic_energy_j: f64,
}

impl SimState {
    pub const ZERO: SimState = SimState {
        stamp_ns: 0,
        step: 0,
        commands_accepted: 0,
        command_sequence: 0,
        sim_time_s: 0.0,
        lag_ns: 0,
        attitude_wxyz: [1.0, 0.0, 0.0, 0.0],
        position_n_m: [0.0; 3],
        velocity_b_m_s: [0.0; 3],
        omega_b_rad_s: [0.0; 3],
        dof: 0,
        wheel_count: 0,
        q: [0.0; J],
        qd: [0.0; J],
        wheel_speed_rad_s: [0.0; W],
        wheel_momentum_nms: [0.0; W],
        fuel_rotational_kg: 0.0,
        fuel_translational_kg: 0.0,
        linear_momentum_n: [0.0; 3],
        angular_momentum_n: [0.0; 3],
        kinetic_energy_j: 0.0,
    };
    pub fn q(&self) -> &[f64] {
        &self.q[..live(self.dof, J)]
    }
}

/// Measured wheel state, published by the simulator or hardware for the service.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::WheelTelemetry::v1")]
pub struct WheelTelemetry {
    pub stamp_ns: u64,
    pub wheel_count: u32,
    pub reserved: u32,
    /// Rotor speed relative to the spacecraft (rad/s).
    pub speed_rad_s: [f64; W],
    /// Rotor momentum (N·m·s).
    pub momentum_nms: [f64; W],
}

impl WheelTelemetry {
    pub const ZERO: WheelTelemetry = WheelTelemetry {
        stamp_ns: 0,
        wheel_count: 0,
        reserved: 0,
        speed_rad_s: [0.0; W],
        momentum_nms: [0.0; W],
    };
}
