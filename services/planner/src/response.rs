//! Writing a plan, or why there is none, into a [`PlanResponse`].

use edm_msgs::{MAX_JOINTS, PLAN_WAYPOINTS, PlanResponse, PlanStatus};
use edm_plan::{Plan, PlanStatus as Outcome};

use crate::planning::PlanFailure;

/// The response to a planned request. `stream_first_sequence` is the sequence of the first
/// streamed command (0 if not streamed).
pub fn planned(request_id: u64, plan: &Plan, stream_first_sequence: u64) -> PlanResponse {
    let mut r = PlanResponse::ZERO;
    let traj = &plan.trajectory;
    let m = &plan.metrics;
    r.request_id = request_id;
    match plan.status {
        Outcome::Reached => r.status = PlanStatus::Planned.code(),
        Outcome::StoppedShort { residual_rad } => {
            r.status = PlanStatus::StoppedShort.code();
            r.residual_rad = residual_rad;
        }
    }
    r.ee_axes = plan.settings.ee_axes.len() as u8;
    r.duration_auto = u8::from(plan.settings.duration_auto);
    r.goal_ee_n_m = [plan.goal_ee_n.x, plan.goal_ee_n.y, plan.goal_ee_n.z];
    r.peak_joint_speed = m.peak_joint_speed;
    r.peak_joint_acceleration = m.peak_joint_acceleration;
    r.limit_excess_count = u32::try_from(m.limit_excesses.len()).unwrap_or(u32::MAX);
    r.streaming = u8::from(stream_first_sequence > 0);
    r.stream_first_sequence = stream_first_sequence;
    let period = if traj.len() > 1 {
        traj.t[1] - traj.t[0]
    } else {
        0.0
    };
    r.sample_period_ns = (period * 1e9).round() as u64;
    r.duration_s = traj.duration();
    r.rotational_disturbance_rad = m.rotational_disturbance_rad;
    r.peak_omega_rad_s = m.peak_omega_rad_s;
    r.peak_wheel_torque_nm = m.peak_wheel_torque_nm;
    r.peak_wheel_momentum_nms = m.peak_wheel_momentum_nms;
    r.path_length_rad = m.path_length_rad;
    r.ee_error_m = m.ee_error_m.unwrap_or(f64::NAN);
    r.sample_count = u32::try_from(traj.len()).unwrap_or(u32::MAX);
    r.segments = u8::try_from(plan.segments).unwrap_or(u8::MAX);
    let n = traj.joint_names.len().min(MAX_JOINTS);
    r.dof = n as u32;
    if let Some(last) = traj.q.last() {
        r.final_q[..n].copy_from_slice(&last[..n]);
    }
    // Evenly spaced sample indices, both ends included.
    let count = traj.len().min(PLAN_WAYPOINTS);
    r.waypoint_count = count as u32;
    for k in 0..count {
        let i = if count > 1 {
            (k * (traj.len() - 1) + (count - 1) / 2) / (count - 1)
        } else {
            0
        };
        r.waypoint_t_s[k] = traj.t[i];
        r.waypoints[k][..n].copy_from_slice(&traj.q[i][..n]);
    }
    r.set_note(&plan.summary);
    r
}

/// The response to a request that was not planned.
pub fn failed(request_id: u64, failure: &PlanFailure) -> PlanResponse {
    let mut r = PlanResponse::ZERO;
    r.request_id = request_id;
    r.status = failure.status().code();
    // The failure and its causes: a note carries no error chain of its own.
    r.set_note(&edm_process::error_chain(failure));
    r
}

/// The answer to a request that arrived while another plan was being computed.
pub fn busy(request_id: u64, computing: u64) -> PlanResponse {
    let mut r = PlanResponse::ZERO;
    r.request_id = request_id;
    r.status = PlanStatus::Busy.code();
    r.set_note(&format!(
        "busy: the planner is computing request {computing}; ask again when it is answered, \
         or cancel it"
    ));
    r
}

/// The answer to a request whose plan was cancelled (`why`: by whom).
pub fn cancelled(request_id: u64, why: &str) -> PlanResponse {
    let mut r = PlanResponse::ZERO;
    r.request_id = request_id;
    r.status = PlanStatus::Cancelled.code();
    r.set_note(&format!("cancelled {why}"));
    r
}
