//! The payload types. Each has a `ZERO` constant (large arrays have no `Default`) and
//! accessors that slice the fixed arrays to the live length, clamped to capacity so a
//! corrupt count can never index out of bounds.

use iceoryx2::prelude::ZeroCopySend;

use crate::codes::REJECTION_REASONS;
use crate::{MAX_JOINTS, MAX_WHEELS};

const J: usize = MAX_JOINTS;
const W: usize = MAX_WHEELS;

fn live(count: u32, capacity: usize) -> usize {
    (count as usize).min(capacity)
}

/// A joint command: where the arm is commanded to be, how fast and how it accelerates.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::JointCommand::v1")]
pub struct JointCommand {
    /// Strictly increasing per commander.
    pub sequence: u64,
    /// When the commander produced it (ns, CLOCK_MONOTONIC).
    pub stamp_ns: u64,
    /// Number of joints used in the arrays.
    pub dof: u32,
    pub reserved: u32,
    /// Joint positions (rad or m), model joint order.
    pub q: [f64; J],
    /// Joint rates (rad/s or m/s).
    pub qd: [f64; J],
    /// Joint accelerations (rad/s² or m/s²).
    pub qdd: [f64; J],
}

impl JointCommand {
    pub const ZERO: JointCommand = JointCommand {
        sequence: 0,
        stamp_ns: 0,
        dof: 0,
        reserved: 0,
        q: [0.0; J],
        qd: [0.0; J],
        qdd: [0.0; J],
    };
    /// A command from slices; `None` if they differ in length or exceed the capacity.
    pub fn new(
        sequence: u64,
        stamp_ns: u64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Option<JointCommand> {
        let n = q.len();
        if n > J || qd.len() != n || qdd.len() != n {
            return None;
        }
        let mut c = JointCommand::ZERO;
        c.sequence = sequence;
        c.stamp_ns = stamp_ns;
        c.dof = n as u32;
        c.q[..n].copy_from_slice(q);
        c.qd[..n].copy_from_slice(qd);
        c.qdd[..n].copy_from_slice(qdd);
        Some(c)
    }
    pub fn q(&self) -> &[f64] {
        &self.q[..live(self.dof, J)]
    }
    pub fn qd(&self) -> &[f64] {
        &self.qd[..live(self.dof, J)]
    }
    pub fn qdd(&self) -> &[f64] {
        &self.qdd[..live(self.dof, J)]
    }
}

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
#[type_name("edm::WheelCommand::v1")]
pub struct WheelCommand {
    pub command_sequence: u64,
    pub command_stamp_ns: u64,
    pub compute_stamp_ns: u64,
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

/// A severity-tagged event (rejected commands, stale commands, dead peers, slips, …).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::Event::v2")]
pub struct Event {
    pub stamp_ns: u64,
    /// The command sequence concerned, if any.
    pub sequence: u64,
    /// A number that goes with the code (count, seconds, …; see [`crate::EventCode`]).
    pub value: f64,
    /// [`crate::EventCode`] code.
    pub code: u16,
    /// [`crate::Severity`] code.
    pub severity: u8,
    /// A sub-code, e.g. the [`crate::CommandRejection`] reason.
    pub detail: u8,
    /// [`crate::Source`] code: which kind of process published it.
    pub source: u8,
    pub reserved: [u8; 3],
}

impl Event {
    pub const ZERO: Event = Event {
        stamp_ns: 0,
        sequence: 0,
        value: 0.0,
        code: 0,
        severity: 0,
        detail: 0,
        source: 0,
        reserved: [0; 3],
    };
}

/// Health telemetry of a fixed-rate service.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::Health::v1")]
pub struct Health {
    pub stamp_ns: u64,
    /// Cycles run since start.
    pub cycles: u64,
    /// Configured period (ns); 0 in on-command mode.
    pub period_ns: u64,
    /// Execution time of the last cycle (ns).
    pub last_exec_ns: u64,
    /// Largest execution time since start (ns).
    pub max_exec_ns: u64,
    /// Missed periods (timer expirations beyond one per wake-up).
    pub cycle_slips: u64,
    pub commands_accepted: u64,
    /// Indexed by [`crate::CommandRejection`] code.
    pub rejected_by_reason: [u64; 8],
    /// Cycles that found no fresh command within the stale timeout.
    pub stale_cycles: u64,
    /// Times commands went stale (transitions).
    pub stale_events: u64,
    /// Distinct commanders (publishers) seen since start.
    pub peers_seen: u32,
    /// Commanders connected now.
    pub peers_connected: u32,
    /// Process id of the service.
    pub pid: u32,
    /// [`crate::OutputMode`] code of the last output.
    pub output_mode: u8,
    pub reserved: [u8; 3],
}

impl Health {
    pub const ZERO: Health = Health {
        stamp_ns: 0,
        cycles: 0,
        period_ns: 0,
        last_exec_ns: 0,
        max_exec_ns: 0,
        cycle_slips: 0,
        commands_accepted: 0,
        rejected_by_reason: [0; 8],
        stale_cycles: 0,
        stale_events: 0,
        peers_seen: 0,
        peers_connected: 0,
        pid: 0,
        output_mode: 0,
        reserved: [0; 3],
    };
    /// Total rejected commands.
    pub fn rejected(&self) -> u64 {
        self.rejected_by_reason.iter().sum()
    }
}

const _: () = assert!(REJECTION_REASONS <= 8);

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

/// Bytes of a fixed-size name (UTF-8, zero padded).
pub const NAME_BYTES: usize = 64;

/// A name in a fixed byte array: UTF-8, zero padded, truncated at a character boundary if
/// longer than [`NAME_BYTES`].
pub fn encode_name(name: &str) -> [u8; NAME_BYTES] {
    let mut out = [0u8; NAME_BYTES];
    let mut end = name.len().min(NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    out[..end].copy_from_slice(&name.as_bytes()[..end]);
    out
}

/// The name in a fixed byte array, up to the first zero; invalid UTF-8 is replaced.
pub fn decode_name(bytes: &[u8; NAME_BYTES]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(NAME_BYTES);
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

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
            .map(decode_name)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, size_of};

    /// Copies a value through raw bytes, as shared memory does.
    fn through_bytes<T: Copy>(value: &T) -> T {
        let mut bytes = vec![0u8; size_of::<T>()];
        // SAFETY: T is Copy, plain old data (repr(C), numbers only); the buffer has its size
        // and read_unaligned handles the Vec's alignment.
        unsafe {
            core::ptr::copy_nonoverlapping(
                value as *const T as *const u8,
                bytes.as_mut_ptr(),
                bytes.len(),
            );
            core::ptr::read_unaligned(bytes.as_ptr() as *const T)
        }
    }

    #[test]
    fn layouts_are_what_peers_expect() {
        // A change here is a wire-format change: bump the type name's version.
        assert_eq!(size_of::<JointCommand>(), 24 + 3 * 8 * J);
        assert_eq!(
            size_of::<DisturbanceReport>(),
            48 + 8 * (3 * J + 4 + J * J + 9)
        );
        assert_eq!(size_of::<WheelCommand>(), 32 + 24 + 8 * W * 4 + W);
        assert_eq!(size_of::<SaturationWarning>(), 32);
        assert_eq!(size_of::<Event>(), 32);
        assert_eq!(size_of::<Health>(), 8 * 17 + 16);
        assert_eq!(
            size_of::<SimState>(),
            48 + 8 * (4 + 9) + 8 + 8 * (2 * J + 2 * W + 9)
        );
        assert_eq!(size_of::<WheelTelemetry>(), 16 + 16 * W);
        for align in [
            align_of::<JointCommand>(),
            align_of::<DisturbanceReport>(),
            align_of::<WheelCommand>(),
            align_of::<SaturationWarning>(),
            align_of::<Event>(),
            align_of::<Health>(),
            align_of::<SimState>(),
            align_of::<WheelTelemetry>(),
        ] {
            assert_eq!(align, 8);
        }
    }

    #[test]
    fn type_names_are_versioned() {
        // SAFETY: type_name only returns the literal from the derive.
        let names = unsafe {
            [
                JointCommand::type_name(),
                DisturbanceReport::type_name(),
                WheelCommand::type_name(),
                SaturationWarning::type_name(),
                Event::type_name(),
                Health::type_name(),
                SimState::type_name(),
                WheelTelemetry::type_name(),
            ]
        };
        for n in names {
            let version = n.rsplit("::v").next().and_then(|v| v.parse::<u32>().ok());
            assert!(
                n.starts_with("edm::") && version.is_some(),
                "{n}: edm::<Type>::v<N>"
            );
        }
        // Layout changes bump the version (Event gained its source in v2).
        // SAFETY: type_name only returns the literal from the derive.
        assert_eq!(unsafe { Event::type_name() }, "edm::Event::v2");
    }

    #[test]
    fn messages_survive_a_trip_through_bytes() {
        let q: Vec<f64> = (0..7).map(|i| i as f64 * 0.1 - 0.3).collect();
        let c = JointCommand::new(42, 7, &q, &q, &q).unwrap();
        let back = through_bytes(&c);
        assert_eq!(back, c);
        assert_eq!(back.q(), q.as_slice());
        let mut r = DisturbanceReport::ZERO;
        r.dof = 7;
        r.z2[2][6] = -0.25;
        r.null_basis[3][1] = 0.5;
        let back = through_bytes(&r);
        assert_eq!(back.z2_row(2)[6], -0.25);
        assert_eq!(back.null_vector(3)[1], 0.5);
        let mut h = Health::ZERO;
        h.rejected_by_reason[2] = 5;
        h.rejected_by_reason[6] = 1;
        assert_eq!(through_bytes(&h).rejected(), 6);
    }

    #[test]
    fn names_round_trip_and_truncate_on_character_boundaries() {
        assert_eq!(decode_name(&encode_name("joint1")), "joint1");
        let long = "é".repeat(40); // 80 bytes
        let back = decode_name(&encode_name(&long));
        assert_eq!(back, "é".repeat(32));
        let mut info = ModelInfoResponse::ZERO;
        info.dof = 2;
        info.joint_names[0] = encode_name("a");
        info.joint_names[1] = encode_name("b");
        assert_eq!(through_bytes(&info).joint_names(), ["a", "b"]);
    }

    #[test]
    fn corrupt_counts_are_clamped_not_trusted() {
        let mut c = JointCommand::ZERO;
        c.dof = 1_000_000;
        assert_eq!(c.q().len(), J);
        assert!(JointCommand::new(0, 0, &[0.0; J + 1], &[0.0; J + 1], &[0.0; J + 1]).is_none());
        assert!(JointCommand::new(0, 0, &[0.0; 3], &[0.0; 2], &[0.0; 3]).is_none());
    }
}

// ---------------------------------------------------------------------------------------
// Planning requests (request-response on `Topic::Plan`, served by `edm-planner`).
// ---------------------------------------------------------------------------------------

/// Joint configurations a [`PlanResponse`] carries: the trajectory decimated to at most this
/// many samples, evenly spaced in time, both ends included.
pub const PLAN_WAYPOINTS: usize = 64;

/// Bytes of the human-readable note of a [`PlanResponse`] (UTF-8, zero padded).
pub const PLAN_NOTE_BYTES: usize = 256;

/// How a [`PlanRequest`] wants the path found ([`PlanRequest::method`] codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanMethod {
    /// The straight line in joint space.
    Straight = 0,
    /// Least `∫|Z2 dq|` plus a small length weight, by graph search on the map.
    HotSpot = 1,
    /// Rotate the spacecraft about the start end-effector point, then follow the start's
    /// zero-disturbance line (planar two-joint arms).
    Relocate = 2,
    /// Stay inside `Ker(Z2)` (redundant arms): to a joint goal (the paper's method) or to an
    /// inertial end-effector goal.
    ZeroDisturbance = 3,
}

/// Velocity profile along the path ([`PlanRequest::profile`] codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanProfile {
    ConstantAcceleration = 0,
    HalfSine = 1,
    MinimumJerk = 2,
}

/// What the spacecraft does during an end-effector goal ([`PlanRequest::base`] codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanBase {
    /// Held in place by its control system.
    Held = 0,
    /// Free floating at zero momentum.
    FreeFloating = 1,
}

/// Which goal a [`PlanRequest`] gives ([`PlanRequest::goal_kind`] codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanGoal {
    /// `PlanRequest::to` (joint values).
    Joints = 0,
    /// `PlanRequest::goal_ee_n_m` (inertial end-effector position).
    EndEffector = 1,
}

/// The outcome of a request ([`PlanResponse::status`] codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanStatus {
    /// Planned; the metrics and waypoints are valid.
    Planned = 0,
    /// The request itself is malformed (unknown code, wrong joint count, non-finite value).
    InvalidRequest = 1,
    /// The method does not apply to this model or goal.
    Unsupported = 2,
    /// The end-effector goal is out of the arm's reach.
    OutOfReach = 3,
    /// The method found no path (e.g. no zero-disturbance path reaches the goal).
    NotFound = 4,
    /// Anything else failed (kernel, integration); see the note.
    Failed = 5,
}

macro_rules! plan_codes {
    ($t:ident { $($v:ident),+ }) => {
        impl $t {
            /// Every value, in code order.
            pub const ALL: &'static [$t] = &[$($t::$v),+];
            /// The wire code.
            pub fn code(self) -> u8 {
                self as u8
            }
            /// The value for a wire code, if it is one.
            pub fn from_code(code: u8) -> Option<$t> {
                $t::ALL.iter().copied().find(|v| v.code() == code)
            }
        }
    };
}
plan_codes!(PlanMethod {
    Straight,
    HotSpot,
    Relocate,
    ZeroDisturbance
});
plan_codes!(PlanProfile {
    ConstantAcceleration,
    HalfSine,
    MinimumJerk
});
plan_codes!(PlanBase { Held, FreeFloating });
plan_codes!(PlanGoal {
    Joints,
    EndEffector
});
plan_codes!(PlanStatus {
    Planned,
    InvalidRequest,
    Unsupported,
    OutOfReach,
    NotFound,
    Failed
});

/// A planning request: from a joint configuration to a joint or end-effector goal, over a
/// duration, with a velocity profile; optionally streamed as [`JointCommand`]s.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::PlanRequest::v1")]
pub struct PlanRequest {
    /// Chosen by the client, echoed in the response.
    pub request_id: u64,
    /// Duration of the motion (s).
    pub duration_s: f64,
    /// Rate of the joint-command stream (Hz); also the trajectory's sample rate. 0: the
    /// planner's default.
    pub stream_rate_hz: f64,
    /// Joints used in `from` and `to`.
    pub dof: u32,
    /// [`PlanMethod`] code.
    pub method: u8,
    /// [`PlanProfile`] code.
    pub profile: u8,
    /// [`PlanBase`] code (end-effector goals).
    pub base: u8,
    /// [`PlanGoal`] code.
    pub goal_kind: u8,
    /// 1: stream the trajectory on the joint-command topic; 0: only answer.
    pub stream: u8,
    /// Inertial axes of the end-effector goal: 2 (x, y) or 3.
    pub ee_dims: u8,
    pub reserved: [u8; 6],
    /// Start configuration (rad or m), model joint order.
    pub from: [f64; J],
    /// Joint goal (rad or m) when `goal_kind` is joints.
    pub to: [f64; J],
    /// End-effector goal in inertial axes (m), spacecraft at the inertial origin with body
    /// axes = inertial axes at the start.
    pub goal_ee_n_m: [f64; 3],
}

impl PlanRequest {
    pub const ZERO: PlanRequest = PlanRequest {
        request_id: 0,
        duration_s: 0.0,
        stream_rate_hz: 0.0,
        dof: 0,
        method: 0,
        profile: 0,
        base: 0,
        goal_kind: 0,
        stream: 0,
        ee_dims: 0,
        reserved: [0; 6],
        from: [0.0; J],
        to: [0.0; J],
        goal_ee_n_m: [0.0; 3],
    };
    pub fn from(&self) -> &[f64] {
        &self.from[..live(self.dof, J)]
    }
    pub fn to(&self) -> &[f64] {
        &self.to[..live(self.dof, J)]
    }
}

/// The answer to a [`PlanRequest`].
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::PlanResponse::v1")]
pub struct PlanResponse {
    /// The request's id.
    pub request_id: u64,
    /// Sequence of the first streamed [`JointCommand`] (0 when nothing is streamed).
    pub stream_first_sequence: u64,
    /// Period of the stream and of the trajectory's samples (ns).
    pub sample_period_ns: u64,
    /// Duration of the trajectory (s).
    pub duration_s: f64,
    /// `∫|Z2 q̇| dt` (rad) over the trajectory.
    pub rotational_disturbance_rad: f64,
    /// Largest `|Z2 q̇|` (rad/s).
    pub peak_omega_rad_s: f64,
    /// Largest feedforward wheel torque `|τ_w,b|` (N·m) and momentum `|h_w,b|` (N·m·s).
    pub peak_wheel_torque_nm: f64,
    pub peak_wheel_momentum_nms: f64,
    /// Joint-space length (rad or m).
    pub path_length_rad: f64,
    /// End-effector distance from the goal at the end (m); NaN without an end-effector goal.
    pub ee_error_m: f64,
    /// Samples of the trajectory (= streamed commands).
    pub sample_count: u32,
    /// Valid entries of `waypoints` and `waypoint_t_s`.
    pub waypoint_count: u32,
    pub dof: u32,
    /// [`PlanStatus`] code.
    pub status: u8,
    /// 1 if the trajectory is being streamed.
    pub streaming: u8,
    /// Horizontal segments of a zero-disturbance end-effector path (stops in between), else 1.
    pub segments: u8,
    pub reserved: u8,
    /// The last configuration (rad or m).
    pub final_q: [f64; J],
    /// Times (s) and configurations of the decimated trajectory.
    pub waypoint_t_s: [f64; PLAN_WAYPOINTS],
    pub waypoints: [[f64; J]; PLAN_WAYPOINTS],
    /// Why it failed, or a short summary (UTF-8, zero padded).
    pub note: [u8; PLAN_NOTE_BYTES],
}

impl PlanResponse {
    pub const ZERO: PlanResponse = PlanResponse {
        request_id: 0,
        stream_first_sequence: 0,
        sample_period_ns: 0,
        duration_s: 0.0,
        rotational_disturbance_rad: 0.0,
        peak_omega_rad_s: 0.0,
        peak_wheel_torque_nm: 0.0,
        peak_wheel_momentum_nms: 0.0,
        path_length_rad: 0.0,
        ee_error_m: f64::NAN,
        sample_count: 0,
        waypoint_count: 0,
        dof: 0,
        status: 0,
        streaming: 0,
        segments: 0,
        reserved: 0,
        final_q: [0.0; J],
        waypoint_t_s: [0.0; PLAN_WAYPOINTS],
        waypoints: [[0.0; J]; PLAN_WAYPOINTS],
        note: [0; PLAN_NOTE_BYTES],
    };
    pub fn final_q(&self) -> &[f64] {
        &self.final_q[..live(self.dof, J)]
    }
    /// The k-th waypoint's joints.
    pub fn waypoint(&self, k: usize) -> &[f64] {
        &self.waypoints[k.min(PLAN_WAYPOINTS - 1)][..live(self.dof, J)]
    }
    /// The decoded status, if the code is one.
    pub fn status(&self) -> Option<PlanStatus> {
        PlanStatus::from_code(self.status)
    }
    /// Sets the note (truncated at a character boundary).
    pub fn set_note(&mut self, text: &str) {
        self.note = [0; PLAN_NOTE_BYTES];
        let mut end = text.len().min(PLAN_NOTE_BYTES);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        self.note[..end].copy_from_slice(&text.as_bytes()[..end]);
    }
    /// The note up to the first zero; invalid UTF-8 is replaced.
    pub fn note(&self) -> String {
        let end = self
            .note
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(PLAN_NOTE_BYTES);
        String::from_utf8_lossy(&self.note[..end]).into_owned()
    }
}

#[cfg(test)]
mod plan_tests {
    use super::*;
    use core::mem::{align_of, size_of};

    #[test]
    fn plan_layouts_and_names_are_fixed_and_versioned() {
        // A change here is a wire-format change: bump the type name's version.
        assert_eq!(size_of::<PlanRequest>(), 40 + 8 * (2 * J + 3));
        assert_eq!(
            size_of::<PlanResponse>(),
            3 * 8 + 7 * 8 + 3 * 4 + 4 + 8 * J + 8 * PLAN_WAYPOINTS * (1 + J) + PLAN_NOTE_BYTES
        );
        assert_eq!(align_of::<PlanRequest>(), 8);
        assert_eq!(align_of::<PlanResponse>(), 8);
        // SAFETY: type_name only returns the literal from the derive.
        let names = unsafe { [PlanRequest::type_name(), PlanResponse::type_name()] };
        assert_eq!(names, ["edm::PlanRequest::v1", "edm::PlanResponse::v1"]);
    }

    #[test]
    fn plan_codes_round_trip_and_unknown_codes_are_refused() {
        for m in PlanMethod::ALL {
            assert_eq!(PlanMethod::from_code(m.code()), Some(*m));
        }
        for s in PlanStatus::ALL {
            assert_eq!(PlanStatus::from_code(s.code()), Some(*s));
        }
        assert_eq!(PlanProfile::from_code(3), None);
        assert_eq!(PlanBase::from_code(2), None);
        assert_eq!(PlanGoal::from_code(9), None);
        let mut r = PlanResponse::ZERO;
        r.set_note(&"ü".repeat(200));
        assert_eq!(r.note(), "ü".repeat(128));
        r.status = 77;
        assert_eq!(r.status(), None);
        let mut q = PlanRequest::ZERO;
        q.dof = 1_000;
        assert_eq!(q.from().len(), J);
    }
}
