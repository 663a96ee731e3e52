//! The model a service computes with (request-response).

use iceoryx2::prelude::ZeroCopySend;

use super::{J, decode_text, live};
use crate::MAX_WHEELS as W;

/// Bytes of a fixed-size name (UTF-8, zero padded; [`super::encode_text`]).
pub const NAME_BYTES: usize = 64;

/// A request for the model a service computes with.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::ModelInfoRequest::v1")]
pub struct ModelInfoRequest {
    pub reserved: u64,
}

/// The model a service computes with: joints in `q` order and the limits it enforces.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::ModelInfoResponse::v2")]
pub struct ModelInfoResponse {
    /// Configured loop period (ns); 0 in on-command mode.
    pub period_ns: u64,
    pub pid: u32,
    pub dof: u32,
    pub wheel_count: u32,
    pub reserved: u32,
    pub model_name: [u8; NAME_BYTES],
    pub joint_names: [[u8; NAME_BYTES]; J],
    /// Enforced limits (rad or m, per s, per s²); infinite where unlimited.
    pub position_min: [f64; J],
    pub position_max: [f64; J],
    pub velocity_max: [f64; J],
    pub acceleration_max: [f64; J],
    /// The wheel cluster the service commands (its file's stem, e.g. `pyramid4`, or
    /// `inline`); the wheels below are `wheel_count` entries in wheel-command order.
    pub wheel_cluster: [u8; NAME_BYTES],
    pub wheel_names: [[u8; NAME_BYTES]; W],
    /// Unit spin axes in spacecraft body axes.
    pub wheel_axis_b: [[f64; 3]; W],
    /// Rotor inertia about the spin axis (kg·m²).
    pub wheel_rotor_inertia_kg_m2: [f64; W],
    /// Largest motor torque magnitude (N·m).
    pub wheel_torque_max_nm: [f64; W],
    /// Commands below this magnitude are not executed (N·m).
    pub wheel_torque_min_nm: [f64; W],
    /// Largest mechanical power `u·Ω` (W).
    pub wheel_power_max_w: [f64; W],
    /// Largest rotor speed magnitude relative to the spacecraft (rad/s).
    pub wheel_speed_max_rad_s: [f64; W],
}

impl ModelInfoResponse {
    pub const ZERO: ModelInfoResponse = ModelInfoResponse {
        period_ns: 0,
        pid: 0,
        dof: 0,
        wheel_count: 0,
        reserved: 0,
        model_name: [0; NAME_BYTES],
        joint_names: [[0; NAME_BYTES]; J],
        position_min: [0.0; J],
        position_max: [0.0; J],
        velocity_max: [0.0; J],
        acceleration_max: [0.0; J],
        wheel_cluster: [0; NAME_BYTES],
        wheel_names: [[0; NAME_BYTES]; W],
        wheel_axis_b: [[0.0; 3]; W],
        wheel_rotor_inertia_kg_m2: [0.0; W],
        wheel_torque_max_nm: [0.0; W],
        wheel_torque_min_nm: [0.0; W],
        wheel_power_max_w: [0.0; W],
        wheel_speed_max_rad_s: [0.0; W],
    };
    /// The joint names in `q` order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joint_names[..live(self.dof, J)]
            .iter()
            .map(decode_text)
            .collect()
    }

    /// The wheel cluster's name.
    pub fn wheel_cluster(&self) -> String {
        decode_text(&self.wheel_cluster)
    }

    /// The wheel names in wheel-command order.
    pub fn wheel_names(&self) -> Vec<String> {
        self.wheel_names[..live(self.wheel_count, W)]
            .iter()
            .map(decode_text)
            .collect()
    }
}
