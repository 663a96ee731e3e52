# INTERIM, hand-written from common/msgs/src/*.rs and common/bus/src/lib.rs: replaced by the
# file `python -m edm_client.generate docs/interface.json` writes once docs/interface.json exists (branch h7).
import ctypes
import enum
MAX_JOINTS = 32
MAX_WHEELS = 8
J = 32
W = 8
u8 = ctypes.c_uint8; u16 = ctypes.c_uint16; u32 = ctypes.c_uint32; u64 = ctypes.c_uint64; f64 = ctypes.c_double; i64 = ctypes.c_int64

def _s(name, tn, fields):
    return type(name, (ctypes.Structure,), {"_fields_": fields, "type_name": staticmethod(lambda: tn)})

JointCommand = _s("JointCommand", "edm::JointCommand::v1", [("sequence", u64), ("stamp_ns", u64), ("dof", u32), ("reserved", u32), ("q", f64 * J), ("qd", f64 * J), ("qdd", f64 * J)])
DisturbanceReport = _s("DisturbanceReport", "edm::DisturbanceReport::v1", [("command_sequence", u64), ("command_stamp_ns", u64), ("compute_stamp_ns", u64), ("compute_time_ns", u64), ("dof", u32), ("rank", u32), ("nullity", u32), ("output_mode", u8), ("reserved", u8 * 3), ("z2", (f64 * J) * 3), ("singular_values", f64 * 3), ("sigma_max", f64), ("null_basis", (f64 * J) * J), ("omega_b_rad_s", f64 * 3), ("wheel_momentum_b_nms", f64 * 3), ("wheel_torque_b_nm", f64 * 3)])
WheelCommand = _s("WheelCommand", "edm::WheelCommand::v1", [("command_sequence", u64), ("command_stamp_ns", u64), ("compute_stamp_ns", u64), ("wheel_count", u32), ("output_mode", u8), ("reserved", u8 * 3), ("torque_b_nm", f64 * 3), ("commanded_nm", f64 * W), ("applied_nm", f64 * W), ("limit_flags", u8 * W), ("momentum_nms", f64 * W), ("speed_rad_s", f64 * W)])
SaturationWarning = _s("SaturationWarning", "edm::SaturationWarning::v1", [("stamp_ns", u64), ("margin", f64), ("time_to_saturation_s", f64), ("severity", u8), ("kind", u8), ("wheel", u8), ("reserved", u8 * 5)])
Event = _s("Event", "edm::Event::v2", [("stamp_ns", u64), ("sequence", u64), ("value", f64), ("code", u16), ("severity", u8), ("detail", u8), ("source", u8), ("reserved", u8 * 3)])
Health = _s("Health", "edm::Health::v1", [(n, u64) for n in "stamp_ns cycles period_ns last_exec_ns max_exec_ns cycle_slips commands_accepted".split()] + [("rejected_by_reason", u64 * 8), ("stale_cycles", u64), ("stale_events", u64), ("peers_seen", u32), ("peers_connected", u32), ("pid", u32), ("output_mode", u8), ("reserved", u8 * 3)])
SimState = _s("SimState", "edm::SimState::v2", [("stamp_ns", u64), ("step", u64), ("commands_accepted", u64), ("command_sequence", u64), ("sim_time_s", f64), ("lag_ns", i64), ("attitude_wxyz", f64 * 4), ("position_n_m", f64 * 3), ("velocity_b_m_s", f64 * 3), ("omega_b_rad_s", f64 * 3), ("dof", u32), ("wheel_count", u32), ("q", f64 * J), ("qd", f64 * J), ("wheel_speed_rad_s", f64 * W), ("wheel_momentum_nms", f64 * W), ("fuel_rotational_kg", f64), ("fuel_translational_kg", f64), ("linear_momentum_n", f64 * 3), ("angular_momentum_n", f64 * 3), ("kinetic_energy_j", f64)])
WheelTelemetry = _s("WheelTelemetry", "edm::WheelTelemetry::v1", [("stamp_ns", u64), ("wheel_count", u32), ("reserved", u32), ("speed_rad_s", f64 * W), ("momentum_nms", f64 * W)])
ModelInfoRequest = _s("ModelInfoRequest", "edm::ModelInfoRequest::v1", [("reserved", u64)])
ModelInfoResponse = _s("ModelInfoResponse", "edm::ModelInfoResponse::v1", [("period_ns", u64), ("pid", u32), ("dof", u32), ("wheel_count", u32), ("reserved", u32), ("model_name", u8 * 64), ("joint_names", (u8 * 64) * J), ("position_min", f64 * J), ("position_max", f64 * J), ("velocity_max", f64 * J), ("acceleration_max", f64 * J)])

class CommandRejection(enum.IntEnum):
    NON_FINITE = 0
    WRONG_DOF = 1
    POSITION_LIMIT = 2
    VELOCITY_LIMIT = 3
    ACCELERATION_LIMIT = 4
    DUPLICATE_SEQUENCE = 5
    OUT_OF_ORDER_SEQUENCE = 6
    DISCONTINUOUS = 7

class EventCode(enum.IntEnum):
    SERVICE_STARTED = 0
    COMMAND_REJECTED = 1
    COMMANDS_STALE = 2

def _qos(buffer, history=1):
    return {"buffer": buffer, "history": history, "max_publishers": 4, "max_subscribers": 16, "max_nodes": 32, "subscriber_max_borrowed_samples": 2, "safe_overflow": True}

STREAMS = {
    "joint_command": (JointCommand, _qos(32)),
    "disturbance_report": (DisturbanceReport, _qos(4)),
    "wheel_command": (WheelCommand, _qos(4)),
    "saturation_warning": (SaturationWarning, _qos(64, 8)),
    "event": (Event, _qos(64, 16)),
    "health": (Health, _qos(2)),
    "sim_state": (SimState, _qos(4)),
    "wheel_telemetry": (WheelTelemetry, _qos(4)),
}
STREAM_EVENT_IDS = {"sample": 0, "publisher_created": 1, "publisher_dropped": 2, "publisher_dead": 3}
RPCS = {"model_info": (ModelInfoRequest, ModelInfoResponse, {"max_clients": 16, "max_servers": 2, "max_nodes": 32, "max_active_requests_per_client": 4, "max_response_buffer_size": 4})}
RPC_SERVER_LISTENER_NAME = "edm-rpc-server"
RPC_CLIENT_LISTENER_NAME = "edm-rpc-client"
IPC_PREFIX = "edm_"
IPC_ROOT = "/tmp/edm-iceoryx2/"
MAX_ROOT_AND_PREFIX_LEN = 60
RPC_REQUEST_HEADER_TYPE_NAME = "u128"
class OutputMode(enum.IntEnum):
    FEEDFORWARD = 0
    SAFE_ZERO = 1
