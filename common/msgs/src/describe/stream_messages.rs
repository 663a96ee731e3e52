//! Descriptions of the publish-subscribe payloads (units, frames, meanings: written once).

use super::MessageDesc;
use crate::field;
use crate::{
    DisturbanceReport, Event, Health, JointCommand, SaturationWarning, SimState, WheelCommand,
    WheelTelemetry,
};

const NS: &str = "ns";
const STAMP: &str = "CLOCK_MONOTONIC time (ns since boot of the host)";

fn joint_command() -> MessageDesc {
    type T = JointCommand;
    MessageDesc::of::<T>(
        "JointCommand",
        "A joint command: where the arm is commanded to be, how fast and how it accelerates.",
        vec![
            field!(T, sequence).means(
                "strictly increasing per commander; a repeat or a smaller value is rejected",
            ),
            field!(T, stamp_ns)
                .unit(NS)
                .means("the time at which q, qd, qdd hold, CLOCK_MONOTONIC: a real-time commander stamps the sample's time, not its wake-up time after it (the simulator moves each command from its stamp to its present before checking continuity)"),
            field!(T, dof).means("joints used in q, qd, qdd (must equal the model's)"),
            field!(T, reserved).reserved(),
            field!(T, q)
                .unit("rad | m")
                .count("dof")
                .means("joint positions, model joint order (revolute rad, prismatic m)"),
            field!(T, qd)
                .unit("rad/s | m/s")
                .count("dof")
                .means("joint rates"),
            field!(T, qdd)
                .unit("rad/s^2 | m/s^2")
                .count("dof")
                .means("joint accelerations"),
        ],
    )
}

fn disturbance_report() -> MessageDesc {
    type T = DisturbanceReport;
    MessageDesc::of::<T>(
        "DisturbanceReport",
        "What the disturbance service computed for one accepted command.",
        vec![
            field!(T, command_sequence).means("sequence of the command this was computed from"),
            field!(T, command_stamp_ns)
                .unit(NS)
                .means("stamp_ns of that command"),
            field!(T, compute_stamp_ns)
                .unit(NS)
                .means("when the computation finished, CLOCK_MONOTONIC"),
            field!(T, compute_time_ns)
                .unit(NS)
                .means("kernel time for this report"),
            field!(T, dof).means("joints used in the joint-indexed arrays"),
            field!(T, rank).means("rank of Z2 (0..=3)"),
            field!(T, nullity).means("dimension of Ker(Z2): valid rows of null_basis"),
            field!(T, output_mode)
                .codes("OutputMode")
                .means("what the outputs are based on"),
            field!(T, reserved).reserved(),
            field!(T, z2).unit("rad/rad | rad/m").frame("body").means(
                "Z2 row-major, z2[axis][joint]: spacecraft rotation per unit joint motion; \
                 the first dof entries of each row are valid",
            ),
            field!(T, singular_values)
                .unit("rad/rad")
                .means("singular values of Z2, descending; min(dof, 3) valid, the rest zero"),
            field!(T, sigma_max)
                .unit("rad/rad")
                .means("the largest singular value: the hot-spot index"),
            field!(T, null_basis).count("nullity").means(
                "null_basis[k][joint]: k-th orthonormal basis vector of Ker(Z2), k < nullity; \
                 first dof entries valid",
            ),
            field!(T, omega_b_rad_s)
                .unit("rad/s")
                .frame("body")
                .means("spacecraft angular velocity the motion causes, Z2 qd"),
            field!(T, wheel_momentum_b_nms)
                .unit("N*m*s")
                .frame("body")
                .means("wheel momentum that cancels it, h_w = S Z2 qd"),
            field!(T, wheel_torque_b_nm)
                .unit("N*m")
                .frame("body")
                .means("torque on the rotors, d/dt h_w"),
        ],
    )
}

fn wheel_command() -> MessageDesc {
    type T = WheelCommand;
    MessageDesc::of::<T>(
        "WheelCommand",
        "The feedforward reaction-wheel command, before and after the wheel limits.",
        vec![
            field!(T, command_sequence).means("sequence of the command it was computed from"),
            field!(T, command_stamp_ns)
                .unit(NS)
                .means("stamp_ns of that command"),
            field!(T, compute_stamp_ns)
                .unit(NS)
                .means("when it was computed, CLOCK_MONOTONIC"),
            field!(T, cycle).means(
                "the service cycle that computed it, from 1; one wheel command per cycle, so a \
                 gap is a missed wheel command",
            ),
            field!(T, telemetry_stamp_ns).unit(NS).means(
                "stamp_ns of the wheel telemetry this cycle took over before commanding the \
                 wheels; 0 when no new telemetry had arrived (what a replay offers the cycle)",
            ),
            field!(T, wheel_count).means("wheels used in the wheel-indexed arrays"),
            field!(T, output_mode)
                .codes("OutputMode")
                .means("feedforward, or safe_zero when commands are stale"),
            field!(T, reserved).reserved(),
            field!(T, torque_b_nm)
                .unit("N*m")
                .frame("body")
                .means("body torque the rotors should receive; zero in safe mode"),
            field!(T, commanded_nm)
                .unit("N*m")
                .count("wheel_count")
                .means("per wheel, G+ torque_b_nm before the limits"),
            field!(T, applied_nm)
                .unit("N*m")
                .count("wheel_count")
                .means("per wheel, after the limits: what to apply"),
            field!(T, limit_flags)
                .count("wheel_count")
                .codes("LimitFlags")
                .means("per wheel, bit set of the limits that acted"),
            field!(T, momentum_nms)
                .unit("N*m*s")
                .count("wheel_count")
                .means("estimated rotor momentum"),
            field!(T, speed_rad_s)
                .unit("rad/s")
                .count("wheel_count")
                .means("estimated rotor speed relative to the spacecraft"),
        ],
    )
}

fn saturation_warning() -> MessageDesc {
    type T = SaturationWarning;
    MessageDesc::of::<T>(
        "SaturationWarning",
        "A wheel is approaching, or at, a limit (or the warning cleared: severity info).",
        vec![
            field!(T, stamp_ns).unit(NS).means(STAMP),
            field!(T, margin)
                .means("what is left of the limit, as a fraction (negative beyond it)"),
            field!(T, time_to_saturation_s).unit("s").means(
                "predicted time to the momentum/speed limit at the present torque; \
                 +infinity if not approaching",
            ),
            field!(T, severity)
                .codes("Severity")
                .means("caution, warning or saturated; info: cleared"),
            field!(T, kind).codes("LimitKind").means("which limit"),
            field!(T, wheel).means("wheel index"),
            field!(T, reserved).reserved(),
        ],
    )
}

fn event() -> MessageDesc {
    type T = Event;
    MessageDesc::of::<T>(
        "Event",
        "A severity-tagged event: rejected or stale commands, dead peers, cycle slips, ...",
        vec![
            field!(T, stamp_ns).unit(NS).means(STAMP),
            field!(T, sequence).means("the command sequence concerned, 0 if none"),
            field!(T, value).means(
                "a number that goes with the code: for rate-limited events the occurrences \
                 it stands for; commands_stale: seconds since the last accepted command",
            ),
            field!(T, code).codes("EventCode").means("what happened"),
            field!(T, severity).codes("Severity").means("how serious"),
            field!(T, detail)
                .means("a sub-code, e.g. the CommandRejection code of command_rejected"),
            field!(T, source)
                .codes("Source")
                .means("which kind of process published it"),
            field!(T, reserved).reserved(),
        ],
    )
}

fn health() -> MessageDesc {
    type T = Health;
    MessageDesc::of::<T>(
        "Health",
        "Health telemetry of the disturbance service: the reliable counters (events are \
         rate-limited).",
        vec![
            field!(T, stamp_ns).unit(NS).means(STAMP),
            field!(T, cycles).means("cycles run since start"),
            field!(T, period_ns)
                .unit(NS)
                .means("configured period; 0 in on-command mode"),
            field!(T, last_exec_ns)
                .unit(NS)
                .means("execution time of the last cycle"),
            field!(T, max_exec_ns)
                .unit(NS)
                .means("largest execution time since start"),
            field!(T, cycle_slips)
                .means("missed periods (timer expirations beyond one per wake-up)"),
            field!(T, commands_accepted).means("commands accepted since start"),
            field!(T, rejected_by_reason)
                .codes("CommandRejection")
                .means("rejected commands, indexed by CommandRejection code"),
            field!(T, stale_cycles)
                .means("cycles that found no fresh command within the stale timeout"),
            field!(T, stale_events).means("times commands went stale (transitions)"),
            field!(T, commands_failed).means(
                "accepted commands whose computation failed (non-finite result, e.g. rates \
                 that overflow the kernel); the service kept the safe output for them",
            ),
            field!(T, peers_seen).means("distinct commanders (publishers) seen since start"),
            field!(T, peers_connected).means("commanders connected now"),
            field!(T, pid).means("process id of the service"),
            field!(T, output_mode)
                .codes("OutputMode")
                .means("mode of the last output"),
            field!(T, reserved).reserved(),
        ],
    )
}

fn sim_state() -> MessageDesc {
    type T = SimState;
    MessageDesc::of::<T>(
        "SimState",
        "The simulated system's state (simulator).",
        vec![
            field!(T, stamp_ns).unit(NS).means(STAMP),
            field!(T, step).means("simulation steps since start"),
            field!(T, commands_accepted).means(
                "joint commands accepted so far; 0: none yet (command_sequence means nothing)",
            ),
            field!(T, command_sequence).means(
                "sequence of the last accepted joint command; in lockstep the command this \
                 state results from",
            ),
            field!(T, sim_time_s).unit("s").means("simulated time"),
            field!(T, lag_ns).unit(NS).means(
                "how far behind the wall clock the simulation runs (real-time mode); 0 in lockstep",
            ),
            field!(T, attitude_wxyz)
                .means("spacecraft attitude, body to inertial, unit quaternion (w, x, y, z)"),
            field!(T, position_n_m)
                .unit("m")
                .frame("inertial")
                .means("spacecraft frame origin"),
            field!(T, velocity_b_m_s)
                .unit("m/s")
                .frame("body")
                .means("spacecraft velocity"),
            field!(T, omega_b_rad_s)
                .unit("rad/s")
                .frame("body")
                .means("spacecraft angular velocity"),
            field!(T, dof).means("joints used in q and qd"),
            field!(T, wheel_count).means("wheels used in the wheel arrays"),
            field!(T, q)
                .unit("rad | m")
                .count("dof")
                .means("joint positions, model joint order"),
            field!(T, qd)
                .unit("rad/s | m/s")
                .count("dof")
                .means("joint rates"),
            field!(T, wheel_speed_rad_s)
                .unit("rad/s")
                .count("wheel_count")
                .means("rotor speed relative to the spacecraft"),
            field!(T, wheel_momentum_nms)
                .unit("N*m*s")
                .count("wheel_count")
                .means("rotor momentum"),
            field!(T, fuel_rotational_kg)
                .unit("kg")
                .means("propellant used for attitude"),
            field!(T, fuel_translational_kg)
                .unit("kg")
                .means("propellant used for position"),
            field!(T, linear_momentum_n)
                .unit("kg*m/s")
                .frame("inertial")
                .means("total linear momentum"),
            field!(T, angular_momentum_n)
                .unit("N*m*s")
                .frame("inertial")
                .means("total angular momentum about the inertial origin"),
            field!(T, kinetic_energy_j)
                .unit("J")
                .means("total kinetic energy"),
        ],
    )
}

fn wheel_telemetry() -> MessageDesc {
    type T = WheelTelemetry;
    MessageDesc::of::<T>(
        "WheelTelemetry",
        "Measured wheel state, from the simulator or the hardware, for the service.",
        vec![
            field!(T, stamp_ns).unit(NS).means(STAMP),
            field!(T, wheel_count).means("wheels used in the arrays"),
            field!(T, reserved).reserved(),
            field!(T, speed_rad_s)
                .unit("rad/s")
                .count("wheel_count")
                .means("rotor speed relative to the spacecraft"),
            field!(T, momentum_nms)
                .unit("N*m*s")
                .count("wheel_count")
                .means("rotor momentum"),
        ],
    )
}

/// The payloads of the publish-subscribe streams, in topic-table order.
pub fn stream_messages() -> Vec<MessageDesc> {
    vec![
        joint_command(),
        disturbance_report(),
        wheel_command(),
        saturation_warning(),
        event(),
        health(),
        sim_state(),
        wheel_telemetry(),
    ]
}
