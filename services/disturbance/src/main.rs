//! `edm-disturbance`: the fixed-rate disturbance service.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use edm_disturbance::config::{MAX_LOOP_RATE_HZ, MIN_RATE_HZ};
use edm_disturbance::{RunOptions, ServiceConfig, run};

/// The disturbance service: reads joint commands (q, q̇, q̈) from iceoryx2 shared memory,
/// computes the disturbance matrix Z2, its singular values and null space and the
/// feedforward reaction-wheel torque, and publishes disturbance reports, wheel commands,
/// saturation warnings, events and health under `edm/<prefix>/…`.
///
/// It runs until SIGINT or SIGTERM, then exits 0 with its shared memory removed. Bad commands
/// never stop it: they are rejected, counted by reason and reported as events.
/// iceoryx2 settings come from the built-in copy of configs/iceoryx2.toml unless
/// EDM_IPC_CONFIG names a file; EDM_IPC_PREFIX and EDM_IPC_ROOT (or --ipc-prefix,
/// --ipc-root) isolate a set of processes. Logging: RUST_LOG (default info).
#[derive(Debug, Parser)]
#[command(name = "edm-disturbance", version, about, long_about)]
struct Args {
    /// Model: a .toml or .urdf file, or a built-in name (see `edm model list`).
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Service settings (TOML; see configs/disturbance/default.toml, the built-in default).
    #[arg(long)]
    config: Option<PathBuf>,
    #[command(flatten)]
    pipeline: edm_service::PipelineArgs,
    /// Override the loop rate (Hz) of the config.
    #[arg(long)]
    rate: Option<f64>,
    /// Override the loop mode: timer, on-command or busy-poll (spins on the command stream,
    /// one core; when idle it rehearses the last computation every loop.keep_warm_us, 20 µs
    /// by default, to keep it in the caches: no output changes).
    #[arg(long)]
    mode: Option<String>,
    /// Override the timer wait: waitset, timerfd or hybrid (sleep, then spin to the deadline).
    #[arg(long)]
    wait: Option<String>,
    /// Run the loop thread at this SCHED_FIFO priority (1-99; 0: off) with the process's
    /// memory locked — overrides loop.realtime_priority. Needs CAP_SYS_NICE and CAP_IPC_LOCK
    /// (or root); refused with busy-poll.
    #[arg(long)]
    rt_priority: Option<i32>,
    /// Write run statistics (cycles, slips, execution-time percentiles, resident memory) as
    /// JSON here at exit.
    #[arg(long)]
    stats_json: Option<PathBuf>,
}

fn main() -> ExitCode {
    edm_process::init_logging("info");
    edm_process::exit_code("edm-disturbance", run_service(Args::parse()))
}

fn run_service(args: Args) -> anyhow::Result<()> {
    let model = edm_service::load_model(&args.model)?;
    let mut config = match &args.config {
        Some(path) => ServiceConfig::load(path)?,
        None => ServiceConfig::builtin()?,
    };
    override_config(&mut config, &args)?;
    let settings = args.pipeline.settings()?;
    tracing::info!("{}", config.summary());
    args.pipeline.log_model_and_domain(&model, &settings);
    let options = RunOptions {
        prefix: args.pipeline.prefix.clone(),
        stats_json: args.stats_json.clone(),
    };
    let summary = run(model, &config, &settings, &options)?;
    tracing::info!(
        "stopped after {} cycles ({} slips), execution time p50 {} ns p99 {} ns max {} ns",
        summary.cycles,
        summary.cycle_slips,
        summary.exec_ns.p50,
        summary.exec_ns.p99,
        summary.exec_ns.max
    );
    Ok(())
}

fn override_config(config: &mut ServiceConfig, args: &Args) -> anyhow::Result<()> {
    let l = &mut config.loop_settings;
    if let Some(rate) = args.rate {
        anyhow::ensure!(
            (MIN_RATE_HZ..=MAX_LOOP_RATE_HZ).contains(&rate),
            "--rate {}: must be in [{MIN_RATE_HZ}, {MAX_LOOP_RATE_HZ}] Hz",
            edm_numeric::display::readable(rate)
        );
        l.period_ns = (1e9 / rate).round() as u64;
    }
    if let Some(mode) = &args.mode {
        l.mode = match mode.as_str() {
            "timer" => edm_disturbance::config::LoopMode::Timer,
            "on-command" => edm_disturbance::config::LoopMode::OnCommand,
            "busy-poll" => edm_disturbance::config::LoopMode::BusyPoll,
            other => anyhow::bail!("--mode {other}: expected timer, on-command or busy-poll"),
        };
    }
    if let Some(p) = args.rt_priority {
        anyhow::ensure!(
            (0..=99).contains(&p),
            "--rt-priority {p}: must be 0 (off) or a SCHED_FIFO priority in 1..=99"
        );
        l.realtime_priority = (p > 0).then_some(p);
    }
    if let Some(wait) = &args.wait {
        l.wait = match wait.as_str() {
            "waitset" => edm_disturbance::config::WaitStrategy::Waitset,
            "timerfd" => edm_disturbance::config::WaitStrategy::Timerfd,
            "hybrid" => edm_disturbance::config::WaitStrategy::Hybrid,
            other => anyhow::bail!("--wait {other}: expected waitset, timerfd or hybrid"),
        };
    }
    Ok(())
}
