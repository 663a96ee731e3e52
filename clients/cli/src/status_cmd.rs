//! `edm status`: a health snapshot of a pipeline and the processes found.

use std::time::Duration;

use clap::Args;
use edm_bus::Bus;
use edm_ipc::{IpcNode, list_nodes};
use edm_msgs::{Health, ModelInfoRequest, Topic};
use edm_os::now_ns;
use serde_json::json;

use crate::Format;
use crate::ipc_args::PipelineArgs;
use crate::render;

#[derive(Debug, Args)]
pub(crate) struct StatusArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// How long to wait for health and model information (s).
    #[arg(long, default_value_t = 1.5)]
    timeout: f64,
}

pub(crate) fn run(args: StatusArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.timeout.is_finite() && args.timeout > 0.0,
        "--timeout must be positive"
    );
    let settings = args.pipeline.settings()?;
    let result = status(&args, &settings);
    crate::ipc_args::release(&settings);
    result
}

fn status(args: &StatusArgs, settings: &edm_ipc::IpcSettings) -> anyhow::Result<()> {
    let node = IpcNode::create("edm-status", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let nodes = list_nodes(settings)?;
    let health_sub = bus.subscriber::<Health>()?;
    let info_client = bus.model_info_client()?;
    let timeout = Duration::from_secs_f64(args.timeout);
    // Health: the latest sample (history), or the next one within the timeout.
    let deadline = now_ns() + timeout.as_nanos() as u64;
    let mut health = None;
    while health.is_none() && now_ns() < deadline {
        health = health_sub.take_latest()?;
        if health.is_none() {
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    let info = if info_client.server_count() > 0 {
        info_client
            .call(ModelInfoRequest { reserved: 0 }, timeout)
            .ok()
    } else {
        None
    };
    let services: Vec<String> = Topic::ALL.iter().map(|t| bus.topics().name(*t)).collect();
    match args.format {
        Format::Json => {
            let out = json!({
                "prefix": args.pipeline.prefix,
                "nodes": nodes.iter().map(|n| json!({"name": n.name, "pid": n.pid, "alive": n.is_alive(), "executable": n.executable})).collect::<Vec<_>>(),
                "services": services,
                "health": health.as_ref().map(render::health_json),
                "model": info.as_ref().map(|i| json!({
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
            println!("pipeline edm/{}", args.pipeline.prefix);
            println!("iceoryx2 nodes ({}):", nodes.len());
            for n in &nodes {
                let state = if n.is_alive() { "alive" } else { "DEAD" };
                println!(
                    "  {:<20} pid {:<8} {state}",
                    n.name,
                    n.pid.map_or("?".into(), |p| p.to_string())
                );
            }
            match &info {
                Some(i) => println!(
                    "disturbance service: pid {}, model {} ({} joints: {}), {} wheels, period {} ns",
                    i.pid,
                    edm_msgs::decode_text(&i.model_name),
                    i.dof,
                    i.joint_names().join(", "),
                    i.wheel_count,
                    i.period_ns
                ),
                None => println!("disturbance service: not answering"),
            }
            match &health {
                Some(h) => println!("{}", render::text_line(&render::health_json(h))),
                None => println!("health: none received within {} s", args.timeout),
            }
        }
    }
    Ok(())
}
