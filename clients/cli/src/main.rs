//! `edm`: the command-line client of the Enhanced Disturbance Map tools.

mod bench_cmd;
mod bench_latency;
mod bench_stalls;
mod cleanup_cmd;
mod command_cmd;
mod demo_cmd;
mod experiments_cmd;
mod interface_cmd;
mod ipc_args;
mod map_cmd;
mod model_cmd;
mod monitor_cmd;
mod plan_cmd;
mod plan_output;
mod plan_remote;
mod plot_chart;
mod plot_cmd;
mod render;
mod replay_cmd;
mod service_model;
mod sim_cmd;
mod spinner;
mod status_cmd;
mod status_verdict;
mod values;
mod z2_cmd;

use clap::{Parser, Subcommand};

/// Spacecraft attitude disturbance of robot-arm motion (Enhanced Disturbance Map,
/// Torres & Dubowsky): models, the disturbance matrix Z2, benchmarks.
///
/// Every --model takes a path to a .toml or .urdf file, or the name of a built-in model
/// (table1_two_link, table2_three_link, spatial_three_link, arm7_large_spacecraft, dual_arm).
/// Units are SI, angles in radians, vectors in spacecraft body axes. Set RUST_LOG=debug for
/// more detail on stderr.
#[derive(Debug, Parser)]
#[command(name = "edm", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load, validate, inspect or convert a model.
    #[command(subcommand)]
    Model(model_cmd::ModelCommand),
    /// Compute Z2, its singular values and null space, and the wheel terms for one joint state.
    Z2(z2_cmd::Z2Args),
    /// Measure the kernel's per-cycle cost in-process.
    #[command(subcommand)]
    Bench(bench_cmd::BenchCommand),
    /// Simulate a joint trajectory (free, wheels, jets) and report attitude, fuel, momentum.
    Sim(sim_cmd::SimArgs),
    /// Enhanced Disturbance Map of 2 or 3 joints: σmax, zero-disturbance lines/surface, pictures.
    Map(map_cmd::MapArgs),
    /// Plan a joint trajectory (straight, hot-spot, relocate, zero-disturbance) with metrics.
    Plan(plan_cmd::PlanArgs),
    /// Run the whole pipeline (service + simulator) on a built-in scenario and show the result.
    Demo(demo_cmd::DemoArgs),
    /// Reproduce the paper's studies (hot-spot, relocation, redundant arm): tables, pictures.
    Experiments(experiments_cmd::ExperimentsArgs),
    /// Stream joint commands into a running pipeline at a fixed rate.
    #[command(name = "command")]
    Stream(command_cmd::CommandArgs),
    /// Show a running pipeline's reports, wheel commands, warnings, events and health.
    Monitor(monitor_cmd::MonitorArgs),
    /// A health snapshot of a running pipeline and the processes found; exit code 0 healthy,
    /// 3 degraded, 4 not answering.
    Status(status_cmd::StatusArgs),
    /// Remove the shared memory and files a dead iceoryx2 domain left (refused while it lives).
    Cleanup(cleanup_cmd::CleanupArgs),
    /// Print the interface for clients in other languages: topics, QoS, payload layouts, codes.
    Interface(interface_cmd::InterfaceArgs),
    /// Record a running pipeline's topics to an MCAP file (Foxglove opens it).
    Record(edm_recorder::cli::RecordArgs),
    /// Republish a recording's joint commands, or check it bit for bit (--check).
    Replay(replay_cmd::ReplayArgs),
    /// Time series of a recording as PNG and SVG pictures.
    Plot(plot_cmd::PlotArgs),
}

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    edm_process::init_logging("warn");
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(c) => model_cmd::run(c),
        Command::Z2(a) => z2_cmd::run(a),
        Command::Bench(c) => bench_cmd::run(c),
        Command::Sim(a) => sim_cmd::run(a),
        Command::Map(a) => map_cmd::run(a),
        // `edm plan` has its own exit code for a plan that stops short of its goal.
        Command::Plan(a) => match plan_cmd::run(a) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
        Command::Stream(a) => command_cmd::run(a),
        Command::Demo(a) => demo_cmd::run(a),
        Command::Experiments(a) => experiments_cmd::run(a),
        Command::Monitor(a) => monitor_cmd::run(a),
        Command::Status(a) => match status_cmd::run(a) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
        Command::Cleanup(a) => cleanup_cmd::run(a),
        Command::Interface(a) => interface_cmd::run(a),
        Command::Record(a) => edm_recorder::cli::run(&a).map(|_| ()),
        Command::Replay(a) => replay_cmd::run(a),
        Command::Plot(a) => plot_cmd::run(a),
    };
    edm_process::exit_code("edm", result)
}

/// Loads a model by path or built-in name, reporting its warnings.
pub(crate) fn load_model(spec: &str) -> anyhow::Result<edm_model::Model> {
    load_model_reporting(spec, true)
}

/// [`load_model`]; `end_effector_choice: false` leaves out a warning that the default end
/// effector was guessed (for a command told which frame to use, as `edm plan --ee`).
pub(crate) fn load_model_reporting(
    spec: &str,
    end_effector_choice: bool,
) -> anyhow::Result<edm_model::Model> {
    let out = edm_model::builtin::resolve(spec)?;
    for w in &out.warnings {
        if end_effector_choice || !w.is_end_effector_choice() {
            tracing::warn!("{w}");
        }
    }
    Ok(out.model)
}

/// Output format of commands that print results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Format {
    Text,
    Json,
}

/// `edm … | head` must end quietly like any Unix tool, not panic on a closed pipe: Rust
/// ignores SIGPIPE by default, so restore the default action.
fn restore_default_sigpipe() {
    // SAFETY: setting a signal disposition to SIG_DFL at start-up, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
