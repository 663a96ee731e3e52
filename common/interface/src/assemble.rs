//! Builds the [`Interface`] from the code: message descriptions from `edm-msgs`, QoS from
//! `edm-bus` (`Message::stream_settings`) and `edm-ipc` (`RpcSettings`, event ids, the
//! embedded iceoryx2 config), service timings from the disturbance service's built-in
//! configuration.

use core::mem::{align_of, size_of};

use edm_bus::Message;
use edm_ipc::stream::event_ids;
use edm_ipc::{IpcSettings, RpcSettings, StreamSettings, ZeroCopySend};
use edm_msgs::describe::{CodeTable, MessageDesc, all_messages, code_tables};
use edm_msgs::{
    DisturbanceReport, Event, Health, JointCommand, ModelInfoRequest, ModelInfoResponse,
    PlanRequest, PlanResponse, SaturationWarning, SimState, Topic, WheelCommand, WheelTelemetry,
};

use crate::model::*;
use crate::rules::{Timings, rules};
use crate::schema::json_schema;
use crate::{InterfaceError, STREAM_MAX_BORROWED_SAMPLES, STREAM_SAFE_OVERFLOW};

/// The namespace placeholder in service names.
pub const NAMESPACE: &str = "{namespace}";

/// `edm/{namespace}/<topic>`.
fn service_name(topic: Topic) -> String {
    format!("edm/{NAMESPACE}/{}", topic.suffix())
}

fn header<T: ZeroCopySend>(rust_type: &str, meaning: &str) -> HeaderDoc {
    HeaderDoc {
        rust_type: rust_type.to_owned(),
        // SAFETY: type_name only returns a literal (for primitives `core::any::type_name`).
        type_name: unsafe { <T as ZeroCopySend>::type_name() }.to_owned(),
        size: size_of::<T>() as u64,
        align: align_of::<T>() as u64,
        meaning: meaning.to_owned(),
    }
}

fn stream_event_service(topic: Topic, s: &StreamSettings, ipc: &IpcSettings) -> EventServiceDoc {
    let id = |e: iceoryx2_event_id::EventId| e.as_value() as u64;
    EventServiceDoc {
        service_name: service_name(topic),
        max_notifiers: s.max_publishers as u64,
        max_listeners: s.max_subscribers as u64,
        max_nodes: s.max_nodes as u64,
        event_id_max_value: ipc.config().defaults.event.event_id_max_value as u64,
        deadline_ns: s.deadline.map(|d| d.as_nanos() as u64),
        notifier_created_event: Some(id(event_ids::PUBLISHER_CREATED)),
        notifier_dropped_event: Some(id(event_ids::PUBLISHER_DROPPED)),
        notifier_dead_event: Some(id(event_ids::PUBLISHER_DEAD)),
        event_ids: vec![
            EventIdDoc {
                id: id(event_ids::SAMPLE),
                name: "sample".into(),
                meaning: "a publisher sent a new sample: every publisher notifies it after \
                          each send"
                    .into(),
            },
            EventIdDoc {
                id: id(event_ids::PUBLISHER_CREATED),
                name: "publisher_created".into(),
                meaning: "a notifier (publisher) was created; iceoryx2 sends it itself".into(),
            },
            EventIdDoc {
                id: id(event_ids::PUBLISHER_DROPPED),
                name: "publisher_dropped".into(),
                meaning: "a notifier (publisher) was dropped; iceoryx2 sends it itself".into(),
            },
            EventIdDoc {
                id: id(event_ids::PUBLISHER_DEAD),
                name: "publisher_dead".into(),
                meaning: "a notifier's process was found dead and cleaned up".into(),
            },
        ],
    }
}

fn topic<T: Message>(
    producers: &str,
    consumers: &str,
    qos_reason: &str,
    ipc: &IpcSettings,
) -> TopicDoc {
    let s = T::stream_settings();
    let payload = all_messages()
        .into_iter()
        // SAFETY: type_name only returns the literal of the `#[type_name]` attribute.
        .find(|m| m.type_name == unsafe { <T as ZeroCopySend>::type_name() })
        .map_or_else(String::new, |m| m.name.to_owned());
    TopicDoc {
        topic: T::TOPIC.suffix().to_owned(),
        service_name: service_name(T::TOPIC),
        payload,
        // SAFETY: as above.
        payload_type_name: unsafe { <T as ZeroCopySend>::type_name() }.to_owned(),
        user_header: header::<()>("()", "none (zero bytes)"),
        producers: producers.to_owned(),
        consumers: consumers.to_owned(),
        qos_reason: qos_reason.to_owned(),
        qos: StreamQosDoc {
            subscriber_max_buffer_size: s.max_buffer.max(s.buffer) as u64,
            subscriber_buffer_size: s.buffer as u64,
            history_size: s.history as u64,
            max_publishers: s.max_publishers as u64,
            max_subscribers: s.max_subscribers as u64,
            max_nodes: s.max_nodes as u64,
            subscriber_max_borrowed_samples: STREAM_MAX_BORROWED_SAMPLES as u64,
            publisher_max_loaned_samples: ipc
                .config()
                .defaults
                .publish_subscribe
                .publisher_max_loaned_samples as u64,
            enable_safe_overflow: STREAM_SAFE_OVERFLOW,
        },
        event_service: stream_event_service(T::TOPIC, &s, ipc),
    }
}

fn topics(ipc: &IpcSettings) -> Vec<TopicDoc> {
    const LATEST: &str = "latest value wins: a full queue drops its oldest sample";
    vec![
        topic::<JointCommand>(
            "commanders: edm command, edm-planner, any client",
            "edm-disturbance, edm-sim",
            "every command is validated (sequence checks), so several may queue between two \
             cycles of the consumer",
            ipc,
        ),
        topic::<DisturbanceReport>("edm-disturbance", "monitors, edm-planner", LATEST, ipc),
        topic::<WheelCommand>("edm-disturbance", "edm-sim, wheel hardware", LATEST, ipc),
        topic::<SaturationWarning>(
            "edm-disturbance",
            "monitors",
            "none may be lost between a monitor's reads; a late monitor gets the history",
            ipc,
        ),
        topic::<Event>(
            "every process",
            "monitors",
            "none may be lost between a monitor's reads; a late monitor gets the history",
            ipc,
        ),
        topic::<Health>("edm-disturbance", "monitors, edm status", LATEST, ipc),
        topic::<SimState>("edm-sim", "monitors", LATEST, ipc),
        topic::<WheelTelemetry>("edm-sim, wheel hardware", "edm-disturbance", LATEST, ipc),
    ]
}

fn rpc<Req: ZeroCopySend, Resp: ZeroCopySend>(
    topic: Topic,
    server: &str,
    poll_period_ns: Option<u64>,
    ipc: &IpcSettings,
) -> RpcDoc {
    let s = RpcSettings::default();
    let rr = &ipc.config().defaults.request_response;
    let name_of = |type_name: &str| {
        all_messages()
            .into_iter()
            .find(|m| m.type_name == type_name)
            .map_or_else(String::new, |m| m.name.to_owned())
    };
    // SAFETY: type_name only returns the literal of the `#[type_name]` attribute.
    let (req_name, resp_name) = unsafe {
        (
            <Req as ZeroCopySend>::type_name(),
            <Resp as ZeroCopySend>::type_name(),
        )
    };
    let ports = (s.max_clients + s.max_servers) as u64;
    RpcDoc {
        rpc: topic.suffix().to_owned(),
        service_name: service_name(topic),
        request: name_of(req_name),
        request_type_name: req_name.to_owned(),
        response: name_of(resp_name),
        response_type_name: resp_name.to_owned(),
        request_user_header: header::<u128>(
            "u128",
            "the id of the client's listener (iceoryx2 Listener::id().value()): the server \
             wakes only that listener when it answered",
        ),
        response_user_header: header::<()>("()", "none (zero bytes)"),
        server: server.to_owned(),
        server_poll_period_ns: poll_period_ns,
        server_listener_name: edm_ipc::rpc::SERVER_LISTENER_NAME.to_owned(),
        client_listener_name: edm_ipc::rpc::CLIENT_LISTENER_NAME.to_owned(),
        qos: RpcQosDoc {
            max_clients: s.max_clients as u64,
            max_servers: s.max_servers as u64,
            max_nodes: s.max_nodes as u64,
            max_active_requests_per_client: s.max_active_requests_per_client as u64,
            max_response_buffer_size: s.max_response_buffer as u64,
            max_loaned_requests: rr.max_loaned_requests as u64,
            max_borrowed_responses_per_pending_response: rr
                .max_borrowed_responses_per_pending_response
                as u64,
            enable_safe_overflow_for_requests: rr.enable_safe_overflow_for_requests,
            enable_safe_overflow_for_responses: rr.enable_safe_overflow_for_responses,
            enable_fire_and_forget_requests: rr.enable_fire_and_forget_requests,
        },
        event_service: EventServiceDoc {
            service_name: service_name(topic),
            max_notifiers: ports,
            max_listeners: ports,
            max_nodes: s.max_nodes as u64,
            event_id_max_value: ipc.config().defaults.event.event_id_max_value as u64,
            deadline_ns: None,
            notifier_created_event: None,
            notifier_dropped_event: None,
            notifier_dead_event: None,
            event_ids: vec![EventIdDoc {
                id: 0,
                name: "wake".into(),
                meaning: "any id: servers and clients only count wake-ups (the pipeline sends \
                          iceoryx2's default id 0)"
                    .into(),
            }],
        },
    }
}

fn message_doc(m: &MessageDesc) -> MessageDoc {
    MessageDoc {
        name: m.name.to_owned(),
        type_name: m.type_name.to_owned(),
        size: m.size as u64,
        align: m.align as u64,
        meaning: m.meaning.to_owned(),
        fields: m
            .fields
            .iter()
            .map(|f| FieldDoc {
                name: f.name.to_owned(),
                offset: f.offset as u64,
                size: f.size as u64,
                element: f.element.name().to_owned(),
                shape: f.shape.iter().map(|&d| d as u64).collect(),
                unit: f.unit.to_owned(),
                frame: f.frame.to_owned(),
                meaning: f.meaning.to_owned(),
                codes: f.codes.map(str::to_owned),
                count: f.count.map(str::to_owned),
                encoding: f.encoding.name().to_owned(),
            })
            .collect(),
        json_schema: json_schema(m),
    }
}

fn code_table_doc(t: &CodeTable) -> CodeTableDoc {
    CodeTableDoc {
        name: t.name.to_owned(),
        repr: t.repr.name().to_owned(),
        meaning: t.meaning.to_owned(),
        values: t
            .values
            .iter()
            .map(|v| CodeValueDoc {
                name: v.name.clone(),
                code: v.code,
            })
            .collect(),
    }
}

fn limit_flags() -> CodeTableDoc {
    use edm_wheels::LimitFlags;
    let bit = |name: &str, f: LimitFlags| CodeValueDoc {
        name: name.to_owned(),
        code: u64::from(f.0),
    };
    CodeTableDoc {
        name: "LimitFlags".into(),
        repr: "u8".into(),
        meaning: "bits of WheelCommand.limit_flags: which wheel limits acted (0: none)".into(),
        values: vec![
            bit("torque", LimitFlags::TORQUE),
            bit("minimum_torque", LimitFlags::MINIMUM_TORQUE),
            bit("power", LimitFlags::POWER),
            bit("speed", LimitFlags::SPEED),
        ],
    }
}

fn capacities() -> Vec<Constant> {
    let c = |name: &str, value: usize, meaning: &str| Constant {
        name: name.to_owned(),
        value: value as u64,
        meaning: meaning.to_owned(),
    };
    vec![
        c(
            "MAX_JOINTS",
            edm_msgs::MAX_JOINTS,
            "joint capacity of every message",
        ),
        c(
            "MAX_WHEELS",
            edm_msgs::MAX_WHEELS,
            "wheel capacity of every message",
        ),
        c(
            "NAME_BYTES",
            edm_msgs::NAME_BYTES,
            "bytes of a fixed-size name (UTF-8, zero padded)",
        ),
        c(
            "PLAN_WAYPOINTS",
            edm_msgs::PLAN_WAYPOINTS,
            "waypoints a PlanResponse carries",
        ),
        c(
            "PLAN_NOTE_BYTES",
            edm_msgs::PLAN_NOTE_BYTES,
            "bytes of a PlanResponse note (UTF-8, zero padded)",
        ),
        c(
            "REJECTION_REASONS",
            edm_msgs::codes::REJECTION_REASONS,
            "CommandRejection codes in use (Health.rejected_by_reason has room for 8)",
        ),
    ]
}

fn iceoryx2_doc(ipc: &IpcSettings) -> Iceoryx2Doc {
    Iceoryx2Doc {
        version: "0.10".into(),
        service_variant: "ipc".into(),
        config_file: "configs/iceoryx2.toml".into(),
        config_file_env: edm_ipc::settings::ENV_CONFIG_FILE.into(),
        prefix: ipc.prefix().to_owned(),
        prefix_env: edm_ipc::settings::ENV_PREFIX.into(),
        prefix_option: "--ipc-prefix".into(),
        root_path: ipc.root_path().display().to_string(),
        root_path_env: edm_ipc::settings::ENV_ROOT_PATH.into(),
        root_path_option: "--ipc-root".into(),
        max_root_and_prefix_len: edm_ipc::settings::MAX_ROOT_AND_PREFIX_LEN as u64,
        service_name_pattern: format!("edm/{NAMESPACE}/<topic>"),
        namespace_option: "--prefix".into(),
        namespace_default: crate::DEFAULT_NAMESPACE.into(),
        shm_dir: edm_ipc::cleanup::SHM_DIR.into(),
        global_mgmt_suffix: edm_ipc::cleanup::GLOBAL_MGMT_SUFFIX.into(),
    }
}

/// The whole interface, from the code.
pub fn interface() -> Result<Interface, InterfaceError> {
    let ipc = IpcSettings::embedded()?;
    let service = edm_disturbance::ServiceConfig::builtin()?;
    let l = &service.loop_settings;
    let timings = Timings {
        stale_timeout_ns: l.stale_timeout_ns,
        stale_from_stamp: l.stale_from_stamp,
        event_min_interval_ns: l.event_min_interval_ns,
        housekeeping_interval_ns: l.housekeeping_interval_ns,
        health_period_ns: l.health_period_ns,
        keep_warm_ns: l.keep_warm_ns,
    };
    let streams = topics(&ipc);
    let rpcs = vec![
        rpc::<ModelInfoRequest, ModelInfoResponse>(
            Topic::ModelInfo,
            "edm-disturbance (polls for requests every housekeeping interval, in every loop mode)",
            Some(l.housekeeping_interval_ns),
            &ipc,
        ),
        rpc::<PlanRequest, PlanResponse>(
            Topic::Plan,
            "edm-planner (sleeps in a WaitSet, woken by the client's notification)",
            None,
            &ipc,
        ),
    ];
    let messages: Vec<MessageDoc> = all_messages().iter().map(message_doc).collect();
    Ok(Interface {
        format: "edm-interface".into(),
        format_version: crate::FORMAT_VERSION,
        generated_by: crate::REGENERATE.into(),
        versioning: "Every payload's iceoryx2 type name is edm::<Type>::v<N>. Any change of a \
                     payload's layout (a field added, removed, retyped or moved, a capacity \
                     changed) bumps N, so old and new peers refuse to connect (iceoryx2 \
                     compares type name, size and alignment) instead of misreading each other. \
                     Meanings, units and code tables may grow without a bump: unknown codes \
                     must be treated as unknown, never as an error. format_version counts \
                     changes of this document's own structure."
            .into(),
        encoding: "Payloads are the host's bytes (#[repr(C)], little-endian on x86_64 and \
                   aarch64), without implicit padding: the fields below tile every payload. \
                   Arrays have fixed capacity; a count field gives the valid entries of the \
                   first dimension, the rest are zero. Codes travel as integers; booleans as \
                   u8 0/1. In JSON (the schemas), arrays are written full (capacity length, \
                   not trimmed), u64/i64 as JSON integers, non-finite f64 as the strings \
                   \"NaN\", \"Infinity\", \"-Infinity\", zero-padded UTF-8 fields as strings."
            .into(),
        capacities: capacities(),
        iceoryx2: iceoryx2_doc(&ipc),
        rules: rules(&timings, &streams, &rpcs, &iceoryx2_doc(&ipc)),
        topics: streams,
        rpcs,
        messages,
        code_tables: code_tables().iter().map(code_table_doc).collect(),
        bit_flags: vec![limit_flags()],
    })
}

mod iceoryx2_event_id {
    pub use edm_ipc::iceoryx2::prelude::EventId;
}
