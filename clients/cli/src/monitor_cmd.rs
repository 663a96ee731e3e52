//! `edm monitor`: the live outputs of a pipeline.

use std::collections::HashMap;

use anyhow::Context;
use clap::Args;
use edm_bus::Bus;
use edm_ipc::{CallbackProgression, IpcNode, new_waitset, shutdown_requested, shutdown_waker};
use edm_msgs::{DisturbanceReport, Event, Health, SaturationWarning, SimState, WheelCommand};
use edm_os::{PeriodicTimer, now_ns};
use serde_json::Value;

use crate::Format;
use crate::ipc_args::PipelineArgs;
use crate::render;

#[derive(Debug, Args)]
pub(crate) struct MonitorArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    /// text: readable lines; json: one JSON object per line with a "topic" key.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Stop after printing this many messages.
    #[arg(long)]
    count: Option<u64>,
    /// At most this many lines per second per stream topic (reports, wheel commands,
    /// simulator state); warnings, events and health are never thinned. Default: 5 in text,
    /// no limit in JSON.
    #[arg(long)]
    max_rate: Option<f64>,
    /// Stop after this many seconds.
    #[arg(long)]
    duration: Option<f64>,
}

struct Printer {
    format: Format,
    min_interval_ns: u64,
    last: HashMap<&'static str, u64>,
    printed: u64,
    limit: Option<u64>,
}

impl Printer {
    fn show(&mut self, topic: &'static str, value: Value, thinned: bool) {
        if self.done() {
            return;
        }
        if thinned {
            let now = now_ns();
            let last = self.last.entry(topic).or_insert(0);
            if *last != 0 && now.saturating_sub(*last) < self.min_interval_ns {
                return;
            }
            *last = now;
        }
        match self.format {
            Format::Json => println!("{value}"),
            Format::Text => println!("{}", render::text_line(&value)),
        }
        self.printed += 1;
    }
    fn done(&self) -> bool {
        self.limit.is_some_and(|n| self.printed >= n)
    }
}

pub(crate) fn run(args: MonitorArgs) -> anyhow::Result<()> {
    let settings = args.pipeline.settings()?;
    let result = monitor(&args, &settings);
    crate::ipc_args::release(&settings);
    result
}

fn monitor(args: &MonitorArgs, settings: &edm_ipc::IpcSettings) -> anyhow::Result<()> {
    let node = IpcNode::create("edm-monitor", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let (reports, wheels, warnings, events, health, sim) = bus.open(|bus| {
        Ok((
            bus.subscriber::<DisturbanceReport>()?,
            bus.subscriber::<WheelCommand>()?,
            bus.subscriber::<SaturationWarning>()?,
            bus.subscriber::<Event>()?,
            bus.subscriber::<Health>()?,
            bus.subscriber::<SimState>()?,
        ))
    })?;
    let rate = args.max_rate.unwrap_or(match args.format {
        Format::Text => 5.0,
        Format::Json => f64::INFINITY,
    });
    anyhow::ensure!(rate > 0.0, "--max-rate must be positive");
    let mut printer = Printer {
        format: args.format,
        min_interval_ns: if rate.is_finite() {
            (1e9 / rate) as u64
        } else {
            0
        },
        last: HashMap::new(),
        printed: 0,
        limit: args.count,
    };
    let waitset = new_waitset().map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))?;
    // A slow tick as well, so --duration and Ctrl-C are noticed when nothing arrives.
    let tick = PeriodicTimer::new(100_000_000)?;
    let mut guards = Vec::new();
    for attach in [
        waitset.attach_notification(&reports),
        waitset.attach_notification(&wheels),
        waitset.attach_notification(&warnings),
        waitset.attach_notification(&events),
        waitset.attach_notification(&health),
        waitset.attach_notification(&sim),
        waitset.attach_notification(&tick),
    ] {
        guards.push(attach.map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))?);
    }
    let waker = shutdown_waker().context("shutdown wake-up")?;
    let _stop = waitset
        .attach_notification(waker)
        .map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))?;
    let start = now_ns();
    let mut failure: Option<anyhow::Error> = None;
    while !shutdown_requested() && !printer.done() && failure.is_none() {
        if args
            .duration
            .is_some_and(|d| (now_ns() - start) as f64 * 1e-9 > d)
        {
            break;
        }
        waitset
            .wait_and_process_once(|_| {
                let _ = tick.read();
                let outcome: anyhow::Result<()> = (|| {
                    warnings.take_all(|w| {
                        printer.show("saturation_warning", render::warning_json(w), false)
                    })?;
                    events.take_all(|e| printer.show("event", render::event_json(e), false))?;
                    health.take_all(|h| printer.show("health", render::health_json(h), false))?;
                    reports.take_all(|r| {
                        printer.show("disturbance_report", render::report_json(r), true)
                    })?;
                    wheels
                        .take_all(|w| printer.show("wheel_command", render::wheel_json(w), true))?;
                    sim.take_all(|s| printer.show("sim_state", render::sim_json(s), true))?;
                    Ok(())
                })();
                match outcome {
                    Ok(()) => CallbackProgression::Continue,
                    Err(e) => {
                        failure = Some(e);
                        CallbackProgression::Stop
                    }
                }
            })
            .map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))?;
    }
    failure.map_or(Ok(()), Err)
}
