//! Planning requests (request-response on `Topic::Plan`, served by `edm-planner`).

use iceoryx2::prelude::ZeroCopySend;

use super::{J, decode_text, encode_text, live};
use crate::codes::PlanStatus;

/// Joint configurations a [`PlanResponse`] carries: the trajectory decimated to at most this
/// many samples, evenly spaced in time, both ends included.
pub const PLAN_WAYPOINTS: usize = 64;

/// Bytes of the human-readable note of a [`PlanResponse`] (UTF-8, zero padded): room for a
/// refusal's whole reason (a 7-DOF refusal with where the straight motion stops runs to
/// ≈ 330 bytes; 256 cut it mid-sentence).
pub const PLAN_NOTE_BYTES: usize = 1024;

/// Bytes of the end-effector frame name of a [`PlanRequest`] (UTF-8, zero padded).
pub const PLAN_FRAME_BYTES: usize = 64;

/// [`PlanRequest::action`]: plan this request.
pub const PLAN_ACTION_PLAN: u8 = 0;
/// [`PlanRequest::action`]: cancel the plan being computed (answered `cancelled`), plan
/// nothing.
pub const PLAN_ACTION_CANCEL: u8 = 1;

/// A planning request: from a joint configuration to a joint or end-effector goal, over a
/// duration, with a velocity profile; optionally streamed as [`JointCommand`]s.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::PlanRequest::v2")]
pub struct PlanRequest {
    /// Chosen by the client, echoed in the response.
    pub request_id: u64,
    /// Duration of the motion (s); ignored when `duration_auto` is 1.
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
    /// Coordinates given in `goal_ee_n_m`: 2 (x, y) or 3 (x, y, z).
    pub ee_dims: u8,
    /// Inertial axes the end-effector goal constrains: 0: every axis of the arm (x, y for a
    /// planar arm, x, y, z otherwise); 2: x, y only; 3: x, y, z.
    pub ee_axes: u8,
    /// 1: the shortest duration within the model's joint rate limits (`duration_s` unused).
    pub duration_auto: u8,
    /// [`PLAN_ACTION_PLAN`] or [`PLAN_ACTION_CANCEL`].
    pub action: u8,
    pub reserved: [u8; 3],
    /// Start configuration (rad or m), model joint order.
    pub from: [f64; J],
    /// Joint goal (rad or m) when `goal_kind` is joints.
    pub to: [f64; J],
    /// End-effector goal in inertial axes (m), spacecraft at the inertial origin with body
    /// axes = inertial axes at the start.
    pub goal_ee_n_m: [f64; 3],
    /// End-effector frame name (UTF-8, zero padded); empty: the model's end effector.
    pub ee_frame: [u8; PLAN_FRAME_BYTES],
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
        ee_axes: 0,
        duration_auto: 0,
        action: PLAN_ACTION_PLAN,
        reserved: [0; 3],
        from: [0.0; J],
        to: [0.0; J],
        goal_ee_n_m: [0.0; 3],
        ee_frame: [0; PLAN_FRAME_BYTES],
    };
    pub fn from(&self) -> &[f64] {
        &self.from[..live(self.dof, J)]
    }
    pub fn to(&self) -> &[f64] {
        &self.to[..live(self.dof, J)]
    }
    /// Sets the end-effector frame name (truncated at a character boundary).
    pub fn set_ee_frame(&mut self, name: &str) {
        self.ee_frame = encode_text(name);
    }
    /// The end-effector frame name up to the first zero (empty: the model's end effector).
    pub fn ee_frame(&self) -> String {
        decode_text(&self.ee_frame)
    }
}

/// The answer to a [`PlanRequest`].
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::PlanResponse::v3")]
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
    /// End-effector distance from the goal at the end (m), over the constrained axes (all
    /// three for a joint goal); NaN when not planned.
    pub ee_error_m: f64,
    /// Joint-space distance (rad) the trajectory ends short of a joint goal (status
    /// `stopped_short`); 0 otherwise.
    pub residual_rad: f64,
    /// Largest `|q̇_j|` (rad/s or m/s) and `|q̈_j|` (rad/s² or m/s²) over joints and samples.
    pub peak_joint_speed: f64,
    pub peak_joint_acceleration: f64,
    /// Samples of the trajectory (= streamed commands).
    pub sample_count: u32,
    /// Valid entries of `waypoints` and `waypoint_t_s`.
    pub waypoint_count: u32,
    pub dof: u32,
    /// Joint limits (position, velocity, acceleration, per joint) the trajectory exceeds.
    pub limit_excess_count: u32,
    /// [`PlanStatus`] code.
    pub status: u8,
    /// 1 if the trajectory is being streamed.
    pub streaming: u8,
    /// Horizontal segments of a zero-disturbance end-effector path (stops in between), else 1.
    pub segments: u8,
    /// Inertial axes the end-effector goal constrained: 2 (x, y) or 3 (x, y, z); 0 for a
    /// joint goal.
    pub ee_axes: u8,
    /// 1 if the duration was sized by the joint rate limits (`auto`).
    pub duration_auto: u8,
    pub reserved: [u8; 3],
    /// The last configuration (rad or m).
    pub final_q: [f64; J],
    /// The end-effector goal (m, inertial): the given one, or the joint goal's end-effector
    /// position with the spacecraft held at the start.
    pub goal_ee_n_m: [f64; 3],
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
        residual_rad: 0.0,
        peak_joint_speed: 0.0,
        peak_joint_acceleration: 0.0,
        sample_count: 0,
        waypoint_count: 0,
        dof: 0,
        limit_excess_count: 0,
        status: 0,
        streaming: 0,
        segments: 0,
        ee_axes: 0,
        duration_auto: 0,
        reserved: [0; 3],
        final_q: [0.0; J],
        goal_ee_n_m: [0.0; 3],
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
        self.note = encode_text(text);
    }
    /// The note up to the first zero; invalid UTF-8 is replaced.
    pub fn note(&self) -> String {
        decode_text(&self.note)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codes::{PlanBase, PlanGoal, PlanMethod, PlanProfile};
    use core::mem::{align_of, size_of};

    #[test]
    fn plan_layouts_and_names_are_fixed_and_versioned() {
        // A change here is a wire-format change: bump the type name's version.
        assert_eq!(
            size_of::<PlanRequest>(),
            40 + 8 * (2 * J + 3) + PLAN_FRAME_BYTES
        );
        assert_eq!(
            size_of::<PlanResponse>(),
            3 * 8
                + 10 * 8
                + 4 * 4
                + 8
                + 8 * J
                + 3 * 8
                + 8 * PLAN_WAYPOINTS * (1 + J)
                + PLAN_NOTE_BYTES
        );
        assert_eq!(align_of::<PlanRequest>(), 8);
        assert_eq!(align_of::<PlanResponse>(), 8);
        // SAFETY: type_name only returns the literal from the derive.
        let names = unsafe { [PlanRequest::type_name(), PlanResponse::type_name()] };
        assert_eq!(names, ["edm::PlanRequest::v2", "edm::PlanResponse::v3"]);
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
        // Two bytes per character: truncated at a character boundary, to the note's size.
        r.set_note(&"ü".repeat(PLAN_NOTE_BYTES));
        assert_eq!(r.note(), "ü".repeat(PLAN_NOTE_BYTES / 2));
        r.status = 77;
        assert_eq!(r.status(), None);
        let mut q = PlanRequest::ZERO;
        q.dof = 1_000;
        assert_eq!(q.from().len(), J);
    }
}
