//! The interface document: what `docs/interface.json` holds. Serialised in declaration
//! order; the markdown and the C header are rendered from a parsed copy of it.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The whole interface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interface {
    /// Always `edm-interface`.
    pub format: String,
    /// Version of this document's own structure (not of the messages).
    pub format_version: u32,
    /// How to regenerate the committed files.
    pub generated_by: String,
    /// How payload versions work.
    pub versioning: String,
    /// Byte order and encoding rules common to every payload.
    pub encoding: String,
    pub capacities: Vec<Constant>,
    pub iceoryx2: Iceoryx2Doc,
    pub topics: Vec<TopicDoc>,
    pub rpcs: Vec<RpcDoc>,
    pub messages: Vec<MessageDoc>,
    pub code_tables: Vec<CodeTableDoc>,
    pub bit_flags: Vec<CodeTableDoc>,
    pub rules: Vec<RuleDoc>,
}

/// A named number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constant {
    pub name: String,
    pub value: u64,
    pub meaning: String,
}

/// The iceoryx2 settings a client must share.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iceoryx2Doc {
    /// iceoryx2 release the pipeline is built with (wire compatibility is per release).
    pub version: String,
    /// `ipc` (inter-process) services.
    pub service_variant: String,
    /// The config file in the repository (compiled into the binaries).
    pub config_file: String,
    /// Environment variable naming another config file.
    pub config_file_env: String,
    /// `global.prefix`: starts every /dev/shm segment and file of the domain.
    pub prefix: String,
    pub prefix_env: String,
    pub prefix_option: String,
    /// `global.root-path`: directory of iceoryx2's files and sockets (not iceoryx2's default).
    pub root_path: String,
    pub root_path_env: String,
    pub root_path_option: String,
    /// Longest accepted root path + prefix (bytes): unix socket paths must fit.
    pub max_root_and_prefix_len: u64,
    /// Service names: `edm/<namespace>/<topic>`.
    pub service_name_pattern: String,
    pub namespace_option: String,
    pub namespace_default: String,
    /// Where iceoryx2 puts shared memory, and the suffix of the node counter it keeps there.
    pub shm_dir: String,
    pub global_mgmt_suffix: String,
}

/// A payload's user header (`()` on streams, the listener id on RPC requests).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeaderDoc {
    pub rust_type: String,
    /// iceoryx2 type name to declare.
    pub type_name: String,
    pub size: u64,
    pub align: u64,
    pub meaning: String,
}

/// The publish-subscribe QoS every end of a stream uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamQosDoc {
    /// The service's deepest subscriber queue (a recorder asks for it).
    pub subscriber_max_buffer_size: u64,
    /// The queue an ordinary subscriber asks for (`buffer_size`), at most the above.
    pub subscriber_buffer_size: u64,
    pub history_size: u64,
    pub max_publishers: u64,
    pub max_subscribers: u64,
    pub max_nodes: u64,
    pub subscriber_max_borrowed_samples: u64,
    pub publisher_max_loaned_samples: u64,
    pub enable_safe_overflow: bool,
}

/// One event id and what it means.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventIdDoc {
    pub id: u64,
    pub name: String,
    pub meaning: String,
}

/// The event service beside a stream or RPC (same name, event pattern).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventServiceDoc {
    pub service_name: String,
    pub max_notifiers: u64,
    pub max_listeners: u64,
    pub max_nodes: u64,
    pub event_id_max_value: u64,
    /// Deadline (ns) between two notifications; null: none.
    pub deadline_ns: Option<u64>,
    pub notifier_created_event: Option<u64>,
    pub notifier_dropped_event: Option<u64>,
    pub notifier_dead_event: Option<u64>,
    pub event_ids: Vec<EventIdDoc>,
}

/// One publish-subscribe stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicDoc {
    pub topic: String,
    /// With `{namespace}` for the `--prefix` value.
    pub service_name: String,
    pub payload: String,
    pub payload_type_name: String,
    pub user_header: HeaderDoc,
    pub producers: String,
    pub consumers: String,
    pub qos_reason: String,
    pub qos: StreamQosDoc,
    pub event_service: EventServiceDoc,
}

/// The request-response QoS every end of an RPC uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RpcQosDoc {
    pub max_clients: u64,
    pub max_servers: u64,
    pub max_nodes: u64,
    pub max_active_requests_per_client: u64,
    pub max_response_buffer_size: u64,
    pub max_loaned_requests: u64,
    pub max_borrowed_responses_per_pending_response: u64,
    pub enable_safe_overflow_for_requests: bool,
    pub enable_safe_overflow_for_responses: bool,
    pub enable_fire_and_forget_requests: bool,
}

/// One request-response service.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RpcDoc {
    pub rpc: String,
    pub service_name: String,
    pub request: String,
    pub request_type_name: String,
    pub response: String,
    pub response_type_name: String,
    pub request_user_header: HeaderDoc,
    pub response_user_header: HeaderDoc,
    pub server: String,
    /// How often the server looks for requests (ns); null: it is woken by the notification.
    pub server_poll_period_ns: Option<u64>,
    pub server_listener_name: String,
    pub client_listener_name: String,
    pub qos: RpcQosDoc,
    pub event_service: EventServiceDoc,
}

/// One field of a payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldDoc {
    pub name: String,
    pub offset: u64,
    pub size: u64,
    /// `u8`, `u16`, `u32`, `u64`, `i64`, `f64`.
    pub element: String,
    /// Array dimensions, outermost first; empty: a scalar.
    pub shape: Vec<u64>,
    pub unit: String,
    pub frame: String,
    pub meaning: String,
    /// The code table (or bit-flag table) whose values it carries.
    pub codes: Option<String>,
    /// The field giving the number of valid entries of the first dimension.
    pub count: Option<String>,
    /// `plain`, `utf8_zero_padded` or `reserved`.
    pub encoding: String,
}

/// One payload type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MessageDoc {
    pub name: String,
    pub type_name: String,
    pub size: u64,
    pub align: u64,
    pub meaning: String,
    pub fields: Vec<FieldDoc>,
    /// JSON Schema (draft 2020-12) of the message as JSON.
    pub json_schema: Value,
}

/// One value of a code or bit-flag table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CodeValueDoc {
    pub name: String,
    pub code: u64,
}

/// Integer codes (or bits) as they travel in messages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CodeTableDoc {
    pub name: String,
    pub repr: String,
    pub meaning: String,
    pub values: Vec<CodeValueDoc>,
}

/// A rule a client must follow.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleDoc {
    pub id: String,
    pub title: String,
    pub text: String,
}
