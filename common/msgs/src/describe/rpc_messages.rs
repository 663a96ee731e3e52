//! Descriptions of the request-response payloads (model info, planning).

use super::MessageDesc;
use crate::field;
use crate::{ModelInfoRequest, ModelInfoResponse, PlanRequest, PlanResponse};

/// `ModelInfoRequest`.
pub fn model_info_request() -> MessageDesc {
    type T = ModelInfoRequest;
    MessageDesc::of::<T>(
        "ModelInfoRequest",
        "A request for the model the disturbance service computes with.",
        vec![field!(T, reserved).reserved()],
    )
}

/// `ModelInfoResponse`.
pub fn model_info_response() -> MessageDesc {
    type T = ModelInfoResponse;
    MessageDesc::of::<T>(
        "ModelInfoResponse",
        "The model the service computes with: joints in q order and the limits it enforces.",
        vec![
            field!(T, period_ns)
                .unit("ns")
                .means("configured loop period; 0 in on-command mode"),
            field!(T, pid).means("process id of the service"),
            field!(T, dof).means("joints of the model: valid entries of the joint arrays"),
            field!(T, wheel_count).means("wheels of the service's cluster"),
            field!(T, reserved).reserved(),
            field!(T, model_name).utf8().means("model name"),
            field!(T, joint_names)
                .utf8()
                .count("dof")
                .means("joint names in q order, one zero-padded UTF-8 string per joint"),
            field!(T, position_min)
                .unit("rad | m")
                .count("dof")
                .means("enforced lower position limit; -infinity where unlimited"),
            field!(T, position_max)
                .unit("rad | m")
                .count("dof")
                .means("enforced upper position limit; +infinity where unlimited"),
            field!(T, velocity_max)
                .unit("rad/s | m/s")
                .count("dof")
                .means("enforced rate limit (absolute value); +infinity where unlimited"),
            field!(T, acceleration_max)
                .unit("rad/s^2 | m/s^2")
                .count("dof")
                .means("enforced acceleration limit (absolute value); +infinity where unlimited"),
            field!(T, wheel_cluster).utf8().means(
                "the wheel cluster the service commands: its file's stem (e.g. pyramid4) or \
                 inline; a simulator takes its wheels from here",
            ),
            field!(T, wheel_names)
                .utf8()
                .count("wheel_count")
                .means("wheel names in wheel-command order"),
            field!(T, wheel_axis_b)
                .frame("body")
                .count("wheel_count")
                .means("unit spin axis of each wheel"),
            field!(T, wheel_rotor_inertia_kg_m2)
                .unit("kg*m^2")
                .count("wheel_count")
                .means("rotor inertia about the spin axis"),
            field!(T, wheel_torque_max_nm)
                .unit("N*m")
                .count("wheel_count")
                .means("largest motor torque magnitude"),
            field!(T, wheel_torque_min_nm)
                .unit("N*m")
                .count("wheel_count")
                .means("commands below this magnitude are not executed; 0: none"),
            field!(T, wheel_power_max_w)
                .unit("W")
                .count("wheel_count")
                .means("largest mechanical power u*Omega the motor delivers"),
            field!(T, wheel_speed_max_rad_s)
                .unit("rad/s")
                .count("wheel_count")
                .means("largest rotor speed magnitude relative to the spacecraft"),
        ],
    )
}

/// `PlanRequest`.
pub fn plan_request() -> MessageDesc {
    type T = PlanRequest;
    MessageDesc::of::<T>(
        "PlanRequest",
        "A planning request: from a joint configuration to a joint or end-effector goal, over \
         a duration, with a velocity profile; optionally streamed as JointCommands.",
        vec![
            field!(T, request_id).means("chosen by the client, echoed in the response"),
            field!(T, duration_s)
                .unit("s")
                .means("duration of the motion; unused when duration_auto is 1"),
            field!(T, stream_rate_hz).unit("Hz").means(
                "rate of the joint-command stream and the trajectory's sample rate; 0: the \
                 planner's default",
            ),
            field!(T, dof).means("joints used in from and to"),
            field!(T, method)
                .codes("PlanMethod")
                .means("how the path is found"),
            field!(T, profile)
                .codes("PlanProfile")
                .means("velocity profile along the path"),
            field!(T, base)
                .codes("PlanBase")
                .means("what the spacecraft does during an end-effector goal"),
            field!(T, goal_kind)
                .codes("PlanGoal")
                .means("which goal is given: to (joints) or goal_ee_n_m"),
            field!(T, stream).means("1: stream the trajectory on joint_command; 0: only answer"),
            field!(T, ee_dims).means("coordinates given in goal_ee_n_m: 2 (x, y) or 3 (x, y, z)"),
            field!(T, ee_axes).means(
                "inertial axes the end-effector goal constrains: 0 every axis of the arm (x, y \
                 planar, x, y, z spatial), 2 x and y only, 3 x, y, z",
            ),
            field!(T, duration_auto).means(
                "1: the shortest duration within the model's joint rate limits (duration_s \
                 unused)",
            ),
            field!(T, action)
                .means("0: plan this request; 1: cancel the plan being computed, plan nothing"),
            field!(T, reserved).reserved(),
            field!(T, from)
                .unit("rad | m")
                .count("dof")
                .means("start configuration, model joint order"),
            field!(T, to)
                .unit("rad | m")
                .count("dof")
                .means("joint goal when goal_kind is joints"),
            field!(T, goal_ee_n_m).unit("m").frame("inertial").means(
                "end-effector goal, spacecraft at the inertial origin with body axes = \
                 inertial axes at the start",
            ),
            field!(T, ee_frame)
                .utf8()
                .means("end-effector frame name; empty: the model's end effector"),
        ],
    )
}

/// `PlanResponse`.
pub fn plan_response() -> MessageDesc {
    type T = PlanResponse;
    MessageDesc::of::<T>(
        "PlanResponse",
        "The answer to a PlanRequest: status, metrics and the decimated trajectory.",
        vec![
            field!(T, request_id).means("the request's id"),
            field!(T, stream_first_sequence)
                .means("sequence of the first streamed JointCommand; 0 when nothing is streamed"),
            field!(T, sample_period_ns)
                .unit("ns")
                .means("period of the stream and of the trajectory's samples"),
            field!(T, duration_s).unit("s").means("duration of the trajectory"),
            field!(T, rotational_disturbance_rad)
                .unit("rad")
                .means("integral of |Z2 qd| dt over the trajectory"),
            field!(T, peak_omega_rad_s)
                .unit("rad/s")
                .means("largest |Z2 qd|"),
            field!(T, peak_wheel_torque_nm)
                .unit("N*m")
                .means("largest feedforward wheel torque |tau_w|"),
            field!(T, peak_wheel_momentum_nms)
                .unit("N*m*s")
                .means("largest feedforward wheel momentum |h_w|"),
            field!(T, path_length_rad)
                .unit("rad | m")
                .means("joint-space length of the path"),
            field!(T, ee_error_m)
                .unit("m")
                .means("end-effector distance from the goal at the end over the constrained axes (all three for a joint goal); NaN when not planned"),
            field!(T, residual_rad)
                .unit("rad | m")
                .means("joint-space distance the trajectory ends short of a joint goal (status stopped_short); 0 otherwise"),
            field!(T, peak_joint_speed)
                .unit("rad/s | m/s")
                .means("largest |qd_j| over joints and samples"),
            field!(T, peak_joint_acceleration)
                .unit("rad/s^2 | m/s^2")
                .means("largest |qdd_j| over joints and samples"),
            field!(T, sample_count).means("samples of the trajectory (= streamed commands)"),
            field!(T, waypoint_count).means("valid entries of waypoints and waypoint_t_s"),
            field!(T, dof).means("joints used in final_q and each waypoint"),
            field!(T, limit_excess_count)
                .means("joint limits (position, velocity, acceleration per joint) the trajectory exceeds"),
            field!(T, status).codes("PlanStatus").means("the outcome"),
            field!(T, streaming).means("1 if the trajectory is being streamed"),
            field!(T, segments).means(
                "horizontal segments of a zero-disturbance end-effector path (stops in \
                 between), else 1",
            ),
            field!(T, ee_axes)
                .means("inertial axes the end-effector goal constrained: 2 (x, y), 3 (x, y, z), 0 for a joint goal"),
            field!(T, duration_auto).means("1 if the duration was sized by the joint rate limits"),
            field!(T, reserved).reserved(),
            field!(T, final_q)
                .unit("rad | m")
                .count("dof")
                .means("the last configuration"),
            field!(T, goal_ee_n_m).unit("m").frame("inertial").means(
                "the end-effector goal: the given one, or the joint goal's end-effector position with the spacecraft held at the start",
            ),
            field!(T, waypoint_t_s)
                .unit("s")
                .count("waypoint_count")
                .means("times of the decimated trajectory (evenly spaced, both ends included)"),
            field!(T, waypoints)
                .unit("rad | m")
                .count("waypoint_count")
                .means("waypoints[k][joint]: configurations of the decimated trajectory; first dof entries valid"),
            field!(T, note)
                .utf8()
                .means("why it failed, or a short summary"),
        ],
    )
}
