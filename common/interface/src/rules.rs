//! The rules a client must follow, as text built from the numbers in the code.

use edm_ipc::stream::event_ids;

use crate::model::{Iceoryx2Doc, RpcDoc, RuleDoc, TopicDoc};

/// The disturbance service's timings (from its built-in configuration).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timings {
    pub stale_timeout_ns: u64,
    /// The stale timeout also counts from the newest command's stamp.
    pub stale_from_stamp: bool,
    pub event_min_interval_ns: u64,
    pub housekeeping_interval_ns: u64,
    pub health_period_ns: u64,
    /// Busy-poll mode: idle time after which the service rehearses its last computation (ns;
    /// 0: never).
    pub keep_warm_ns: u64,
}

fn ms(ns: u64) -> String {
    let ms = ns as f64 / 1e6;
    if ms.fract() == 0.0 {
        format!("{ms:.0} ms")
    } else {
        format!("{ms} ms")
    }
}

fn rule(id: &str, title: &str, text: String) -> RuleDoc {
    RuleDoc {
        id: id.to_owned(),
        title: title.to_owned(),
        text,
    }
}

/// Every rule, in the order a client author needs them.
pub fn rules(t: &Timings, topics: &[TopicDoc], rpcs: &[RpcDoc], ipc: &Iceoryx2Doc) -> Vec<RuleDoc> {
    let sample_id = topics
        .first()
        .and_then(|x| x.event_ids_sample())
        .unwrap_or_default();
    let command = topics
        .iter()
        .find(|x| x.topic == "joint_command")
        .map_or_else(String::new, |x| x.service_name.clone());
    let poll = rpcs
        .iter()
        .filter_map(|r| {
            r.server_poll_period_ns
                .map(|p| format!("{} every {}", r.rpc, ms(p)))
        })
        .collect::<Vec<_>>()
        .join(", ");
    let header = rpcs
        .first()
        .map(|r| {
            format!(
                "{} ({} bytes, alignment {}, iceoryx2 type name \"{}\")",
                r.request_user_header.rust_type,
                r.request_user_header.size,
                r.request_user_header.align,
                r.request_user_header.type_name
            )
        })
        .unwrap_or_default();
    let (server_listener, client_listener) =
        rpcs.first().map_or((String::new(), String::new()), |r| {
            (
                r.server_listener_name.clone(),
                r.client_listener_name.clone(),
            )
        });
    vec![
        rule(
            "settings",
            "Join the pipeline's iceoryx2 domain",
            format!(
                "Use iceoryx2 {} `{}` services with the pipeline's config: global.prefix \
                 \"{}\" and global.root-path \"{}\" (not iceoryx2's defaults). The easiest is to \
                 load {} (iceoryx2 Config from_file). A domain moved with {} / {} (or the \
                 environment variables {} / {}) must be joined with the same values; root path \
                 plus prefix must not exceed {} bytes.",
                ipc.version,
                ipc.service_variant,
                ipc.prefix,
                ipc.root_path,
                ipc.config_file,
                ipc.prefix_option,
                ipc.root_path_option,
                ipc.prefix_env,
                ipc.root_path_env,
                ipc.max_root_and_prefix_len
            ),
        ),
        rule(
            "iox2",
            "Inspecting the pipeline with iceoryx2's CLI (iox2)",
            format!(
                "iox2 (crate iceoryx2-cli {v}: cargo install iceoryx2-cli --version {v}.0) has no \
                 option or environment variable for its config: it reads config/iceoryx2.toml \
                 below the working directory, then ~/.config/iceoryx2/iceoryx2.toml, then \
                 /etc/iceoryx2/iceoryx2.toml, and otherwise iceoryx2's defaults (another \
                 domain: it lists nothing). Run it from a directory that holds the pipeline's \
                 config as config/iceoryx2.toml (from the repository root): mkdir -p \
                 /tmp/edm-iox2/config && cp {cfg} \
                 /tmp/edm-iox2/config/iceoryx2.toml && cd /tmp/edm-iox2 && iox2 service list \
                 (likewise iox2 node list, iox2 service details edm/{ns}/health). For a domain \
                 moved with {po} / {ro}, set global.prefix and global.root-path in that copy to \
                 the same values. Listing and details only read the domain (no node is \
                 created).",
                v = ipc.version,
                cfg = ipc.config_file,
                ns = ipc.namespace_default,
                po = ipc.prefix_option,
                ro = ipc.root_path_option,
            ),
        ),
        rule(
            "two_prefixes",
            "Two different prefixes",
            format!(
                "{} NS is the topic namespace inside service names ({}, default \"{}\"): it \
                 separates pipelines in one domain. {} is iceoryx2's file prefix \
                 (global.prefix, default \"{}\"): it separates domains in {} and under the \
                 root path. They are unrelated; a client needs both.",
                ipc.namespace_option,
                ipc.service_name_pattern,
                ipc.namespace_default,
                ipc.prefix_option,
                ipc.prefix,
                ipc.shm_dir
            ),
        ),
        rule(
            "twin_service",
            "A wrong root path or prefix fails silently",
            "Services are opened with open_or_create. A client with another root path or \
             prefix (for instance iceoryx2's defaults) does not find the pipeline's services \
             and creates its own: a disconnected twin that never receives anything and \
             reports no error. Check that the service you opened has a publisher \
             (number_of_publishers > 0) or that the Health stream ticks."
                .to_owned(),
        ),
        rule(
            "qos",
            "Open every service with the documented QoS",
            format!(
                "Open or create each publish-subscribe, event and request-response service \
                 with exactly the numbers listed for it (buffer, history, publishers, \
                 subscribers, nodes, borrowed samples, safe overflow; notifiers, listeners, \
                 event ids). The pipeline's processes open a stream that a client created \
                 first with other numbers as it is, if it serves them: safe overflow {}; one \
                 free publisher or subscriber slot; at least {} borrowed samples for a \
                 subscriber (which then uses the service's buffer if that is smaller); one \
                 notifier or listener; lifecycle event ids {}, {}, {} (created, dropped, dead) \
                 or none; the stream's deadline if it has one. Otherwise they refuse to start \
                 with a message naming the setting, its value and the need. Smaller numbers \
                 still limit the pipeline (fewer monitors, shorter queues): prefer the \
                 documented ones.",
                edm_ipc::SAFE_OVERFLOW,
                edm_ipc::SUBSCRIBER_MAX_BORROWED_SAMPLES,
                event_ids::PUBLISHER_CREATED.as_value(),
                event_ids::PUBLISHER_DROPPED.as_value(),
                event_ids::PUBLISHER_DEAD.as_value(),
            ),
        ),
        rule(
            "wake_up",
            "Notify after every publish",
            format!(
                "Each stream S has an event service of the same name S (services are keyed by \
                 name and pattern). After sending a sample, notify it with event id {sample_id}. \
                 In on-command mode the disturbance service computes only when woken: a command \
                 on {command} sent without the notification waits until the stale step, up to \
                 the stale timeout ({}). Consumers may sleep on the event service's listener; \
                 a consumer that reads on its own timer should create no listener (the \
                 recorder does not): every listener the producer finds drained costs its \
                 publish a system call.",
                ms(t.stale_timeout_ns)
            ),
        ),
        rule(
            "sequence",
            "Sequence numbers",
            "JointCommand.sequence must increase strictly per commander, for the commander's \
             whole life: a repeat is rejected as duplicate_sequence, a smaller value as \
             out_of_order_sequence (a rejected command does not advance it). A pause, also \
             one longer than the stale timeout, does not reset it. The service forgets the \
             last sequence only when a commander leaves or dies (its publisher is dropped or \
             found dead); then the next commander may start from any value."
                .to_owned(),
        ),
        rule(
            "stale",
            "Stale commands give the safe output",
            format!(
                "No accepted command for {}{}: the service switches to the safe output \
                 (output_mode safe_zero, zero feedforward torque), counts it in \
                 Health.stale_events and stale_cycles and publishes commands_stale (its value: \
                 the age in s); the next accepted command that is itself fresh resumes \
                 (commands_resumed). A commander must publish at least every {}{}.",
                ms(t.stale_timeout_ns),
                if t.stale_from_stamp {
                    ", or the newest accepted command's stamp_ns older than that on the \
                     service's CLOCK_MONOTONIC (so no feedforward torque comes from a command \
                     stamped longer ago, however late it was delivered)"
                } else {
                    ""
                },
                ms(t.stale_timeout_ns),
                if t.stale_from_stamp {
                    ", stamping with CLOCK_MONOTONIC of the service's host (a commander on \
                     another clock needs loop.stale_from_stamp = false)"
                } else {
                    ""
                }
            ),
        ),
        rule(
            "events_rate_limited",
            "Events are rate-limited; Health counters are reliable",
            format!(
                "The same event kind (code and detail, e.g. command_rejected for one reason) is \
                 published at most once per {}; its value carries the occurrences it stands \
                 for. Health (every {}) counts every acceptance, rejection by reason, failed \
                 computation (commands_failed), stale cycle and slip: use its counters, not \
                 event counts, to account for commands.",
                ms(t.event_min_interval_ns),
                ms(t.health_period_ns)
            ),
        ),
        rule(
            "rpc",
            "Request-response with wake-ups",
            format!(
                "RPC X is the request-response service X plus the event service of the same \
                 name X. The request user header is a {header}: set it to the id of a listener \
                 you create on the event service with the port name \"{client_listener}\". \
                 After sending a request, notify the listeners named \"{server_listener}\"; \
                 the server answers and notifies your listener only. Servers that poll: \
                 {poll}; the others sleep until notified."
            ),
        ),
        rule(
            "latency",
            "For the lowest command → report latency (advice)",
            format!(
                "Run edm-disturbance --mode busy-poll on a core of its own: it spins on \
                 joint_command and computes as soon as a command is there{warm}. On the \
                 commander's side, on another core: spin on the disturbance_report \
                 subscriber instead of sleeping on its listener, and loan the next command's \
                 sample right after each send and write it then (iceoryx2 loan_uninit; keep \
                 the sample until the next send), so that a send finds its slot loaned and \
                 in the core's cache. Measured on a 2-vCPU VM: a median of 3–4 µs command → \
                 report at 1 kHz, against 10–12 µs for the same computation behind a Unix \
                 datagram socket (BENCHMARKS.md §3b).",
                warm = if t.keep_warm_ns > 0 {
                    format!(
                        "; idle for {} µs, it rehearses its last computation (no output \
                         changes) so that the next one runs warm (loop.keep_warm_us)",
                        t.keep_warm_ns as f64 * 1e-3
                    )
                } else {
                    String::new()
                }
            ),
        ),
        rule(
            "cleanup",
            "Leave no shared memory behind",
            format!(
                "iceoryx2 keeps a node counter in {}/<prefix>…{} after the last node of a \
                 domain is gone, on purpose. The pipeline's processes remove it when they are \
                 the last node to leave; a non-Rust client that outlives the services leaves \
                 it behind. When your process is the last of the domain (list the nodes \
                 first), remove the files of {} that start with the prefix and end in {}.",
                ipc.shm_dir, ipc.global_mgmt_suffix, ipc.shm_dir, ipc.global_mgmt_suffix
            ),
        ),
    ]
}

impl TopicDoc {
    fn event_ids_sample(&self) -> Option<u64> {
        self.event_service
            .event_ids
            .iter()
            .find(|e| e.name == "sample")
            .map(|e| e.id)
    }
}
