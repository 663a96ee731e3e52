//! `edm replay FILE`: the recorded joint commands into a running pipeline with their
//! original timing; `--check`: through the disturbance cycle in process, every output
//! compared bit for bit with the recording.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use edm_bus::Bus;
use edm_ipc::{IpcNode, shutdown_requested};
use edm_msgs::JointCommand;
use edm_os::now_ns;
use edm_recording::{ConfigSource, ModelSource, Recording, check};

use crate::ipc_args::PipelineArgs;

#[derive(Debug, Args)]
pub(crate) struct ReplayArgs {
    /// The recording (MCAP).
    file: PathBuf,
    #[command(flatten)]
    pipeline: PipelineArgs,
    /// Playback speed: 2 replays twice as fast, 0.5 at half speed.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Start again at the end (sequence numbers keep growing), until Ctrl-C.
    #[arg(long = "loop")]
    repeat: bool,
    /// Do not publish: run the recorded commands through the disturbance cycle in process
    /// and compare every recorded report and wheel command bit for bit (exit 1 on the first
    /// difference).
    #[arg(long)]
    check: bool,
    /// With --check: this model instead of the recorded one (a file or a built-in name).
    #[arg(long, requires = "check")]
    model: Option<String>,
    /// With --check: this service configuration instead of the recorded one.
    #[arg(long, requires = "check")]
    config: Option<PathBuf>,
}

pub(crate) fn run(args: ReplayArgs) -> anyhow::Result<()> {
    let recording = Recording::open(&args.file)?;
    if args.check {
        return run_check(&args, &recording);
    }
    anyhow::ensure!(
        args.speed.is_finite() && args.speed > 0.0,
        "--speed {}: must be a positive number",
        args.speed
    );
    let commands = recording.typed::<JointCommand>()?;
    anyhow::ensure!(
        !commands.is_empty(),
        "{}: the recording has no joint commands",
        args.file.display()
    );
    let settings = args.pipeline.settings()?;
    let result = publish(&args, &commands, &settings);
    crate::ipc_args::release(&settings);
    let sent = result?;
    eprintln!(
        "replayed {sent} joint commands from {}",
        args.file.display()
    );
    Ok(())
}

fn publish(
    args: &ReplayArgs,
    commands: &[edm_recording::Stamped<JointCommand>],
    settings: &edm_ipc::IpcSettings,
) -> anyhow::Result<u64> {
    let node = IpcNode::create("edm-replay", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let publisher = bus.open(Bus::publisher::<JointCommand>)?;
    let first_stamp = commands[0].value.stamp_ns;
    let span = commands.iter().map(|c| c.value.sequence).max().unwrap_or(0);
    let mut sent = 0u64;
    let mut pass = 0u64;
    loop {
        let start = now_ns();
        for c in commands {
            if shutdown_requested() {
                return Ok(sent);
            }
            let offset = c.value.stamp_ns.saturating_sub(first_stamp) as f64 / args.speed;
            let due = start + offset as u64;
            if due > now_ns() {
                edm_os::sleep_until_ns(due).context("waiting for a command's time")?;
            }
            let mut cmd = c.value;
            cmd.stamp_ns = now_ns();
            // Sequences must keep growing across passes.
            cmd.sequence = cmd.sequence.saturating_add(pass.saturating_mul(span));
            publisher.publish(cmd)?;
            sent += 1;
        }
        pass += 1;
        if !args.repeat {
            return Ok(sent);
        }
    }
}

fn run_check(args: &ReplayArgs, recording: &Recording) -> anyhow::Result<()> {
    let meta = recording.metadata();
    let model = match &args.model {
        Some(spec) => ModelSource::resolve(spec)?,
        None => meta
            .model
            .clone()
            .ok_or(edm_recording::SourceError::Absent("model"))?,
    };
    let config = match &args.config {
        Some(path) => ConfigSource::resolve(Some(path))?,
        None => match &meta.config {
            Some(c) => c.clone(),
            None => ConfigSource::resolve(None)?,
        },
    };
    let report = check(recording, model.load()?, &config.load()?)?;
    println!(
        "replayed {} cycles ({} commands) of {} with model {} (sha256 {}), config {}",
        report.cycles,
        report.commands_offered,
        recording.path(),
        model.spec,
        &model.sha256()[..12],
        config.source
    );
    if report.cycles_not_compared > 0 {
        println!(
            "  {} wheel commands not compared: the recorder missed an input just before them",
            report.cycles_not_compared
        );
    }
    if report.reports_not_replayed > 0 {
        println!(
            "  {} recorded reports not replayed: the recorder missed the cycle that computed them",
            report.reports_not_replayed
        );
    }
    if report.reports_not_recorded > 0 {
        println!(
            "  {} reports the replay computed are not in the recording (missed by the recorder)",
            report.reports_not_recorded
        );
    }
    match report.difference {
        None => {
            println!(
                "no difference: {} reports and {} wheel commands bit for bit equal",
                report.reports_compared,
                report.cycles - report.cycles_not_compared
            );
            Ok(())
        }
        Some(d) => {
            println!("first difference: {d}");
            anyhow::bail!(
                "the replay differs from the recording ({} at sequence {})",
                d.topic,
                d.sequence
            )
        }
    }
}
