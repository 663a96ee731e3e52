//! `edm status`: a health snapshot of a pipeline, the processes found, and an exit code an
//! operator can script (see [`crate::status_verdict`]).

use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use edm_bus::Bus;
use edm_ipc::{IpcNode, IpcSettings, NodeInfo, list_nodes};
use edm_msgs::{Health, ModelInfoRequest, ModelInfoResponse, SaturationWarning, Topic};
use edm_os::now_ns;
use serde_json::json;

use crate::Format;
use crate::ipc_args::PipelineArgs;
use crate::render;
use crate::status_verdict::{Observation, Thresholds, Verdict, judge, keep_latest};

/// A health snapshot of a running pipeline, and an exit code to script with.
///
/// Exit codes: 0 healthy — the disturbance service answers (health and model information)
/// and nothing below is wrong; 3 degraded — it answers, but a commander is connected while
/// the output is the safe zero (stale or rejected commands), a wheel's latest saturation
/// warning is `warning` or `saturated`, the cycle slips exceed --max-slip-fraction of the
/// cycles run, or a dead process of the domain is not cleaned up yet; 4 not answering — no
/// health within --timeout, health older than --timeout, or no answer to the model request.
/// As for every edm command, 1 means the status could not be taken (bad option value, the
/// domain unreadable) and 2 a usage error. With --wait S it looks again until the pipeline is
/// healthy or S seconds passed, and exits with the last verdict (a start-up script's
/// `edm status --wait 10 || exit 1`).
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub(crate) struct StatusArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// How long to wait for health and model information, and the oldest health that
    /// still counts as answering (s).
    #[arg(long, default_value_t = 1.5)]
    timeout: f64,
    /// Look again until the pipeline is healthy or this many seconds passed (0: look once).
    #[arg(long, default_value_t = 0.0)]
    wait: f64,
    /// Cycle slips, as a fraction of the cycles run, above which the service is degraded.
    #[arg(long, default_value_t = 0.01)]
    max_slip_fraction: f64,
}

/// How long `--wait` pauses between two looks.
const WAIT_PAUSE: Duration = Duration::from_millis(100);

pub(crate) fn run(args: StatusArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.timeout.is_finite() && args.timeout > 0.0 && args.timeout <= 3600.0,
        "--timeout must be in (0, 3600] s, got {}",
        args.timeout
    );
    anyhow::ensure!(
        args.wait.is_finite() && (0.0..=86_400.0).contains(&args.wait),
        "--wait must be in [0, 86400] s, got {}",
        args.wait
    );
    anyhow::ensure!(
        args.max_slip_fraction.is_finite() && (0.0..=1.0).contains(&args.max_slip_fraction),
        "--max-slip-fraction must be in [0, 1], got {}",
        args.max_slip_fraction
    );
    let settings = args.pipeline.settings()?;
    let result = status(&args, &settings);
    crate::ipc_args::release(&settings);
    result
}

fn status(args: &StatusArgs, settings: &IpcSettings) -> anyhow::Result<ExitCode> {
    let node = IpcNode::create("edm-status", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let (health_sub, saturation_sub, info_client) = bus.open(|bus| {
        Ok((
            bus.subscriber::<Health>()?,
            bus.subscriber::<SaturationWarning>()?,
            bus.model_info_client()?,
        ))
    })?;
    let timeout = Duration::from_secs_f64(args.timeout);
    let timeout_ns = timeout.as_nanos() as u64;
    let thresholds = Thresholds {
        max_health_age_ns: timeout_ns,
        max_slip_fraction: args.max_slip_fraction,
    };
    let wait_until = now_ns().saturating_add((args.wait * 1e9) as u64);
    let mut health: Option<Health> = None;
    let mut saturation = Vec::new();
    loop {
        // Health: the latest sample (history), or the next one within the timeout.
        let deadline = now_ns().saturating_add(timeout_ns);
        loop {
            if let Some(h) = health_sub.take_latest()? {
                health = Some(h);
            }
            saturation_sub.take_all(|w| keep_latest(&mut saturation, w))?;
            let fresh = health.is_some_and(|h| now_ns().saturating_sub(h.stamp_ns) <= timeout_ns);
            if fresh || now_ns() >= deadline {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let info = if info_client.server_count() > 0 {
            info_client
                .call(ModelInfoRequest { reserved: 0 }, timeout)
                .ok()
        } else {
            None
        };
        let nodes = list_nodes(settings)?;
        let through_link = through_link(&node, &args.pipeline.prefix)?;
        let observation = Observation {
            health,
            health_age_ns: health.map_or(0, |h| now_ns().saturating_sub(h.stamp_ns)),
            info_answered: info.is_some(),
            through_link,
            saturation: saturation.clone(),
            dead_nodes: nodes
                .iter()
                .filter(|n| n.liveness == edm_ipc::NodeLiveness::Dead)
                .map(|n| {
                    format!(
                        "{} pid {}",
                        n.name,
                        n.pid.map_or("?".into(), |p| p.to_string())
                    )
                })
                .collect(),
        };
        let verdict = judge(&observation, &thresholds);
        if verdict == Verdict::Healthy || now_ns() >= wait_until {
            let roles = roles(&node, &args.pipeline.prefix)?;
            print(
                args,
                &bus,
                &nodes,
                &roles,
                &observation,
                info.as_ref(),
                &verdict,
            )?;
            return Ok(ExitCode::from(verdict.exit_code()));
        }
        std::thread::sleep(WAIT_PAUSE);
    }
}

/// The role of `edm-link` (services/link, its own workspace), held in a domain bridged to
/// other hosts.
const LINK_ROLE: &str = "edm-link";

/// Whether the disturbance service is seen through a link: an `edm-link` of this pipeline
/// runs in this domain and no disturbance service does.
fn through_link(node: &IpcNode, prefix: &str) -> anyhow::Result<bool> {
    let alive = |role| -> anyhow::Result<bool> {
        Ok(edm_service::instance::holder(node, prefix, role)?.is_some_and(|h| h.is_alive()))
    };
    Ok(alive(LINK_ROLE)? && !alive("edm-disturbance")?)
}

/// Who holds each role of the pipeline.
fn roles(node: &IpcNode, prefix: &str) -> anyhow::Result<Vec<(&'static str, Option<NodeInfo>)>> {
    edm_service::ROLES
        .iter()
        .map(|role| Ok((*role, edm_service::instance::holder(node, prefix, role)?)))
        .collect()
}

fn print(
    args: &StatusArgs,
    bus: &Bus<'_>,
    nodes: &[NodeInfo],
    roles: &[(&'static str, Option<NodeInfo>)],
    o: &Observation,
    info: Option<&ModelInfoResponse>,
    verdict: &Verdict,
) -> anyhow::Result<()> {
    let services: Vec<String> = Topic::ALL.iter().map(|t| bus.topics().name(*t)).collect();
    match args.format {
        Format::Json => {
            let out = json!({
                "prefix": args.pipeline.prefix,
                "verdict": verdict.name(),
                "exit_code": verdict.exit_code(),
                "reasons": verdict.reasons(),
                "roles": roles.iter().map(|(role, h)| json!({
                    "role": role,
                    "pid": h.as_ref().and_then(|h| h.pid),
                    "alive": h.as_ref().map(NodeInfo::is_alive),
                })).collect::<Vec<_>>(),
                "nodes": nodes.iter().map(|n| json!({"name": n.name, "pid": n.pid, "alive": n.is_alive(), "executable": n.executable})).collect::<Vec<_>>(),
                "services": services,
                "through_link": o.through_link,
                "health": o.health.as_ref().map(render::health_json),
                "model": info.map(|i| json!({
                    "name": edm_msgs::decode_text(&i.model_name),
                    "dof": i.dof,
                    "joint_names": i.joint_names(),
                    "wheel_count": i.wheel_count,
                    "period_ns": i.period_ns,
                    "pid": i.pid,
                })),
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Format::Text => {
            println!("pipeline edm/{}: {}", args.pipeline.prefix, verdict.name());
            for r in verdict.reasons() {
                println!("  - {r}");
            }
            for (role, h) in roles {
                match h {
                    Some(h) => println!(
                        "  {role:<16} pid {} {}",
                        h.pid.map_or("?".into(), |p| p.to_string()),
                        if h.is_alive() { "alive" } else { "DEAD" }
                    ),
                    None => println!("  {role:<16} not running"),
                }
            }
            println!("iceoryx2 nodes ({}):", nodes.len());
            for n in nodes {
                let state = if n.is_alive() { "alive" } else { "DEAD" };
                println!(
                    "  {:<20} pid {:<8} {state}",
                    n.name,
                    n.pid.map_or("?".into(), |p| p.to_string())
                );
            }
            match info {
                Some(i) => println!(
                    "disturbance service: pid {}, model {} ({} joints: {}), {} wheels, period {} ns",
                    i.pid,
                    edm_msgs::decode_text(&i.model_name),
                    i.dof,
                    i.joint_names().join(", "),
                    i.wheel_count,
                    i.period_ns
                ),
                None if o.through_link => println!(
                    "disturbance service: on another host, seen through edm-link: its health \
                     crosses, its model information (request-response) does not"
                ),
                None => println!("disturbance service: not answering"),
            }
            match &o.health {
                Some(h) => println!("{}", render::text_line(&render::health_json(h))),
                None => println!("health: none received within {} s", args.timeout),
            }
        }
    }
    Ok(())
}
