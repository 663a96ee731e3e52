//! `edm-link`: the pipeline across hosts over iceoryx2 0.10's link tunnel on Zenoh.
//!
//! One `edm-link` runs in each host's iceoryx2 domain. It is our own thin process on the
//! upstream library (not the upstream `iox2-link-tunnel-zenoh` binary), because that binary
//! joins only iceoryx2's global config (it cannot be pointed at our prefix and root path),
//! bridges every service unless given patterns, polls by default, and knows nothing of the
//! pipeline's conventions. This one:
//!
//! * joins the pipeline like every other process, through the service shell
//!   ([`edm_service::Shell`]: `--prefix`, `--ipc-prefix`, `--ipc-root`, our iceoryx2
//!   config, start-up dead-node cleanup, the dead-node janitor, one link per pipeline and
//!   domain, SIGINT/SIGTERM end it with exit code 0 and nothing left in `/dev/shm`);
//! * bridges exactly the pipeline's streams `edm/<prefix>/<topic>` (each name stands for the
//!   publish-subscribe service and its wake-up event service); not the request-response
//!   services (`model_info`, `plan`: the tunnel does not carry request-response, and their
//!   wake-up event services would only cross in vain) and not the role claims
//!   (`edm/<prefix>/instance/…`: those are per domain);
//! * opens every stream with the documented QoS before the tunnel sees it, so a stream that
//!   exists only on the far side is mirrored here with the pipeline's numbers, not iceoryx2's
//!   defaults (the tunnel mirrors with the config's defaults);
//! * is woken by new data: local publishes through the streams' event services, the
//!   peers' frames through the tunnel's wake-up (the Zenoh carrier is reactive); a
//!   propagation pass at least every `--poll-ms` (10 ms) bounds the wake-ups the tunnel
//!   loses (measured, BENCHMARKS.md §8), and a discovery tick (`--discovery-ms`, 1 s) finds
//!   services that come and go;
//! * notifies a stream again after publishing its relayed samples (see [`Renotifiers`]);
//! * connects to Zenoh peers given on the command line (`--listen`, `--connect`, e.g.
//!   `tcp/10.0.0.2:7447`) or in a Zenoh config file (`--zenoh-config`), with multicast
//!   scouting off unless `--multicast-scouting` asks for it.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::Parser;
use edm_bus::Bus;
use edm_ipc::iceoryx2::node::{Node, NodeBuilder};
use edm_ipc::iceoryx2::port::event_id::EventId;
use edm_ipc::iceoryx2::port::notifier::Notifier;
use edm_ipc::iceoryx2::prelude::ServiceName;
use edm_ipc::iceoryx2::service::ipc;
use edm_ipc::{CallbackProgression, StreamSubscriber, shutdown_requested};
use edm_msgs::{
    DisturbanceReport, Event, Health, JointCommand, Occurrence, SaturationWarning, SimState, Topic,
    Topics, WheelCommand, WheelTelemetry,
};
use edm_os::PeriodicTimer;
use edm_service::{LoopWaitSet, PipelineArgs, ServiceLoop, Shell};
use iceoryx2_integrations_zenoh_link_carrier::ZenohCarrier;
use iceoryx2_link::Link;
use iceoryx2_link_tunnel::Tunnel;

/// The link of one host: the tunnel over Zenoh, on its own iceoryx2 node.
pub type ZenohLink = Link<ipc::Service, Tunnel<ZenohCarrier>>;

/// The node name (and role) of the link in its domain.
pub const NODE_NAME: &str = "edm-link";

/// The streams that cross: every publish-subscribe topic of the pipeline (with its event
/// service), none of the request-response services.
pub const BRIDGED: [Topic; 8] = [
    Topic::JointCommand,
    Topic::DisturbanceReport,
    Topic::WheelCommand,
    Topic::SaturationWarning,
    Topic::Event,
    Topic::Health,
    Topic::SimState,
    Topic::WheelTelemetry,
];

/// Bridges one pipeline's topics to the `edm-link` of other hosts over Zenoh (iceoryx2's
/// link tunnel). Run one per host and pipeline; the topics `edm/<prefix>/…` and their
/// wake-up events cross, the request-response services (model_info, plan) do not. Ends on
/// SIGINT/SIGTERM (exit 0). See docs/DEPLOYMENT.md.
#[derive(Debug, Clone, Parser)]
#[command(name = "edm-link", version, about, long_about)]
pub struct LinkArgs {
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// Zenoh endpoint to listen on (repeatable), e.g. tcp/0.0.0.0:7447 or tls/host:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Zenoh endpoint of a peer to connect to (repeatable), e.g. tcp/10.0.0.2:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh config file (JSON5): TLS, access control, more endpoints. --listen and
    /// --connect add to its endpoints; its multicast scouting is turned off unless
    /// --multicast-scouting is given.
    #[arg(long, value_name = "PATH")]
    pub zenoh_config: Option<PathBuf>,
    /// Find peers by UDP multicast scouting (off by default: name the peers).
    #[arg(long)]
    pub multicast_scouting: bool,
    /// How often the link looks for services that came or went (ms). A pass lists the whole
    /// iceoryx2 domain and relays nothing meanwhile (≈ 10–25 ms measured, BENCHMARKS.md §8);
    /// the pipeline's streams are opened at start and stay bridged, and Zenoh finds peers
    /// that come back by itself, so a pass is rarely needed.
    #[arg(long, default_value_t = 1000, value_name = "MS")]
    pub discovery_ms: u64,
    /// A propagation pass at least this often (ms), besides the data wake-ups: it bounds
    /// the delay of a wake-up the tunnel loses (seen in the two-domain test: without it,
    /// about one lockstep step in ten waited for the next pass). 0: wake-ups only.
    #[arg(long, default_value_t = 10, value_name = "MS")]
    pub poll_ms: u64,
}

/// The Zenoh configuration the options describe: the file (or Zenoh's defaults) in peer
/// mode, the endpoints added, multicast scouting off unless asked for.
pub fn zenoh_config(args: &LinkArgs) -> anyhow::Result<zenoh::Config> {
    let mut config = match &args.zenoh_config {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("reading the Zenoh config {}", path.display()))?,
        None => {
            let mut c = zenoh::Config::default();
            insert(&mut c, "mode", "\"peer\"")?;
            c
        }
    };
    let mut listen = configured_endpoints(&config, "listen/endpoints");
    listen.extend(args.listen.iter().cloned());
    let mut connect = configured_endpoints(&config, "connect/endpoints");
    connect.extend(args.connect.iter().cloned());
    if !args.listen.is_empty() {
        insert(&mut config, "listen/endpoints", &json_list(&listen))?;
    }
    if !args.connect.is_empty() {
        insert(&mut config, "connect/endpoints", &json_list(&connect))?;
    }
    insert(
        &mut config,
        "scouting/multicast/enabled",
        if args.multicast_scouting {
            "true"
        } else {
            "false"
        },
    )?;
    Ok(config)
}

fn insert(config: &mut zenoh::Config, key: &str, value: &str) -> anyhow::Result<()> {
    config
        .insert_json5(key, value)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("Zenoh config {key} = {value}"))
}

/// The endpoints a config file gives under `key` (a plain list; a per-mode map counts as
/// none, and is replaced when endpoints are given on the command line).
fn configured_endpoints(config: &zenoh::Config, key: &str) -> Vec<String> {
    config
        .get_json(key)
        .ok()
        .and_then(|j| serde_json::from_str::<Vec<String>>(&j).ok())
        .unwrap_or_default()
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}

/// The service names the link bridges: `edm/<prefix>/<topic>` of [`BRIDGED`].
pub fn bridged_names(prefix: &str) -> anyhow::Result<Vec<String>> {
    let topics = Topics::new(prefix).context("the topic prefix")?;
    Ok(BRIDGED.iter().map(|t| topics.name(*t)).collect())
}

/// A subscriber on every bridged stream, on the shell's node: it creates the streams with
/// the documented QoS (see the crate documentation) and its listeners wake the link when a
/// local process publishes. Their samples are only drained.
struct Streams {
    joint_command: StreamSubscriber<JointCommand>,
    disturbance_report: StreamSubscriber<DisturbanceReport>,
    wheel_command: StreamSubscriber<WheelCommand>,
    saturation_warning: StreamSubscriber<SaturationWarning>,
    event: StreamSubscriber<Event>,
    health: StreamSubscriber<Health>,
    sim_state: StreamSubscriber<SimState>,
    wheel_telemetry: StreamSubscriber<WheelTelemetry>,
}

/// A notifier on each bridged stream's event service, on the tunnel's node (in
/// [`BRIDGED`] order), for [`renotify`].
///
/// Why: the tunnel relays a stream's samples and its notifications on two channels and
/// moves, on the receiving side, the pending samples of every stream before the pending
/// notifications. A notification that arrives between those two steps is delivered before
/// its sample, which the next pass publishes: a consumer that sleeps on the event (the
/// on-command service, the lockstep simulator) wakes to an empty queue and is not woken for
/// the sample (measured: about one lockstep step in 60 then waited out the simulator's
/// 200 ms wheel timeout). So after each pass the link notifies every stream that has new
/// samples once more, skipping the tunnel's own listeners (iceoryx2's `skip_self_deliver`),
/// so the extra notification is not relayed back.
type Renotifiers = Vec<Notifier<ipc::Service>>;

fn renotifiers(node: &Node<ipc::Service>, names: &[String]) -> anyhow::Result<Renotifiers> {
    names
        .iter()
        .map(|name| {
            let service_name: ServiceName = name
                .as_str()
                .try_into()
                .with_context(|| format!("service name {name}"))?;
            let service = node
                .service_builder(&service_name)
                .event()
                .open()
                .map_err(|e| anyhow::anyhow!("{e:?}"))
                .with_context(|| format!("opening the event service {name}"))?;
            service
                .notifier_builder()
                .create()
                .map_err(|e| anyhow::anyhow!("{e:?}"))
                .with_context(|| format!("a notifier on {name}"))
        })
        .collect()
}

macro_rules! each_stream {
    ($self:ident, $s:ident => $body:expr) => {{
        {
            let $s = &$self.joint_command;
            $body
        }
        {
            let $s = &$self.disturbance_report;
            $body
        }
        {
            let $s = &$self.wheel_command;
            $body
        }
        {
            let $s = &$self.saturation_warning;
            $body
        }
        {
            let $s = &$self.event;
            $body
        }
        {
            let $s = &$self.health;
            $body
        }
        {
            let $s = &$self.sim_state;
            $body
        }
        {
            let $s = &$self.wheel_telemetry;
            $body
        }
    }};
}

impl Streams {
    fn open(bus: &Bus<'_>) -> Result<Streams, edm_bus::BusError> {
        Ok(Streams {
            joint_command: bus.subscriber()?,
            disturbance_report: bus.subscriber()?,
            wheel_command: bus.subscriber()?,
            saturation_warning: bus.subscriber()?,
            event: bus.subscriber()?,
            health: bus.subscriber()?,
            sim_state: bus.subscriber()?,
            wheel_telemetry: bus.subscriber()?,
        })
    }

    /// Consumes the wake-ups (right before a propagation pass, which moves what they were
    /// for: consumed any later, a wake-up for a sample published meanwhile would be lost).
    fn take_wakeups(&self) {
        each_stream!(self, s => {
            let _ = s.drain_wakeups();
        });
    }

    /// After a propagation pass: notifies (see [`Renotifiers`]) each stream that has new
    /// samples, and drops this side's copies of them.
    fn renotify(&self, renotifiers: &Renotifiers) {
        let mut notifiers = renotifiers.iter();
        each_stream!(self, s => {
            let notifier = notifiers.next();
            if s.has_samples().unwrap_or(false) {
                if let Some(n) = notifier {
                    let _ = n.__internal_notify(EventId::new(0), true);
                }
                let _ = s.take_all(|_| {});
            }
        });
    }
}

impl std::fmt::Debug for Streams {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Streams")
    }
}

/// The loop state the shell sees: a link publishes no events of its own (they would cross
/// the link as the far side's); it logs them.
struct LinkLoop<'s> {
    shell: &'s mut Shell,
}

impl ServiceLoop for LinkLoop<'_> {
    type Error = anyhow::Error;
    fn shell(&mut self) -> &mut Shell {
        self.shell
    }
    fn push_event(&mut self, _now_ns: u64, occurrence: Occurrence) {
        tracing::debug!(?occurrence, "link event");
    }
    fn flush(&mut self, _now_ns: u64) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Counts failures of one kind and logs the first and then every 1000th.
#[derive(Debug, Default)]
struct Failures {
    count: u64,
}

impl Failures {
    fn record(&mut self, what: &str, error: &dyn std::fmt::Display) {
        self.count += 1;
        if self.count == 1 || self.count.is_multiple_of(1000) {
            tracing::warn!("{what} failed ({} times so far): {error}", self.count);
        }
    }
}

/// Runs the link until SIGINT/SIGTERM.
pub fn run(args: &LinkArgs) -> anyhow::Result<()> {
    let settings = args.pipeline.settings()?;
    let prefix = args.pipeline.prefix.clone();
    let names = bridged_names(&prefix)?;
    let zenoh = zenoh_config(args)?;

    let mut shell = Shell::join(NODE_NAME, &settings, &prefix)?;
    shell.start_janitor(edm_service::DEFAULT_DEAD_NODE_CLEANUP_NS, |_| {})?;
    let streams = shell.open(Streams::open)?;

    let node = NodeBuilder::new()
        .name(
            &"edm-link-tunnel"
                .try_into()
                .context("the tunnel's node name")?,
        )
        .config(settings.config())
        .create::<ipc::Service>()
        .map_err(|e| anyhow::anyhow!("{e:?}"))
        .context("creating the tunnel's iceoryx2 node")?;
    let carrier = ZenohCarrier::create(zenoh)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .context("opening the Zenoh session (are the --listen endpoints free?)")?;
    let allowed = names.clone();
    let mut link: ZenohLink = Link::new(node, Tunnel::new(carrier, settings.config()))
        .with_filter(move |name: &ServiceName| allowed.iter().any(|n| n == name.as_str()));
    let renotify = renotifiers(link.node(), &names)?;
    let wake = link
        .listener()
        .map_err(|e| anyhow::anyhow!("{e}"))
        .context("the tunnel's wake-up listener")?;

    tracing::info!(
        "bridging {} streams of edm/{prefix} (and their event services), {}; zenoh listen {:?} connect {:?}, multicast scouting {}",
        names.len(),
        args.pipeline.describe(&settings),
        args.listen,
        args.connect,
        if args.multicast_scouting { "on" } else { "off" },
    );

    let mut state = LinkLoop { shell: &mut shell };
    edm_service::announce_start(&mut state, edm_os::now_ns(), 0.0);
    let result = run_loop(
        &mut link,
        &wake,
        &streams,
        &renotify,
        args.discovery_ms,
        args.poll_ms,
    );
    // The link (its node, its bridges' ports) goes before the shell releases the domain.
    drop(renotify);
    drop(link);
    edm_service::shut_down(&mut state, result)?;
    tracing::info!("link stopped");
    Ok(())
}

fn run_loop(
    link: &mut ZenohLink,
    wake: &edm_ipc::iceoryx2::port::listener::Listener<iceoryx2_link_backend::WakeService>,
    streams: &Streams,
    renotify: &Renotifiers,
    discovery_ms: u64,
    poll_ms: u64,
) -> anyhow::Result<()> {
    let waitset = LoopWaitSet::new()?;
    let tick = PeriodicTimer::new(discovery_ms.max(1) * 1_000_000).context("discovery tick")?;
    let tick_guard = waitset.attach(&tick)?;
    let poll = match poll_ms {
        0 => None,
        ms => Some(PeriodicTimer::new(ms * 1_000_000).context("propagation tick")?),
    };
    let poll_guard = poll.as_ref().map(|p| waitset.attach(p)).transpose()?;
    let _stop = waitset.attach_shutdown()?;
    let _wake_guard = waitset.attach(wake)?;
    let mut guards = Vec::new();
    each_stream!(streams, s => guards.push(waitset.attach(s)?));

    let mut discovery_failures = Failures::default();
    let mut propagation_failures = Failures::default();
    let mut discover = true;
    let mut slowest_discovery = Duration::ZERO;
    while !shutdown_requested() {
        if discover {
            let started = std::time::Instant::now();
            if let Err(e) = link.discover() {
                discovery_failures.record("discovery", &e);
            }
            let took = started.elapsed();
            slowest_discovery = slowest_discovery.max(took);
            if took > Duration::from_millis(5) {
                tracing::debug!("a discovery pass took {took:?}");
            }
            discover = false;
        }
        if let Err(e) = link.propagate() {
            propagation_failures.record("propagation", &e);
        }
        streams.renotify(renotify);
        waitset.wait_timeout(
            |id| {
                if id.has_event_from(&tick_guard) {
                    let _ = tick.read();
                    discover = true;
                }
                if let (Some(g), Some(p)) = (&poll_guard, &poll)
                    && id.has_event_from(g)
                {
                    let _ = p.read();
                }
                CallbackProgression::Continue
            },
            Duration::from_secs(1),
        )?;
        let _ = wake.try_wait(|_| {});
        streams.take_wakeups();
    }
    tracing::info!("slowest discovery pass {slowest_discovery:?}");
    Ok(())
}
