/* edm_msgs.h: the pipeline's payloads for C and C++ processes (iceoryx2 0.10 C/C++ bindings).
 * Generated from docs/interface.json by the code; do not edit. Regenerate: cargo run -p edm-cli -- interface --write .
 * Rules, QoS and service names: docs/INTERFACE.md. */
#ifndef EDM_MSGS_H
#define EDM_MSGS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#define EDM_STATIC_ASSERT(c, m) static_assert(c, m)
#define EDM_ALIGNOF(t) alignof(t)
extern "C" {
#else
#define EDM_STATIC_ASSERT(c, m) _Static_assert(c, m)
#define EDM_ALIGNOF(t) _Alignof(t)
#endif

#define EDM_INTERFACE_FORMAT_VERSION 1

#define EDM_MAX_JOINTS 32 /* joint capacity of every message */
#define EDM_MAX_WHEELS 8 /* wheel capacity of every message */
#define EDM_NAME_BYTES 64 /* bytes of a fixed-size name (UTF-8, zero padded) */
#define EDM_PLAN_WAYPOINTS 64 /* waypoints a PlanResponse carries */
#define EDM_PLAN_NOTE_BYTES 1024 /* bytes of a PlanResponse note (UTF-8, zero padded) */
#define EDM_REJECTION_REASONS 8 /* CommandRejection codes in use (Health.rejected_by_reason has room for 8) */

/* iceoryx2 settings (docs/INTERFACE.md section 1). */
#define EDM_IOX2_PREFIX "edm_"
#define EDM_IOX2_ROOT_PATH "/tmp/edm-iceoryx2/"
#define EDM_DEFAULT_NAMESPACE "default"

/* Topics: service name "edm/<namespace>/<topic>"; QoS every end uses. */
#define EDM_TOPIC_JOINT_COMMAND "joint_command"
#define EDM_TOPIC_JOINT_COMMAND_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_JOINT_COMMAND_SUBSCRIBER_BUFFER_SIZE 32
#define EDM_TOPIC_JOINT_COMMAND_HISTORY_SIZE 1
#define EDM_TOPIC_JOINT_COMMAND_MAX_PUBLISHERS 4
#define EDM_TOPIC_JOINT_COMMAND_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_JOINT_COMMAND_MAX_NODES 32
#define EDM_TOPIC_JOINT_COMMAND_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_DISTURBANCE_REPORT "disturbance_report"
#define EDM_TOPIC_DISTURBANCE_REPORT_SUBSCRIBER_MAX_BUFFER_SIZE 64
#define EDM_TOPIC_DISTURBANCE_REPORT_SUBSCRIBER_BUFFER_SIZE 4
#define EDM_TOPIC_DISTURBANCE_REPORT_HISTORY_SIZE 1
#define EDM_TOPIC_DISTURBANCE_REPORT_MAX_PUBLISHERS 4
#define EDM_TOPIC_DISTURBANCE_REPORT_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_DISTURBANCE_REPORT_MAX_NODES 32
#define EDM_TOPIC_DISTURBANCE_REPORT_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_WHEEL_COMMAND "wheel_command"
#define EDM_TOPIC_WHEEL_COMMAND_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_WHEEL_COMMAND_SUBSCRIBER_BUFFER_SIZE 4
#define EDM_TOPIC_WHEEL_COMMAND_HISTORY_SIZE 1
#define EDM_TOPIC_WHEEL_COMMAND_MAX_PUBLISHERS 4
#define EDM_TOPIC_WHEEL_COMMAND_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_WHEEL_COMMAND_MAX_NODES 32
#define EDM_TOPIC_WHEEL_COMMAND_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_SATURATION_WARNING "saturation_warning"
#define EDM_TOPIC_SATURATION_WARNING_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_SATURATION_WARNING_SUBSCRIBER_BUFFER_SIZE 64
#define EDM_TOPIC_SATURATION_WARNING_HISTORY_SIZE 8
#define EDM_TOPIC_SATURATION_WARNING_MAX_PUBLISHERS 4
#define EDM_TOPIC_SATURATION_WARNING_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_SATURATION_WARNING_MAX_NODES 32
#define EDM_TOPIC_SATURATION_WARNING_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_EVENT "event"
#define EDM_TOPIC_EVENT_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_EVENT_SUBSCRIBER_BUFFER_SIZE 64
#define EDM_TOPIC_EVENT_HISTORY_SIZE 16
#define EDM_TOPIC_EVENT_MAX_PUBLISHERS 4
#define EDM_TOPIC_EVENT_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_EVENT_MAX_NODES 32
#define EDM_TOPIC_EVENT_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_HEALTH "health"
#define EDM_TOPIC_HEALTH_SUBSCRIBER_MAX_BUFFER_SIZE 2
#define EDM_TOPIC_HEALTH_SUBSCRIBER_BUFFER_SIZE 2
#define EDM_TOPIC_HEALTH_HISTORY_SIZE 1
#define EDM_TOPIC_HEALTH_MAX_PUBLISHERS 4
#define EDM_TOPIC_HEALTH_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_HEALTH_MAX_NODES 32
#define EDM_TOPIC_HEALTH_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_SIM_STATE "sim_state"
#define EDM_TOPIC_SIM_STATE_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_SIM_STATE_SUBSCRIBER_BUFFER_SIZE 4
#define EDM_TOPIC_SIM_STATE_HISTORY_SIZE 1
#define EDM_TOPIC_SIM_STATE_MAX_PUBLISHERS 4
#define EDM_TOPIC_SIM_STATE_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_SIM_STATE_MAX_NODES 32
#define EDM_TOPIC_SIM_STATE_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_TOPIC_WHEEL_TELEMETRY "wheel_telemetry"
#define EDM_TOPIC_WHEEL_TELEMETRY_SUBSCRIBER_MAX_BUFFER_SIZE 256
#define EDM_TOPIC_WHEEL_TELEMETRY_SUBSCRIBER_BUFFER_SIZE 4
#define EDM_TOPIC_WHEEL_TELEMETRY_HISTORY_SIZE 1
#define EDM_TOPIC_WHEEL_TELEMETRY_MAX_PUBLISHERS 4
#define EDM_TOPIC_WHEEL_TELEMETRY_MAX_SUBSCRIBERS 16
#define EDM_TOPIC_WHEEL_TELEMETRY_MAX_NODES 32
#define EDM_TOPIC_WHEEL_TELEMETRY_SUBSCRIBER_MAX_BORROWED_SAMPLES 2
#define EDM_STREAM_EVENT_SAMPLE 0 /* a publisher sent a new sample: every publisher notifies it after each send */
#define EDM_STREAM_EVENT_PUBLISHER_CREATED 1 /* a notifier (publisher) was created; iceoryx2 sends it itself */
#define EDM_STREAM_EVENT_PUBLISHER_DROPPED 2 /* a notifier (publisher) was dropped; iceoryx2 sends it itself */
#define EDM_STREAM_EVENT_PUBLISHER_DEAD 3 /* a notifier's process was found dead and cleaned up */

/* Request-response services. */
#define EDM_RPC_MODEL_INFO "model_info"
#define EDM_RPC_PLAN "plan"
/* Request user header: the id of the client's listener (iceoryx2 Listener::id().value()): the server wakes only that listener when it answered */
#define EDM_RPC_REQUEST_HEADER_TYPE_NAME "u128"
#define EDM_RPC_REQUEST_HEADER_SIZE 16
#define EDM_RPC_REQUEST_HEADER_ALIGN 16
#define EDM_RPC_SERVER_LISTENER_NAME "edm-rpc-server"
#define EDM_RPC_CLIENT_LISTENER_NAME "edm-rpc-client"

/* Severity (u8): how serious a warning or event is. */
enum edm_severity {
    EDM_SEVERITY_INFO = 0,
    EDM_SEVERITY_CAUTION = 1,
    EDM_SEVERITY_WARNING = 2,
    EDM_SEVERITY_SATURATED = 3,
    EDM_SEVERITY_FATAL = 4,
};
#define EDM_SEVERITY_COUNT 5

/* LimitKind (u8): which reaction-wheel limit a warning concerns. */
enum edm_limit_kind {
    EDM_LIMIT_KIND_TORQUE = 0,
    EDM_LIMIT_KIND_MOMENTUM = 1,
    EDM_LIMIT_KIND_SPEED = 2,
    EDM_LIMIT_KIND_POWER = 3,
    EDM_LIMIT_KIND_MINIMUM_TORQUE = 4,
};
#define EDM_LIMIT_KIND_COUNT 5

/* CommandRejection (u8): why a joint command was rejected; also the index into Health.rejected_by_reason. */
enum edm_command_rejection {
    EDM_COMMAND_REJECTION_NON_FINITE = 0,
    EDM_COMMAND_REJECTION_WRONG_DOF = 1,
    EDM_COMMAND_REJECTION_POSITION_LIMIT = 2,
    EDM_COMMAND_REJECTION_VELOCITY_LIMIT = 3,
    EDM_COMMAND_REJECTION_ACCELERATION_LIMIT = 4,
    EDM_COMMAND_REJECTION_DUPLICATE_SEQUENCE = 5,
    EDM_COMMAND_REJECTION_OUT_OF_ORDER_SEQUENCE = 6,
    EDM_COMMAND_REJECTION_DISCONTINUOUS = 7,
};
#define EDM_COMMAND_REJECTION_COUNT 8

/* OutputMode (u8): what the service's outputs are based on. */
enum edm_output_mode {
    EDM_OUTPUT_MODE_FEEDFORWARD = 0,
    EDM_OUTPUT_MODE_SAFE_ZERO = 1,
};
#define EDM_OUTPUT_MODE_COUNT 2

/* Source (u8): which kind of process published an event. */
enum edm_source {
    EDM_SOURCE_UNKNOWN = 0,
    EDM_SOURCE_EDM_DISTURBANCE = 1,
    EDM_SOURCE_EDM_SIM = 2,
    EDM_SOURCE_EDM_PLANNER = 3,
    EDM_SOURCE_EDM = 4,
};
#define EDM_SOURCE_COUNT 5

/* EventCode (u16): what an event reports. */
enum edm_event_code {
    EDM_EVENT_CODE_SERVICE_STARTED = 0,
    EDM_EVENT_CODE_COMMAND_REJECTED = 1,
    EDM_EVENT_CODE_COMMANDS_STALE = 2,
    EDM_EVENT_CODE_COMMANDS_RESUMED = 3,
    EDM_EVENT_CODE_PEER_DIED = 4,
    EDM_EVENT_CODE_CYCLE_SLIP = 5,
    EDM_EVENT_CODE_COMPUTE_FAILED = 6,
    EDM_EVENT_CODE_SHUTTING_DOWN = 7,
    EDM_EVENT_CODE_DEAD_NODE_CLEANED = 8,
    EDM_EVENT_CODE_WHEEL_CLIPPED = 9,
};
#define EDM_EVENT_CODE_COUNT 10

/* PlanMethod (u8): how a plan request wants the path found. */
enum edm_plan_method {
    EDM_PLAN_METHOD_STRAIGHT = 0,
    EDM_PLAN_METHOD_HOT_SPOT = 1,
    EDM_PLAN_METHOD_RELOCATE = 2,
    EDM_PLAN_METHOD_ZERO_DISTURBANCE = 3,
};
#define EDM_PLAN_METHOD_COUNT 4

/* PlanProfile (u8): velocity profile along the path. */
enum edm_plan_profile {
    EDM_PLAN_PROFILE_CONSTANT_ACCELERATION = 0,
    EDM_PLAN_PROFILE_HALF_SINE = 1,
    EDM_PLAN_PROFILE_MINIMUM_JERK = 2,
};
#define EDM_PLAN_PROFILE_COUNT 3

/* PlanBase (u8): what the spacecraft does during an end-effector goal. */
enum edm_plan_base {
    EDM_PLAN_BASE_HELD = 0,
    EDM_PLAN_BASE_FREE_FLOATING = 1,
};
#define EDM_PLAN_BASE_COUNT 2

/* PlanGoal (u8): which goal a plan request gives. */
enum edm_plan_goal {
    EDM_PLAN_GOAL_JOINTS = 0,
    EDM_PLAN_GOAL_END_EFFECTOR = 1,
};
#define EDM_PLAN_GOAL_COUNT 2

/* PlanStatus (u8): the outcome of a plan request. */
enum edm_plan_status {
    EDM_PLAN_STATUS_PLANNED = 0,
    EDM_PLAN_STATUS_INVALID_REQUEST = 1,
    EDM_PLAN_STATUS_UNSUPPORTED = 2,
    EDM_PLAN_STATUS_OUT_OF_REACH = 3,
    EDM_PLAN_STATUS_NOT_FOUND = 4,
    EDM_PLAN_STATUS_FAILED = 5,
    EDM_PLAN_STATUS_STOPPED_SHORT = 6,
    EDM_PLAN_STATUS_BUSY = 7,
    EDM_PLAN_STATUS_CANCELLED = 8,
};
#define EDM_PLAN_STATUS_COUNT 9

/* LimitFlags (u8): bits of WheelCommand.limit_flags: which wheel limits acted (0: none). */
enum edm_limit_flags {
    EDM_LIMIT_FLAGS_TORQUE = 1,
    EDM_LIMIT_FLAGS_MINIMUM_TORQUE = 2,
    EDM_LIMIT_FLAGS_POWER = 4,
    EDM_LIMIT_FLAGS_SPEED = 8,
};

/* JointCommand: A joint command: where the arm is commanded to be, how fast and how it accelerates. */
#define EDM_JOINT_COMMAND_TYPE_NAME "edm::JointCommand::v1"
#define EDM_JOINT_COMMAND_SIZE 792
#define EDM_JOINT_COMMAND_ALIGN 8
typedef struct edm_joint_command {
    uint64_t sequence; /* strictly increasing per commander; a repeat or a smaller value is rejected */
    uint64_t stamp_ns; /* the time at which q, qd, qdd hold, CLOCK_MONOTONIC: a real-time commander stamps the sample's time, not its wake-up time after it (the simulator moves each command from its stamp to its present before checking continuity) [ns] */
    uint32_t dof; /* joints used in q, qd, qdd (must equal the model's) */
    uint32_t reserved; /* reserved: write zeros, ignore when reading */
    double q[32]; /* joint positions, model joint order (revolute rad, prismatic m) [rad | m] */
    double qd[32]; /* joint rates [rad/s | m/s] */
    double qdd[32]; /* joint accelerations [rad/s^2 | m/s^2] */
} edm_joint_command_t;
EDM_STATIC_ASSERT(sizeof(edm_joint_command_t) == 792, "JointCommand size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_joint_command_t) == 8, "JointCommand alignment");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, sequence) == 0 && sizeof(((edm_joint_command_t *)0)->sequence) == 8, "JointCommand.sequence");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, stamp_ns) == 8 && sizeof(((edm_joint_command_t *)0)->stamp_ns) == 8, "JointCommand.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, dof) == 16 && sizeof(((edm_joint_command_t *)0)->dof) == 4, "JointCommand.dof");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, reserved) == 20 && sizeof(((edm_joint_command_t *)0)->reserved) == 4, "JointCommand.reserved");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, q) == 24 && sizeof(((edm_joint_command_t *)0)->q) == 256, "JointCommand.q");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, qd) == 280 && sizeof(((edm_joint_command_t *)0)->qd) == 256, "JointCommand.qd");
EDM_STATIC_ASSERT(offsetof(edm_joint_command_t, qdd) == 536 && sizeof(((edm_joint_command_t *)0)->qdd) == 256, "JointCommand.qdd");

/* DisturbanceReport: What the disturbance service computed for one accepted command. */
#define EDM_DISTURBANCE_REPORT_TYPE_NAME "edm::DisturbanceReport::v1"
#define EDM_DISTURBANCE_REPORT_SIZE 9112
#define EDM_DISTURBANCE_REPORT_ALIGN 8
typedef struct edm_disturbance_report {
    uint64_t command_sequence; /* sequence of the command this was computed from */
    uint64_t command_stamp_ns; /* stamp_ns of that command [ns] */
    uint64_t compute_stamp_ns; /* when the computation finished, CLOCK_MONOTONIC [ns] */
    uint64_t compute_time_ns; /* kernel time for this report [ns] */
    uint32_t dof; /* joints used in the joint-indexed arrays */
    uint32_t rank; /* rank of Z2 (0..=3) */
    uint32_t nullity; /* dimension of Ker(Z2): valid rows of null_basis */
    uint8_t output_mode; /* what the outputs are based on {OutputMode} */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
    double z2[3][32]; /* Z2 row-major, z2[axis][joint]: spacecraft rotation per unit joint motion; the first dof entries of each row are valid [rad/rad | rad/m] (body axes) */
    double singular_values[3]; /* singular values of Z2, descending; min(dof, 3) valid, the rest zero [rad/rad] */
    double sigma_max; /* the largest singular value: the hot-spot index [rad/rad] */
    double null_basis[32][32]; /* null_basis[k][joint]: k-th orthonormal basis vector of Ker(Z2), k < nullity; first dof entries valid */
    double omega_b_rad_s[3]; /* spacecraft angular velocity the motion causes, Z2 qd [rad/s] (body axes) */
    double wheel_momentum_b_nms[3]; /* wheel momentum that cancels it, h_w = S Z2 qd [N*m*s] (body axes) */
    double wheel_torque_b_nm[3]; /* torque on the rotors, d/dt h_w [N*m] (body axes) */
} edm_disturbance_report_t;
EDM_STATIC_ASSERT(sizeof(edm_disturbance_report_t) == 9112, "DisturbanceReport size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_disturbance_report_t) == 8, "DisturbanceReport alignment");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, command_sequence) == 0 && sizeof(((edm_disturbance_report_t *)0)->command_sequence) == 8, "DisturbanceReport.command_sequence");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, command_stamp_ns) == 8 && sizeof(((edm_disturbance_report_t *)0)->command_stamp_ns) == 8, "DisturbanceReport.command_stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, compute_stamp_ns) == 16 && sizeof(((edm_disturbance_report_t *)0)->compute_stamp_ns) == 8, "DisturbanceReport.compute_stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, compute_time_ns) == 24 && sizeof(((edm_disturbance_report_t *)0)->compute_time_ns) == 8, "DisturbanceReport.compute_time_ns");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, dof) == 32 && sizeof(((edm_disturbance_report_t *)0)->dof) == 4, "DisturbanceReport.dof");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, rank) == 36 && sizeof(((edm_disturbance_report_t *)0)->rank) == 4, "DisturbanceReport.rank");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, nullity) == 40 && sizeof(((edm_disturbance_report_t *)0)->nullity) == 4, "DisturbanceReport.nullity");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, output_mode) == 44 && sizeof(((edm_disturbance_report_t *)0)->output_mode) == 1, "DisturbanceReport.output_mode");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, reserved) == 45 && sizeof(((edm_disturbance_report_t *)0)->reserved) == 3, "DisturbanceReport.reserved");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, z2) == 48 && sizeof(((edm_disturbance_report_t *)0)->z2) == 768, "DisturbanceReport.z2");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, singular_values) == 816 && sizeof(((edm_disturbance_report_t *)0)->singular_values) == 24, "DisturbanceReport.singular_values");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, sigma_max) == 840 && sizeof(((edm_disturbance_report_t *)0)->sigma_max) == 8, "DisturbanceReport.sigma_max");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, null_basis) == 848 && sizeof(((edm_disturbance_report_t *)0)->null_basis) == 8192, "DisturbanceReport.null_basis");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, omega_b_rad_s) == 9040 && sizeof(((edm_disturbance_report_t *)0)->omega_b_rad_s) == 24, "DisturbanceReport.omega_b_rad_s");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, wheel_momentum_b_nms) == 9064 && sizeof(((edm_disturbance_report_t *)0)->wheel_momentum_b_nms) == 24, "DisturbanceReport.wheel_momentum_b_nms");
EDM_STATIC_ASSERT(offsetof(edm_disturbance_report_t, wheel_torque_b_nm) == 9088 && sizeof(((edm_disturbance_report_t *)0)->wheel_torque_b_nm) == 24, "DisturbanceReport.wheel_torque_b_nm");

/* WheelCommand: The feedforward reaction-wheel command, before and after the wheel limits. */
#define EDM_WHEEL_COMMAND_TYPE_NAME "edm::WheelCommand::v2"
#define EDM_WHEEL_COMMAND_SIZE 336
#define EDM_WHEEL_COMMAND_ALIGN 8
typedef struct edm_wheel_command {
    uint64_t command_sequence; /* sequence of the command it was computed from */
    uint64_t command_stamp_ns; /* stamp_ns of that command [ns] */
    uint64_t compute_stamp_ns; /* when it was computed, CLOCK_MONOTONIC [ns] */
    uint64_t cycle; /* the service cycle that computed it, from 1; one wheel command per cycle, so a gap is a missed wheel command */
    uint64_t telemetry_stamp_ns; /* stamp_ns of the wheel telemetry this cycle took over before commanding the wheels; 0 when no new telemetry had arrived (what a replay offers the cycle) [ns] */
    uint32_t wheel_count; /* wheels used in the wheel-indexed arrays */
    uint8_t output_mode; /* feedforward, or safe_zero when commands are stale {OutputMode} */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
    double torque_b_nm[3]; /* body torque the rotors should receive; zero in safe mode [N*m] (body axes) */
    double commanded_nm[8]; /* per wheel, G+ torque_b_nm before the limits [N*m] */
    double applied_nm[8]; /* per wheel, after the limits: what to apply [N*m] */
    uint8_t limit_flags[8]; /* per wheel, bit set of the limits that acted {LimitFlags} */
    double momentum_nms[8]; /* estimated rotor momentum [N*m*s] */
    double speed_rad_s[8]; /* estimated rotor speed relative to the spacecraft [rad/s] */
} edm_wheel_command_t;
EDM_STATIC_ASSERT(sizeof(edm_wheel_command_t) == 336, "WheelCommand size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_wheel_command_t) == 8, "WheelCommand alignment");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, command_sequence) == 0 && sizeof(((edm_wheel_command_t *)0)->command_sequence) == 8, "WheelCommand.command_sequence");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, command_stamp_ns) == 8 && sizeof(((edm_wheel_command_t *)0)->command_stamp_ns) == 8, "WheelCommand.command_stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, compute_stamp_ns) == 16 && sizeof(((edm_wheel_command_t *)0)->compute_stamp_ns) == 8, "WheelCommand.compute_stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, cycle) == 24 && sizeof(((edm_wheel_command_t *)0)->cycle) == 8, "WheelCommand.cycle");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, telemetry_stamp_ns) == 32 && sizeof(((edm_wheel_command_t *)0)->telemetry_stamp_ns) == 8, "WheelCommand.telemetry_stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, wheel_count) == 40 && sizeof(((edm_wheel_command_t *)0)->wheel_count) == 4, "WheelCommand.wheel_count");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, output_mode) == 44 && sizeof(((edm_wheel_command_t *)0)->output_mode) == 1, "WheelCommand.output_mode");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, reserved) == 45 && sizeof(((edm_wheel_command_t *)0)->reserved) == 3, "WheelCommand.reserved");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, torque_b_nm) == 48 && sizeof(((edm_wheel_command_t *)0)->torque_b_nm) == 24, "WheelCommand.torque_b_nm");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, commanded_nm) == 72 && sizeof(((edm_wheel_command_t *)0)->commanded_nm) == 64, "WheelCommand.commanded_nm");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, applied_nm) == 136 && sizeof(((edm_wheel_command_t *)0)->applied_nm) == 64, "WheelCommand.applied_nm");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, limit_flags) == 200 && sizeof(((edm_wheel_command_t *)0)->limit_flags) == 8, "WheelCommand.limit_flags");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, momentum_nms) == 208 && sizeof(((edm_wheel_command_t *)0)->momentum_nms) == 64, "WheelCommand.momentum_nms");
EDM_STATIC_ASSERT(offsetof(edm_wheel_command_t, speed_rad_s) == 272 && sizeof(((edm_wheel_command_t *)0)->speed_rad_s) == 64, "WheelCommand.speed_rad_s");

/* SaturationWarning: A wheel is approaching, or at, a limit (or the warning cleared: severity info). */
#define EDM_SATURATION_WARNING_TYPE_NAME "edm::SaturationWarning::v1"
#define EDM_SATURATION_WARNING_SIZE 32
#define EDM_SATURATION_WARNING_ALIGN 8
typedef struct edm_saturation_warning {
    uint64_t stamp_ns; /* CLOCK_MONOTONIC time (ns since boot of the host) [ns] */
    double margin; /* what is left of the limit, as a fraction (negative beyond it) */
    double time_to_saturation_s; /* predicted time to the momentum/speed limit at the present torque; +infinity if not approaching [s] */
    uint8_t severity; /* caution, warning or saturated; info: cleared {Severity} */
    uint8_t kind; /* which limit {LimitKind} */
    uint8_t wheel; /* wheel index */
    uint8_t reserved[5]; /* reserved: write zeros, ignore when reading */
} edm_saturation_warning_t;
EDM_STATIC_ASSERT(sizeof(edm_saturation_warning_t) == 32, "SaturationWarning size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_saturation_warning_t) == 8, "SaturationWarning alignment");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, stamp_ns) == 0 && sizeof(((edm_saturation_warning_t *)0)->stamp_ns) == 8, "SaturationWarning.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, margin) == 8 && sizeof(((edm_saturation_warning_t *)0)->margin) == 8, "SaturationWarning.margin");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, time_to_saturation_s) == 16 && sizeof(((edm_saturation_warning_t *)0)->time_to_saturation_s) == 8, "SaturationWarning.time_to_saturation_s");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, severity) == 24 && sizeof(((edm_saturation_warning_t *)0)->severity) == 1, "SaturationWarning.severity");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, kind) == 25 && sizeof(((edm_saturation_warning_t *)0)->kind) == 1, "SaturationWarning.kind");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, wheel) == 26 && sizeof(((edm_saturation_warning_t *)0)->wheel) == 1, "SaturationWarning.wheel");
EDM_STATIC_ASSERT(offsetof(edm_saturation_warning_t, reserved) == 27 && sizeof(((edm_saturation_warning_t *)0)->reserved) == 5, "SaturationWarning.reserved");

/* Event: A severity-tagged event: rejected or stale commands, dead peers, cycle slips, ... */
#define EDM_EVENT_TYPE_NAME "edm::Event::v2"
#define EDM_EVENT_SIZE 32
#define EDM_EVENT_ALIGN 8
typedef struct edm_event {
    uint64_t stamp_ns; /* CLOCK_MONOTONIC time (ns since boot of the host) [ns] */
    uint64_t sequence; /* the command sequence concerned, 0 if none */
    double value; /* a number that goes with the code: for rate-limited events the occurrences it stands for; commands_stale: seconds since the last accepted command */
    uint16_t code; /* what happened {EventCode} */
    uint8_t severity; /* how serious {Severity} */
    uint8_t detail; /* a sub-code, e.g. the CommandRejection code of command_rejected */
    uint8_t source; /* which kind of process published it {Source} */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
} edm_event_t;
EDM_STATIC_ASSERT(sizeof(edm_event_t) == 32, "Event size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_event_t) == 8, "Event alignment");
EDM_STATIC_ASSERT(offsetof(edm_event_t, stamp_ns) == 0 && sizeof(((edm_event_t *)0)->stamp_ns) == 8, "Event.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_event_t, sequence) == 8 && sizeof(((edm_event_t *)0)->sequence) == 8, "Event.sequence");
EDM_STATIC_ASSERT(offsetof(edm_event_t, value) == 16 && sizeof(((edm_event_t *)0)->value) == 8, "Event.value");
EDM_STATIC_ASSERT(offsetof(edm_event_t, code) == 24 && sizeof(((edm_event_t *)0)->code) == 2, "Event.code");
EDM_STATIC_ASSERT(offsetof(edm_event_t, severity) == 26 && sizeof(((edm_event_t *)0)->severity) == 1, "Event.severity");
EDM_STATIC_ASSERT(offsetof(edm_event_t, detail) == 27 && sizeof(((edm_event_t *)0)->detail) == 1, "Event.detail");
EDM_STATIC_ASSERT(offsetof(edm_event_t, source) == 28 && sizeof(((edm_event_t *)0)->source) == 1, "Event.source");
EDM_STATIC_ASSERT(offsetof(edm_event_t, reserved) == 29 && sizeof(((edm_event_t *)0)->reserved) == 3, "Event.reserved");

/* Health: Health telemetry of the disturbance service: the reliable counters (events are rate-limited). */
#define EDM_HEALTH_TYPE_NAME "edm::Health::v2"
#define EDM_HEALTH_SIZE 160
#define EDM_HEALTH_ALIGN 8
typedef struct edm_health {
    uint64_t stamp_ns; /* CLOCK_MONOTONIC time (ns since boot of the host) [ns] */
    uint64_t cycles; /* cycles run since start */
    uint64_t period_ns; /* configured period; 0 in on-command mode [ns] */
    uint64_t last_exec_ns; /* execution time of the last cycle [ns] */
    uint64_t max_exec_ns; /* largest execution time since start [ns] */
    uint64_t cycle_slips; /* missed periods (timer expirations beyond one per wake-up) */
    uint64_t commands_accepted; /* commands accepted since start */
    uint64_t rejected_by_reason[8]; /* rejected commands, indexed by CommandRejection code {CommandRejection} */
    uint64_t stale_cycles; /* cycles that found no fresh command within the stale timeout */
    uint64_t stale_events; /* times commands went stale (transitions) */
    uint64_t commands_failed; /* accepted commands whose computation failed (non-finite result, e.g. rates that overflow the kernel); the service kept the safe output for them */
    uint32_t peers_seen; /* distinct commanders (publishers) seen since start */
    uint32_t peers_connected; /* commanders connected now */
    uint32_t pid; /* process id of the service */
    uint8_t output_mode; /* mode of the last output {OutputMode} */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
} edm_health_t;
EDM_STATIC_ASSERT(sizeof(edm_health_t) == 160, "Health size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_health_t) == 8, "Health alignment");
EDM_STATIC_ASSERT(offsetof(edm_health_t, stamp_ns) == 0 && sizeof(((edm_health_t *)0)->stamp_ns) == 8, "Health.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_health_t, cycles) == 8 && sizeof(((edm_health_t *)0)->cycles) == 8, "Health.cycles");
EDM_STATIC_ASSERT(offsetof(edm_health_t, period_ns) == 16 && sizeof(((edm_health_t *)0)->period_ns) == 8, "Health.period_ns");
EDM_STATIC_ASSERT(offsetof(edm_health_t, last_exec_ns) == 24 && sizeof(((edm_health_t *)0)->last_exec_ns) == 8, "Health.last_exec_ns");
EDM_STATIC_ASSERT(offsetof(edm_health_t, max_exec_ns) == 32 && sizeof(((edm_health_t *)0)->max_exec_ns) == 8, "Health.max_exec_ns");
EDM_STATIC_ASSERT(offsetof(edm_health_t, cycle_slips) == 40 && sizeof(((edm_health_t *)0)->cycle_slips) == 8, "Health.cycle_slips");
EDM_STATIC_ASSERT(offsetof(edm_health_t, commands_accepted) == 48 && sizeof(((edm_health_t *)0)->commands_accepted) == 8, "Health.commands_accepted");
EDM_STATIC_ASSERT(offsetof(edm_health_t, rejected_by_reason) == 56 && sizeof(((edm_health_t *)0)->rejected_by_reason) == 64, "Health.rejected_by_reason");
EDM_STATIC_ASSERT(offsetof(edm_health_t, stale_cycles) == 120 && sizeof(((edm_health_t *)0)->stale_cycles) == 8, "Health.stale_cycles");
EDM_STATIC_ASSERT(offsetof(edm_health_t, stale_events) == 128 && sizeof(((edm_health_t *)0)->stale_events) == 8, "Health.stale_events");
EDM_STATIC_ASSERT(offsetof(edm_health_t, commands_failed) == 136 && sizeof(((edm_health_t *)0)->commands_failed) == 8, "Health.commands_failed");
EDM_STATIC_ASSERT(offsetof(edm_health_t, peers_seen) == 144 && sizeof(((edm_health_t *)0)->peers_seen) == 4, "Health.peers_seen");
EDM_STATIC_ASSERT(offsetof(edm_health_t, peers_connected) == 148 && sizeof(((edm_health_t *)0)->peers_connected) == 4, "Health.peers_connected");
EDM_STATIC_ASSERT(offsetof(edm_health_t, pid) == 152 && sizeof(((edm_health_t *)0)->pid) == 4, "Health.pid");
EDM_STATIC_ASSERT(offsetof(edm_health_t, output_mode) == 156 && sizeof(((edm_health_t *)0)->output_mode) == 1, "Health.output_mode");
EDM_STATIC_ASSERT(offsetof(edm_health_t, reserved) == 157 && sizeof(((edm_health_t *)0)->reserved) == 3, "Health.reserved");

/* SimState: The simulated system's state (simulator). */
#define EDM_SIM_STATE_TYPE_NAME "edm::SimState::v2"
#define EDM_SIM_STATE_SIZE 872
#define EDM_SIM_STATE_ALIGN 8
typedef struct edm_sim_state {
    uint64_t stamp_ns; /* CLOCK_MONOTONIC time (ns since boot of the host) [ns] */
    uint64_t step; /* simulation steps since start */
    uint64_t commands_accepted; /* joint commands accepted so far; 0: none yet (command_sequence means nothing) */
    uint64_t command_sequence; /* sequence of the last accepted joint command; in lockstep the command this state results from */
    double sim_time_s; /* simulated time [s] */
    int64_t lag_ns; /* how far behind the wall clock the simulation runs (real-time mode); 0 in lockstep [ns] */
    double attitude_wxyz[4]; /* spacecraft attitude, body to inertial, unit quaternion (w, x, y, z) */
    double position_n_m[3]; /* spacecraft frame origin [m] (inertial axes) */
    double velocity_b_m_s[3]; /* spacecraft velocity [m/s] (body axes) */
    double omega_b_rad_s[3]; /* spacecraft angular velocity [rad/s] (body axes) */
    uint32_t dof; /* joints used in q and qd */
    uint32_t wheel_count; /* wheels used in the wheel arrays */
    double q[32]; /* joint positions, model joint order [rad | m] */
    double qd[32]; /* joint rates [rad/s | m/s] */
    double wheel_speed_rad_s[8]; /* rotor speed relative to the spacecraft [rad/s] */
    double wheel_momentum_nms[8]; /* rotor momentum [N*m*s] */
    double fuel_rotational_kg; /* propellant used for attitude [kg] */
    double fuel_translational_kg; /* propellant used for position [kg] */
    double linear_momentum_n[3]; /* total linear momentum [kg*m/s] (inertial axes) */
    double angular_momentum_n[3]; /* total angular momentum about the inertial origin [N*m*s] (inertial axes) */
    double kinetic_energy_j; /* total kinetic energy [J] */
} edm_sim_state_t;
EDM_STATIC_ASSERT(sizeof(edm_sim_state_t) == 872, "SimState size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_sim_state_t) == 8, "SimState alignment");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, stamp_ns) == 0 && sizeof(((edm_sim_state_t *)0)->stamp_ns) == 8, "SimState.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, step) == 8 && sizeof(((edm_sim_state_t *)0)->step) == 8, "SimState.step");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, commands_accepted) == 16 && sizeof(((edm_sim_state_t *)0)->commands_accepted) == 8, "SimState.commands_accepted");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, command_sequence) == 24 && sizeof(((edm_sim_state_t *)0)->command_sequence) == 8, "SimState.command_sequence");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, sim_time_s) == 32 && sizeof(((edm_sim_state_t *)0)->sim_time_s) == 8, "SimState.sim_time_s");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, lag_ns) == 40 && sizeof(((edm_sim_state_t *)0)->lag_ns) == 8, "SimState.lag_ns");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, attitude_wxyz) == 48 && sizeof(((edm_sim_state_t *)0)->attitude_wxyz) == 32, "SimState.attitude_wxyz");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, position_n_m) == 80 && sizeof(((edm_sim_state_t *)0)->position_n_m) == 24, "SimState.position_n_m");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, velocity_b_m_s) == 104 && sizeof(((edm_sim_state_t *)0)->velocity_b_m_s) == 24, "SimState.velocity_b_m_s");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, omega_b_rad_s) == 128 && sizeof(((edm_sim_state_t *)0)->omega_b_rad_s) == 24, "SimState.omega_b_rad_s");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, dof) == 152 && sizeof(((edm_sim_state_t *)0)->dof) == 4, "SimState.dof");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, wheel_count) == 156 && sizeof(((edm_sim_state_t *)0)->wheel_count) == 4, "SimState.wheel_count");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, q) == 160 && sizeof(((edm_sim_state_t *)0)->q) == 256, "SimState.q");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, qd) == 416 && sizeof(((edm_sim_state_t *)0)->qd) == 256, "SimState.qd");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, wheel_speed_rad_s) == 672 && sizeof(((edm_sim_state_t *)0)->wheel_speed_rad_s) == 64, "SimState.wheel_speed_rad_s");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, wheel_momentum_nms) == 736 && sizeof(((edm_sim_state_t *)0)->wheel_momentum_nms) == 64, "SimState.wheel_momentum_nms");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, fuel_rotational_kg) == 800 && sizeof(((edm_sim_state_t *)0)->fuel_rotational_kg) == 8, "SimState.fuel_rotational_kg");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, fuel_translational_kg) == 808 && sizeof(((edm_sim_state_t *)0)->fuel_translational_kg) == 8, "SimState.fuel_translational_kg");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, linear_momentum_n) == 816 && sizeof(((edm_sim_state_t *)0)->linear_momentum_n) == 24, "SimState.linear_momentum_n");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, angular_momentum_n) == 840 && sizeof(((edm_sim_state_t *)0)->angular_momentum_n) == 24, "SimState.angular_momentum_n");
EDM_STATIC_ASSERT(offsetof(edm_sim_state_t, kinetic_energy_j) == 864 && sizeof(((edm_sim_state_t *)0)->kinetic_energy_j) == 8, "SimState.kinetic_energy_j");

/* WheelTelemetry: Measured wheel state, from the simulator or the hardware, for the service. */
#define EDM_WHEEL_TELEMETRY_TYPE_NAME "edm::WheelTelemetry::v1"
#define EDM_WHEEL_TELEMETRY_SIZE 144
#define EDM_WHEEL_TELEMETRY_ALIGN 8
typedef struct edm_wheel_telemetry {
    uint64_t stamp_ns; /* CLOCK_MONOTONIC time (ns since boot of the host) [ns] */
    uint32_t wheel_count; /* wheels used in the arrays */
    uint32_t reserved; /* reserved: write zeros, ignore when reading */
    double speed_rad_s[8]; /* rotor speed relative to the spacecraft [rad/s] */
    double momentum_nms[8]; /* rotor momentum [N*m*s] */
} edm_wheel_telemetry_t;
EDM_STATIC_ASSERT(sizeof(edm_wheel_telemetry_t) == 144, "WheelTelemetry size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_wheel_telemetry_t) == 8, "WheelTelemetry alignment");
EDM_STATIC_ASSERT(offsetof(edm_wheel_telemetry_t, stamp_ns) == 0 && sizeof(((edm_wheel_telemetry_t *)0)->stamp_ns) == 8, "WheelTelemetry.stamp_ns");
EDM_STATIC_ASSERT(offsetof(edm_wheel_telemetry_t, wheel_count) == 8 && sizeof(((edm_wheel_telemetry_t *)0)->wheel_count) == 4, "WheelTelemetry.wheel_count");
EDM_STATIC_ASSERT(offsetof(edm_wheel_telemetry_t, reserved) == 12 && sizeof(((edm_wheel_telemetry_t *)0)->reserved) == 4, "WheelTelemetry.reserved");
EDM_STATIC_ASSERT(offsetof(edm_wheel_telemetry_t, speed_rad_s) == 16 && sizeof(((edm_wheel_telemetry_t *)0)->speed_rad_s) == 64, "WheelTelemetry.speed_rad_s");
EDM_STATIC_ASSERT(offsetof(edm_wheel_telemetry_t, momentum_nms) == 80 && sizeof(((edm_wheel_telemetry_t *)0)->momentum_nms) == 64, "WheelTelemetry.momentum_nms");

/* ModelInfoRequest: A request for the model the disturbance service computes with. */
#define EDM_MODEL_INFO_REQUEST_TYPE_NAME "edm::ModelInfoRequest::v1"
#define EDM_MODEL_INFO_REQUEST_SIZE 8
#define EDM_MODEL_INFO_REQUEST_ALIGN 8
typedef struct edm_model_info_request {
    uint64_t reserved; /* reserved: write zeros, ignore when reading */
} edm_model_info_request_t;
EDM_STATIC_ASSERT(sizeof(edm_model_info_request_t) == 8, "ModelInfoRequest size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_model_info_request_t) == 8, "ModelInfoRequest alignment");
EDM_STATIC_ASSERT(offsetof(edm_model_info_request_t, reserved) == 0 && sizeof(((edm_model_info_request_t *)0)->reserved) == 8, "ModelInfoRequest.reserved");

/* ModelInfoResponse: The model the service computes with: joints in q order and the limits it enforces. */
#define EDM_MODEL_INFO_RESPONSE_TYPE_NAME "edm::ModelInfoResponse::v2"
#define EDM_MODEL_INFO_RESPONSE_SIZE 4248
#define EDM_MODEL_INFO_RESPONSE_ALIGN 8
typedef struct edm_model_info_response {
    uint64_t period_ns; /* configured loop period; 0 in on-command mode [ns] */
    uint32_t pid; /* process id of the service */
    uint32_t dof; /* joints of the model: valid entries of the joint arrays */
    uint32_t wheel_count; /* wheels of the service's cluster */
    uint32_t reserved; /* reserved: write zeros, ignore when reading */
    uint8_t model_name[64]; /* model name */
    uint8_t joint_names[32][64]; /* joint names in q order, one zero-padded UTF-8 string per joint */
    double position_min[32]; /* enforced lower position limit; -infinity where unlimited [rad | m] */
    double position_max[32]; /* enforced upper position limit; +infinity where unlimited [rad | m] */
    double velocity_max[32]; /* enforced rate limit (absolute value); +infinity where unlimited [rad/s | m/s] */
    double acceleration_max[32]; /* enforced acceleration limit (absolute value); +infinity where unlimited [rad/s^2 | m/s^2] */
    uint8_t wheel_cluster[64]; /* the wheel cluster the service commands: its file's stem (e.g. pyramid4) or inline; a simulator takes its wheels from here */
    uint8_t wheel_names[8][64]; /* wheel names in wheel-command order */
    double wheel_axis_b[8][3]; /* unit spin axis of each wheel (body axes) */
    double wheel_rotor_inertia_kg_m2[8]; /* rotor inertia about the spin axis [kg*m^2] */
    double wheel_torque_max_nm[8]; /* largest motor torque magnitude [N*m] */
    double wheel_torque_min_nm[8]; /* commands below this magnitude are not executed; 0: none [N*m] */
    double wheel_power_max_w[8]; /* largest mechanical power u*Omega the motor delivers [W] */
    double wheel_speed_max_rad_s[8]; /* largest rotor speed magnitude relative to the spacecraft [rad/s] */
} edm_model_info_response_t;
EDM_STATIC_ASSERT(sizeof(edm_model_info_response_t) == 4248, "ModelInfoResponse size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_model_info_response_t) == 8, "ModelInfoResponse alignment");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, period_ns) == 0 && sizeof(((edm_model_info_response_t *)0)->period_ns) == 8, "ModelInfoResponse.period_ns");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, pid) == 8 && sizeof(((edm_model_info_response_t *)0)->pid) == 4, "ModelInfoResponse.pid");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, dof) == 12 && sizeof(((edm_model_info_response_t *)0)->dof) == 4, "ModelInfoResponse.dof");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_count) == 16 && sizeof(((edm_model_info_response_t *)0)->wheel_count) == 4, "ModelInfoResponse.wheel_count");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, reserved) == 20 && sizeof(((edm_model_info_response_t *)0)->reserved) == 4, "ModelInfoResponse.reserved");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, model_name) == 24 && sizeof(((edm_model_info_response_t *)0)->model_name) == 64, "ModelInfoResponse.model_name");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, joint_names) == 88 && sizeof(((edm_model_info_response_t *)0)->joint_names) == 2048, "ModelInfoResponse.joint_names");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, position_min) == 2136 && sizeof(((edm_model_info_response_t *)0)->position_min) == 256, "ModelInfoResponse.position_min");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, position_max) == 2392 && sizeof(((edm_model_info_response_t *)0)->position_max) == 256, "ModelInfoResponse.position_max");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, velocity_max) == 2648 && sizeof(((edm_model_info_response_t *)0)->velocity_max) == 256, "ModelInfoResponse.velocity_max");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, acceleration_max) == 2904 && sizeof(((edm_model_info_response_t *)0)->acceleration_max) == 256, "ModelInfoResponse.acceleration_max");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_cluster) == 3160 && sizeof(((edm_model_info_response_t *)0)->wheel_cluster) == 64, "ModelInfoResponse.wheel_cluster");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_names) == 3224 && sizeof(((edm_model_info_response_t *)0)->wheel_names) == 512, "ModelInfoResponse.wheel_names");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_axis_b) == 3736 && sizeof(((edm_model_info_response_t *)0)->wheel_axis_b) == 192, "ModelInfoResponse.wheel_axis_b");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_rotor_inertia_kg_m2) == 3928 && sizeof(((edm_model_info_response_t *)0)->wheel_rotor_inertia_kg_m2) == 64, "ModelInfoResponse.wheel_rotor_inertia_kg_m2");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_torque_max_nm) == 3992 && sizeof(((edm_model_info_response_t *)0)->wheel_torque_max_nm) == 64, "ModelInfoResponse.wheel_torque_max_nm");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_torque_min_nm) == 4056 && sizeof(((edm_model_info_response_t *)0)->wheel_torque_min_nm) == 64, "ModelInfoResponse.wheel_torque_min_nm");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_power_max_w) == 4120 && sizeof(((edm_model_info_response_t *)0)->wheel_power_max_w) == 64, "ModelInfoResponse.wheel_power_max_w");
EDM_STATIC_ASSERT(offsetof(edm_model_info_response_t, wheel_speed_max_rad_s) == 4184 && sizeof(((edm_model_info_response_t *)0)->wheel_speed_max_rad_s) == 64, "ModelInfoResponse.wheel_speed_max_rad_s");

/* PlanRequest: A planning request: from a joint configuration to a joint or end-effector goal, over a duration, with a velocity profile; optionally streamed as JointCommands. */
#define EDM_PLAN_REQUEST_TYPE_NAME "edm::PlanRequest::v2"
#define EDM_PLAN_REQUEST_SIZE 640
#define EDM_PLAN_REQUEST_ALIGN 8
typedef struct edm_plan_request {
    uint64_t request_id; /* chosen by the client, echoed in the response */
    double duration_s; /* duration of the motion; unused when duration_auto is 1 [s] */
    double stream_rate_hz; /* rate of the joint-command stream and the trajectory's sample rate; 0: the planner's default [Hz] */
    uint32_t dof; /* joints used in from and to */
    uint8_t method; /* how the path is found {PlanMethod} */
    uint8_t profile; /* velocity profile along the path {PlanProfile} */
    uint8_t base; /* what the spacecraft does during an end-effector goal {PlanBase} */
    uint8_t goal_kind; /* which goal is given: to (joints) or goal_ee_n_m {PlanGoal} */
    uint8_t stream; /* 1: stream the trajectory on joint_command; 0: only answer */
    uint8_t ee_dims; /* coordinates given in goal_ee_n_m: 2 (x, y) or 3 (x, y, z) */
    uint8_t ee_axes; /* inertial axes the end-effector goal constrains: 0 every axis of the arm (x, y planar, x, y, z spatial), 2 x and y only, 3 x, y, z */
    uint8_t duration_auto; /* 1: the shortest duration within the model's joint rate limits (duration_s unused) */
    uint8_t action; /* 0: plan this request; 1: cancel the plan being computed, plan nothing */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
    double from[32]; /* start configuration, model joint order [rad | m] */
    double to[32]; /* joint goal when goal_kind is joints [rad | m] */
    double goal_ee_n_m[3]; /* end-effector goal, spacecraft at the inertial origin with body axes = inertial axes at the start [m] (inertial axes) */
    uint8_t ee_frame[64]; /* end-effector frame name; empty: the model's end effector */
} edm_plan_request_t;
EDM_STATIC_ASSERT(sizeof(edm_plan_request_t) == 640, "PlanRequest size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_plan_request_t) == 8, "PlanRequest alignment");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, request_id) == 0 && sizeof(((edm_plan_request_t *)0)->request_id) == 8, "PlanRequest.request_id");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, duration_s) == 8 && sizeof(((edm_plan_request_t *)0)->duration_s) == 8, "PlanRequest.duration_s");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, stream_rate_hz) == 16 && sizeof(((edm_plan_request_t *)0)->stream_rate_hz) == 8, "PlanRequest.stream_rate_hz");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, dof) == 24 && sizeof(((edm_plan_request_t *)0)->dof) == 4, "PlanRequest.dof");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, method) == 28 && sizeof(((edm_plan_request_t *)0)->method) == 1, "PlanRequest.method");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, profile) == 29 && sizeof(((edm_plan_request_t *)0)->profile) == 1, "PlanRequest.profile");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, base) == 30 && sizeof(((edm_plan_request_t *)0)->base) == 1, "PlanRequest.base");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, goal_kind) == 31 && sizeof(((edm_plan_request_t *)0)->goal_kind) == 1, "PlanRequest.goal_kind");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, stream) == 32 && sizeof(((edm_plan_request_t *)0)->stream) == 1, "PlanRequest.stream");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, ee_dims) == 33 && sizeof(((edm_plan_request_t *)0)->ee_dims) == 1, "PlanRequest.ee_dims");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, ee_axes) == 34 && sizeof(((edm_plan_request_t *)0)->ee_axes) == 1, "PlanRequest.ee_axes");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, duration_auto) == 35 && sizeof(((edm_plan_request_t *)0)->duration_auto) == 1, "PlanRequest.duration_auto");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, action) == 36 && sizeof(((edm_plan_request_t *)0)->action) == 1, "PlanRequest.action");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, reserved) == 37 && sizeof(((edm_plan_request_t *)0)->reserved) == 3, "PlanRequest.reserved");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, from) == 40 && sizeof(((edm_plan_request_t *)0)->from) == 256, "PlanRequest.from");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, to) == 296 && sizeof(((edm_plan_request_t *)0)->to) == 256, "PlanRequest.to");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, goal_ee_n_m) == 552 && sizeof(((edm_plan_request_t *)0)->goal_ee_n_m) == 24, "PlanRequest.goal_ee_n_m");
EDM_STATIC_ASSERT(offsetof(edm_plan_request_t, ee_frame) == 576 && sizeof(((edm_plan_request_t *)0)->ee_frame) == 64, "PlanRequest.ee_frame");

/* PlanResponse: The answer to a PlanRequest: status, metrics and the decimated trajectory. */
#define EDM_PLAN_RESPONSE_TYPE_NAME "edm::PlanResponse::v3"
#define EDM_PLAN_RESPONSE_SIZE 18328
#define EDM_PLAN_RESPONSE_ALIGN 8
typedef struct edm_plan_response {
    uint64_t request_id; /* the request's id */
    uint64_t stream_first_sequence; /* sequence of the first streamed JointCommand; 0 when nothing is streamed */
    uint64_t sample_period_ns; /* period of the stream and of the trajectory's samples [ns] */
    double duration_s; /* duration of the trajectory [s] */
    double rotational_disturbance_rad; /* integral of |Z2 qd| dt over the trajectory [rad] */
    double peak_omega_rad_s; /* largest |Z2 qd| [rad/s] */
    double peak_wheel_torque_nm; /* largest feedforward wheel torque |tau_w| [N*m] */
    double peak_wheel_momentum_nms; /* largest feedforward wheel momentum |h_w| [N*m*s] */
    double path_length_rad; /* joint-space length of the path [rad | m] */
    double ee_error_m; /* end-effector distance from the goal at the end over the constrained axes (all three for a joint goal); NaN when not planned [m] */
    double residual_rad; /* joint-space distance the trajectory ends short of a joint goal (status stopped_short); 0 otherwise [rad | m] */
    double peak_joint_speed; /* largest |qd_j| over joints and samples [rad/s | m/s] */
    double peak_joint_acceleration; /* largest |qdd_j| over joints and samples [rad/s^2 | m/s^2] */
    uint32_t sample_count; /* samples of the trajectory (= streamed commands) */
    uint32_t waypoint_count; /* valid entries of waypoints and waypoint_t_s */
    uint32_t dof; /* joints used in final_q and each waypoint */
    uint32_t limit_excess_count; /* joint limits (position, velocity, acceleration per joint) the trajectory exceeds */
    uint8_t status; /* the outcome {PlanStatus} */
    uint8_t streaming; /* 1 if the trajectory is being streamed */
    uint8_t segments; /* horizontal segments of a zero-disturbance end-effector path (stops in between), else 1 */
    uint8_t ee_axes; /* inertial axes the end-effector goal constrained: 2 (x, y), 3 (x, y, z), 0 for a joint goal */
    uint8_t duration_auto; /* 1 if the duration was sized by the joint rate limits */
    uint8_t reserved[3]; /* reserved: write zeros, ignore when reading */
    double final_q[32]; /* the last configuration [rad | m] */
    double goal_ee_n_m[3]; /* the end-effector goal: the given one, or the joint goal's end-effector position with the spacecraft held at the start [m] (inertial axes) */
    double waypoint_t_s[64]; /* times of the decimated trajectory (evenly spaced, both ends included) [s] */
    double waypoints[64][32]; /* waypoints[k][joint]: configurations of the decimated trajectory; first dof entries valid [rad | m] */
    uint8_t note[1024]; /* why it failed, or a short summary */
} edm_plan_response_t;
EDM_STATIC_ASSERT(sizeof(edm_plan_response_t) == 18328, "PlanResponse size");
EDM_STATIC_ASSERT(EDM_ALIGNOF(edm_plan_response_t) == 8, "PlanResponse alignment");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, request_id) == 0 && sizeof(((edm_plan_response_t *)0)->request_id) == 8, "PlanResponse.request_id");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, stream_first_sequence) == 8 && sizeof(((edm_plan_response_t *)0)->stream_first_sequence) == 8, "PlanResponse.stream_first_sequence");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, sample_period_ns) == 16 && sizeof(((edm_plan_response_t *)0)->sample_period_ns) == 8, "PlanResponse.sample_period_ns");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, duration_s) == 24 && sizeof(((edm_plan_response_t *)0)->duration_s) == 8, "PlanResponse.duration_s");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, rotational_disturbance_rad) == 32 && sizeof(((edm_plan_response_t *)0)->rotational_disturbance_rad) == 8, "PlanResponse.rotational_disturbance_rad");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, peak_omega_rad_s) == 40 && sizeof(((edm_plan_response_t *)0)->peak_omega_rad_s) == 8, "PlanResponse.peak_omega_rad_s");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, peak_wheel_torque_nm) == 48 && sizeof(((edm_plan_response_t *)0)->peak_wheel_torque_nm) == 8, "PlanResponse.peak_wheel_torque_nm");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, peak_wheel_momentum_nms) == 56 && sizeof(((edm_plan_response_t *)0)->peak_wheel_momentum_nms) == 8, "PlanResponse.peak_wheel_momentum_nms");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, path_length_rad) == 64 && sizeof(((edm_plan_response_t *)0)->path_length_rad) == 8, "PlanResponse.path_length_rad");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, ee_error_m) == 72 && sizeof(((edm_plan_response_t *)0)->ee_error_m) == 8, "PlanResponse.ee_error_m");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, residual_rad) == 80 && sizeof(((edm_plan_response_t *)0)->residual_rad) == 8, "PlanResponse.residual_rad");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, peak_joint_speed) == 88 && sizeof(((edm_plan_response_t *)0)->peak_joint_speed) == 8, "PlanResponse.peak_joint_speed");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, peak_joint_acceleration) == 96 && sizeof(((edm_plan_response_t *)0)->peak_joint_acceleration) == 8, "PlanResponse.peak_joint_acceleration");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, sample_count) == 104 && sizeof(((edm_plan_response_t *)0)->sample_count) == 4, "PlanResponse.sample_count");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, waypoint_count) == 108 && sizeof(((edm_plan_response_t *)0)->waypoint_count) == 4, "PlanResponse.waypoint_count");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, dof) == 112 && sizeof(((edm_plan_response_t *)0)->dof) == 4, "PlanResponse.dof");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, limit_excess_count) == 116 && sizeof(((edm_plan_response_t *)0)->limit_excess_count) == 4, "PlanResponse.limit_excess_count");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, status) == 120 && sizeof(((edm_plan_response_t *)0)->status) == 1, "PlanResponse.status");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, streaming) == 121 && sizeof(((edm_plan_response_t *)0)->streaming) == 1, "PlanResponse.streaming");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, segments) == 122 && sizeof(((edm_plan_response_t *)0)->segments) == 1, "PlanResponse.segments");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, ee_axes) == 123 && sizeof(((edm_plan_response_t *)0)->ee_axes) == 1, "PlanResponse.ee_axes");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, duration_auto) == 124 && sizeof(((edm_plan_response_t *)0)->duration_auto) == 1, "PlanResponse.duration_auto");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, reserved) == 125 && sizeof(((edm_plan_response_t *)0)->reserved) == 3, "PlanResponse.reserved");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, final_q) == 128 && sizeof(((edm_plan_response_t *)0)->final_q) == 256, "PlanResponse.final_q");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, goal_ee_n_m) == 384 && sizeof(((edm_plan_response_t *)0)->goal_ee_n_m) == 24, "PlanResponse.goal_ee_n_m");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, waypoint_t_s) == 408 && sizeof(((edm_plan_response_t *)0)->waypoint_t_s) == 512, "PlanResponse.waypoint_t_s");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, waypoints) == 920 && sizeof(((edm_plan_response_t *)0)->waypoints) == 16384, "PlanResponse.waypoints");
EDM_STATIC_ASSERT(offsetof(edm_plan_response_t, note) == 17304 && sizeof(((edm_plan_response_t *)0)->note) == 1024, "PlanResponse.note");

#ifdef __cplusplus
}
#endif

#endif /* EDM_MSGS_H */
