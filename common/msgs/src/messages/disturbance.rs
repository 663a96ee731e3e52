//! What the disturbance service publishes: its report, the wheel command and saturation
//! warnings.

use iceoryx2::prelude::ZeroCopySend;

use super::{J, W, live};

/// What the disturbance service computed for one command.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::DisturbanceReport::v1")]
pub struct DisturbanceReport {
    /// The command this was computed from.
    pub command_sequence: u64,
    pub command_stamp_ns: u64,
    /// When the computation finished (ns, CLOCK_MONOTONIC).
    pub compute_stamp_ns: u64,
    /// Kernel time for this report (ns).
    pub compute_time_ns: u64,
    pub dof: u32,
    pub rank: u32,
    pub nullity: u32,
    /// [`crate::OutputMode`] code.
    pub output_mode: u8,
    pub reserved: [u8; 3],
    /// `Z2` row-major: `z2[axis][joint]`, rad of spacecraft rotation per unit joint motion.
    pub z2: [[f64; J]; 3],
    /// Descending; `min(dof, 3)` valid, the rest zero.
    pub singular_values: [f64; 3],
    /// The largest singular value: the hot-spot index (rad/rad).
    pub sigma_max: f64,
    /// `null_basis[k][joint]`: the k-th orthonormal basis vector of `Ker(Z2)`, `k < nullity`.
    pub null_basis: [[f64; J]; J],
    /// `ω_b = Z2 q̇` (rad/s).
    pub omega_b_rad_s: [f64; 3],
    /// `h_w,b = S Z2 q̇` (N·m·s).
    pub wheel_momentum_b_nms: [f64; 3],
    /// `τ_w,b = d/dt h_w,b` (N·m), torque on the rotors.
    pub wheel_torque_b_nm: [f64; 3],
}

// SAFETY: every field is an integer, a float or an array of them: all-zero bytes are a valid
// value (`DisturbanceReport::ZERO`).
unsafe impl bytemuck::Zeroable for DisturbanceReport {}

impl DisturbanceReport {
    pub const ZERO: DisturbanceReport = DisturbanceReport {
        command_sequence: 0,
        command_stamp_ns: 0,
        compute_stamp_ns: 0,
        compute_time_ns: 0,
        dof: 0,
        rank: 0,
        nullity: 0,
        output_mode: 0,
        reserved: [0; 3],
        z2: [[0.0; J]; 3],
        singular_values: [0.0; 3],
        sigma_max: 0.0,
        null_basis: [[0.0; J]; J],
        omega_b_rad_s: [0.0; 3],
        wheel_momentum_b_nms: [0.0; 3],
        wheel_torque_b_nm: [0.0; 3],
    };
    /// Writes onto `dst`, whose bytes are all zero, every part of this report that may be
    /// nonzero: the header, the first `dof` entries of each `Z2` row and of the first `dof`
    /// null-basis rows, the singular values and the wheel terms. Then `dst == self` for any
    /// report whose entries past `dof` are zero, as the service leaves them (it writes only
    /// those entries; the tests check the equality for its reports). With
    /// `StreamPublisher::publish_onto_zeroed`: the publish copies what a 7-joint arm uses,
    /// about 700 of the 9 112 bytes.
    pub fn write_used_onto_zeroed(&self, dst: &mut DisturbanceReport) {
        let n = live(self.dof, J);
        dst.command_sequence = self.command_sequence;
        dst.command_stamp_ns = self.command_stamp_ns;
        dst.compute_stamp_ns = self.compute_stamp_ns;
        dst.compute_time_ns = self.compute_time_ns;
        dst.dof = self.dof;
        dst.rank = self.rank;
        dst.nullity = self.nullity;
        dst.output_mode = self.output_mode;
        dst.reserved = self.reserved;
        for (d, s) in dst.z2.iter_mut().zip(&self.z2) {
            d[..n].copy_from_slice(&s[..n]);
        }
        dst.singular_values = self.singular_values;
        dst.sigma_max = self.sigma_max;
        for (d, s) in dst.null_basis[..n].iter_mut().zip(&self.null_basis[..n]) {
            d[..n].copy_from_slice(&s[..n]);
        }
        dst.omega_b_rad_s = self.omega_b_rad_s;
        dst.wheel_momentum_b_nms = self.wheel_momentum_b_nms;
        dst.wheel_torque_b_nm = self.wheel_torque_b_nm;
    }

    /// Row `axis` of `Z2` (x, y, z = 0, 1, 2).
    pub fn z2_row(&self, axis: usize) -> &[f64] {
        &self.z2[axis.min(2)][..live(self.dof, J)]
    }
    /// The k-th null-space basis vector.
    pub fn null_vector(&self, k: usize) -> &[f64] {
        &self.null_basis[k.min(J - 1)][..live(self.dof, J)]
    }
    pub fn singular_values(&self) -> &[f64] {
        &self.singular_values[..live(self.dof, 3)]
    }
}

/// The feedforward wheel command, before and after limits.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::WheelCommand::v2")]
pub struct WheelCommand {
    pub command_sequence: u64,
    pub command_stamp_ns: u64,
    pub compute_stamp_ns: u64,
    /// The service's cycle that computed it, from 1; one wheel command per cycle, so a gap
    /// is a wheel command a subscriber missed (v2).
    pub cycle: u64,
    /// `stamp_ns` of the wheel telemetry this cycle took over before commanding the wheels
    /// (ns, the telemetry's own stamp); 0 when no new telemetry had arrived (v2).
    pub telemetry_stamp_ns: u64,
    pub wheel_count: u32,
    /// [`crate::OutputMode`] code.
    pub output_mode: u8,
    pub reserved: [u8; 3],
    /// Body torque the rotors should receive, `τ_w,b` (N·m); zero in safe mode.
    pub torque_b_nm: [f64; 3],
    /// Per wheel, `G⁺ τ_w,b` (N·m).
    pub commanded_nm: [f64; W],
    /// Per wheel after the limits (N·m): what to apply.
    pub applied_nm: [f64; W],
    /// Per wheel, which limits acted (bits: 1 torque, 2 minimum torque, 4 power, 8 speed).
    pub limit_flags: [u8; W],
    /// Estimated rotor momentum (N·m·s).
    pub momentum_nms: [f64; W],
    /// Estimated rotor speed relative to the spacecraft (rad/s).
    pub speed_rad_s: [f64; W],
}

impl WheelCommand {
    pub const ZERO: WheelCommand = WheelCommand {
        command_sequence: 0,
        command_stamp_ns: 0,
        compute_stamp_ns: 0,
        cycle: 0,
        telemetry_stamp_ns: 0,
        wheel_count: 0,
        output_mode: 0,
        reserved: [0; 3],
        torque_b_nm: [0.0; 3],
        commanded_nm: [0.0; W],
        applied_nm: [0.0; W],
        limit_flags: [0; W],
        momentum_nms: [0.0; W],
        speed_rad_s: [0.0; W],
    };
    pub fn applied(&self) -> &[f64] {
        &self.applied_nm[..live(self.wheel_count, W)]
    }
    pub fn commanded(&self) -> &[f64] {
        &self.commanded_nm[..live(self.wheel_count, W)]
    }
}

/// A wheel is approaching, or at, a limit.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::SaturationWarning::v1")]
pub struct SaturationWarning {
    pub stamp_ns: u64,
    /// What is left of the limit, as a fraction (negative beyond it).
    pub margin: f64,
    /// Predicted time until the momentum/speed limit at the present torque (s); infinite if
    /// not approaching.
    pub time_to_saturation_s: f64,
    /// [`crate::Severity`] code: caution, warning or saturated (info: cleared).
    pub severity: u8,
    /// [`crate::LimitKind`] code.
    pub kind: u8,
    /// Wheel index.
    pub wheel: u8,
    pub reserved: [u8; 5],
}

impl SaturationWarning {
    pub const ZERO: SaturationWarning = SaturationWarning {
        stamp_ns: 0,
        margin: 0.0,
        time_to_saturation_s: 0.0,
        severity: 0,
        kind: 0,
        wheel: 0,
        reserved: [0; 5],
    };
}
