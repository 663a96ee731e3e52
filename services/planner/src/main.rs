//! `edm-planner`: the planning process.

use std::process::ExitCode;

use clap::Parser;
use edm_planner::{RunOptions, run};

/// The planner: answers plan requests (straight, hot-spot, relocate, zero-disturbance) over
/// iceoryx2 request-response on edm/<prefix>/plan and, when a request asks for it, streams the
/// planned trajectory as joint commands at a fixed rate on edm/<prefix>/joint_command.
///
/// Plans are computed on a worker thread, one at a time: a request that arrives meanwhile is
/// answered `busy`, a cancel request answers the running plan `cancelled`. It runs until
/// SIGINT or SIGTERM (also while planning), then exits 0 with its shared memory removed. A
/// bad or impossible request is answered with a status and a note, never by stopping. iceoryx2
/// settings come from the built-in copy of configs/iceoryx2.toml unless EDM_IPC_CONFIG names
/// a file; EDM_IPC_PREFIX and EDM_IPC_ROOT (or --ipc-prefix, --ipc-root) isolate a set of
/// processes. Logging: RUST_LOG (default info).
#[derive(Debug, Parser)]
#[command(name = "edm-planner", version, about, long_about)]
struct Args {
    /// Model: a .toml or .urdf file, or a built-in name (see `edm model list`).
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    #[command(flatten)]
    pipeline: edm_service::PipelineArgs,
    /// Stream and sample rate when a request gives none (Hz).
    #[arg(long, default_value_t = edm_planner::runner::DEFAULT_RATE_HZ)]
    rate: f64,
}

fn main() -> ExitCode {
    edm_process::init_logging("info");
    edm_process::exit_code("edm-planner", run_service(Args::parse()))
}

fn run_service(args: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.rate.is_finite()
            && (edm_planner::request::RATE_RANGE_HZ.0..=edm_planner::request::RATE_RANGE_HZ.1)
                .contains(&args.rate),
        "--rate {}: must be in [1, 10000] Hz",
        args.rate
    );
    let model = edm_service::load_model(&args.model)?;
    let settings = args.pipeline.settings()?;
    args.pipeline.log_model_and_domain(&model, &settings);
    let options = RunOptions {
        prefix: args.pipeline.prefix.clone(),
        default_rate_hz: args.rate,
    };
    let s = run(model, &settings, &options)?;
    tracing::info!(
        "stopped after {} requests ({} planned, {} failed, {} answered busy, {} plans \
         cancelled), {} commands in {} streams ({} stopped by newer requests), {} samples skipped",
        s.requests,
        s.planned,
        s.failed,
        s.busy,
        s.cancelled,
        s.commands_sent,
        s.streams_completed,
        s.streams_preempted,
        s.samples_skipped
    );
    Ok(())
}
