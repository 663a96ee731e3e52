//! The model a service computes with (request-response).

use iceoryx2::prelude::ZeroCopySend;

use super::{J, decode_text, live};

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
#[type_name("edm::ModelInfoResponse::v1")]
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
    };
    /// The joint names in `q` order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joint_names[..live(self.dof, J)]
            .iter()
            .map(decode_text)
            .collect()
    }
}
