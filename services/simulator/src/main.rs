//! `edm-sim`: the simulator process.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, ValueEnum};
use edm_simulation::{ArmMode, ControlMode, Feedforward, SimConfig};
use edm_simulator::{
    CoreOptions, Mode, RunOptions, StartPolicy, TimeoutAction, WheelsCheck, run, service_wheels,
};

/// The simulator: a free-floating spacecraft with a robot arm and reaction wheels
/// (edm-simulation), driven over iceoryx2 shared memory by joint commands and the disturbance
/// service's wheel commands; publishes the simulated state and wheel telemetry under
/// `edm/<prefix>/…`.
///
/// --mode lockstep steps exactly once per joint command, after the service's wheel command
/// for it (deterministic; see the crate README for the protocol); --mode realtime steps paced
/// by the wall clock and reports its lag. It runs until SIGINT or SIGTERM, then exits 0 with
/// its shared memory removed; bad commands are rejected, counted and reported as events.
/// Each step (integrator.step_s, 1 ms by default) runs the controllers — jets, wheels and the
/// tracking arm's computed torque — once, on the state at its start, and holds their outputs
/// over its RK4 stages, as a digital controller at the step rate does; every RK4 stage solves
/// the dynamics in O(n) (integrator.dynamics = "articulated"; "mass_matrix" builds H and
/// factors, the reference).
/// iceoryx2 settings come from the built-in copy of configs/iceoryx2.toml unless
/// EDM_IPC_CONFIG names a file; EDM_IPC_PREFIX and EDM_IPC_ROOT (or --ipc-prefix,
/// --ipc-root) isolate a set of processes. Logging: RUST_LOG (default info).
#[derive(Debug, Parser)]
#[command(name = "edm-sim", version, about, long_about)]
struct Args {
    /// Model: a .toml or .urdf file, or a built-in name (see `edm model list`).
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Simulator settings (TOML laid over configs/sim/default.toml, the built-in default).
    #[arg(long)]
    config: Option<PathBuf>,
    #[command(flatten)]
    pipeline: edm_service::PipelineArgs,
    /// realtime: paced by the wall clock; lockstep: one step per joint command.
    #[arg(long, value_enum, default_value_t = ModeArg::Realtime)]
    mode: ModeArg,
    /// Override control.mode: what acts on the spacecraft.
    #[arg(long, value_enum)]
    control: Option<ControlArg>,
    /// Override wheels.feedforward: external = the service's wheel commands.
    #[arg(long, value_enum)]
    feedforward: Option<FeedforwardArg>,
    /// Override wheels.attitude_feedback (the simulator's attitude PD on the wheels).
    #[arg(long, value_enum)]
    feedback: Option<OnOff>,
    /// Override arm.mode (tracking: computed torque evaluated once per step, held over it).
    #[arg(long, value_enum)]
    arm: Option<ArmArg>,
    /// Override wheels.cluster: a built-in cluster (three_orthogonal, pyramid4) or a file of
    /// `[[wheel]]` tables. With --feedforward external the wheels are the disturbance
    /// service's: without --wheels (and no cluster in --config) edm-sim asks the service for
    /// its cluster; with one, a cluster that differs from the service's is an error.
    #[arg(long)]
    wheels: Option<String>,
    /// --feedforward external without a cluster of its own: how long to wait for the
    /// disturbance service to answer with its wheels (ms).
    #[arg(long, default_value_t = 10_000.0)]
    service_timeout_ms: f64,
    /// Override integrator.step_s (s). In lockstep it must equal the commander's period.
    #[arg(long)]
    step: Option<f64>,
    /// Lockstep: how long a step waits for its wheel command (ms).
    #[arg(long, default_value_t = 200.0)]
    wheel_timeout_ms: f64,
    /// What a step uses when its wheel command is missing.
    #[arg(long, value_enum, default_value_t = TimeoutArg::Zero)]
    on_wheel_timeout: TimeoutArg,
    /// Real time: no joint command for this long holds the arm; no wheel command for this
    /// long applies the timeout action (ms).
    #[arg(long, default_value_t = 100.0)]
    stale_ms: f64,
    /// Real time: simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Real time: most steps one tick runs to catch up after a late wake-up.
    #[arg(long, default_value_t = 10)]
    max_catchup: u64,
    /// Real time: start stepping at the first joint command, or now (arm at q = 0).
    #[arg(long, value_enum, default_value_t = StartArg::OnCommand)]
    start: StartArg,
    /// Write the run summary (counters, step time, lag and wait percentiles) as JSON here at
    /// exit.
    #[arg(long)]
    stats_json: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ModeArg {
    Realtime,
    Lockstep,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ControlArg {
    Free,
    Wheels,
    Jets,
    #[value(name = "wheels+jets")]
    WheelsJets,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FeedforwardArg {
    Kernel,
    External,
    Off,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ArmArg {
    Prescribed,
    Tracking,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TimeoutArg {
    Zero,
    Hold,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum StartArg {
    OnCommand,
    Now,
}

fn main() -> ExitCode {
    edm_process::init_logging("info");
    edm_process::exit_code("edm-sim", run_process(Args::parse()))
}

fn milliseconds(name: &str, ms: f64) -> anyhow::Result<u64> {
    anyhow::ensure!(
        ms.is_finite() && ms > 0.0 && ms <= 3.6e6,
        "--{name} {ms}: must be in (0, 3600000] ms"
    );
    Ok((ms * 1e6).round() as u64)
}

fn sim_config(args: &Args) -> anyhow::Result<SimConfig> {
    let mut c = match &args.config {
        Some(path) => SimConfig::load(path)?,
        None => SimConfig::default(),
    };
    if let Some(m) = args.control {
        c.control.mode = match m {
            ControlArg::Free => ControlMode::Free,
            ControlArg::Wheels => ControlMode::Wheels,
            ControlArg::Jets => ControlMode::Jets,
            ControlArg::WheelsJets => ControlMode::WheelsJets,
        };
    }
    if let Some(f) = args.feedforward {
        c.wheels.feedforward = match f {
            FeedforwardArg::Kernel => Feedforward::Kernel,
            FeedforwardArg::External => Feedforward::External,
            FeedforwardArg::Off => Feedforward::Off,
        };
    }
    if let Some(f) = args.feedback {
        c.wheels.attitude_feedback = f == OnOff::On;
    }
    if let Some(a) = args.arm {
        c.arm.mode = match a {
            ArmArg::Prescribed => ArmMode::Prescribed,
            ArmArg::Tracking => ArmMode::Tracking,
        };
    }
    if let Some(w) = &args.wheels {
        c.wheels.cluster = Some(w.clone());
        c.wheels.wheel = None;
    }
    if let Some(step) = args.step {
        anyhow::ensure!(
            step.is_finite() && step > 0.0 && step <= 1.0,
            "--step {step}: must be in (0, 1] s"
        );
        c.integrator.step_s = step;
    }
    Ok(c)
}

fn feedforward_name(c: &SimConfig) -> &'static str {
    if !c.control.mode.has_wheels() {
        return "none (no wheels)";
    }
    match c.wheels.feedforward {
        Feedforward::Kernel => "kernel (computed in-process; wheel commands ignored)",
        Feedforward::External => "external (the service's wheel commands)",
        Feedforward::Off => "off",
    }
}

/// True if the user chose the wheels: `--wheels`, or `wheels.cluster` / `[[wheels.wheel]]`
/// in the `--config` file (the built-in default's cluster is no choice).
fn wheels_chosen(args: &Args) -> anyhow::Result<bool> {
    if args.wheels.is_some() {
        return Ok(true);
    }
    let Some(path) = &args.config else {
        return Ok(false);
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not TOML", path.display()))?;
    Ok(table
        .get("wheels")
        .and_then(|w| w.as_table())
        .is_some_and(|w| w.contains_key("cluster") || w.contains_key("wheel")))
}

/// The disturbance service's model info (its wheels), waiting for the service to start.
fn ask_service(
    args: &Args,
    settings: &edm_ipc::IpcSettings,
) -> anyhow::Result<edm_msgs::ModelInfoResponse> {
    let timeout = std::time::Duration::from_nanos(milliseconds(
        "service-timeout-ms",
        args.service_timeout_ms,
    )?);
    let node = edm_ipc::IpcNode::create("edm-sim-query", settings)?;
    let bus = edm_bus::Bus::new(&node, &args.pipeline.prefix)?;
    let info = edm_bus::query_model_info(&bus, timeout);
    drop(bus);
    drop(node);
    info.context(
        "--feedforward external applies the disturbance service's wheel commands, so edm-sim \
         takes the service's wheel cluster: start edm-disturbance with the same --prefix and \
         domain, or choose the cluster with --wheels",
    )
}

fn run_process(args: Args) -> anyhow::Result<()> {
    let model = edm_service::load_model(&args.model)?;
    let mut config = sim_config(&args).context("the simulator config")?;
    let settings = args.pipeline.settings()?;
    let mut wheels_label = service_wheels::config_cluster_name(&config);
    let mut wheels_check = None;
    if config.control.mode.has_wheels() && config.wheels.feedforward == Feedforward::External {
        if wheels_chosen(&args)? {
            // Checked against the service's once it answers (the loop asks).
            wheels_check = Some(WheelsCheck {
                name: wheels_label.clone(),
                cluster: config.wheel_cluster_config()?,
            });
        } else {
            let info = ask_service(&args, &settings);
            if info.is_err() {
                edm_process::release_domain(&settings);
            }
            let (name, wheels) = service_wheels::from_info(&info?)?;
            service_wheels::adopt(&mut config, wheels);
            wheels_label = format!("{name} (the disturbance service's)");
        }
    }
    let options = RunOptions {
        prefix: args.pipeline.prefix.clone(),
        mode: match args.mode {
            ModeArg::Realtime => Mode::Realtime,
            ModeArg::Lockstep => Mode::Lockstep,
        },
        core: CoreOptions {
            timeout_action: match args.on_wheel_timeout {
                TimeoutArg::Zero => TimeoutAction::Zero,
                TimeoutArg::Hold => TimeoutAction::Hold,
            },
            ..CoreOptions::default()
        },
        wheel_timeout_ns: milliseconds("wheel-timeout-ms", args.wheel_timeout_ms)?,
        stale_timeout_ns: milliseconds("stale-ms", args.stale_ms)?,
        speed: args.speed,
        max_catchup_steps: args.max_catchup,
        start: match args.start {
            StartArg::OnCommand => StartPolicy::OnCommand,
            StartArg::Now => StartPolicy::Now,
        },
        stats_json: args.stats_json.clone(),
        wheels_check,
        ..RunOptions::default()
    };
    let wheels = if config.control.mode.has_wheels() {
        let cluster = config.wheel_cluster_config()?;
        let names: Vec<&str> = cluster.wheels.iter().map(|w| w.name.as_str()).collect();
        format!(
            "{wheels_label} ({} wheels: {})",
            names.len(),
            names.join(", ")
        )
    } else {
        "none".into()
    };
    let pacing = match options.mode {
        Mode::Lockstep => format!(
            "lockstep (wheel timeout {} ms, then {} torque)",
            args.wheel_timeout_ms,
            options.core.timeout_action.name()
        ),
        Mode::Realtime => format!(
            "realtime (speed {}×, start {}, stale {} ms, catch-up ≤ {} steps/tick)",
            args.speed,
            options.start.name(),
            args.stale_ms,
            args.max_catchup
        ),
    };
    tracing::info!(
        "edm-sim: {pacing}; model {} ({} joints); control {}, arm {}, feedforward {}, attitude \
         feedback {}; wheels {wheels}; step {} s × {} RK4 substeps; config {}",
        model.name(),
        model.dof(),
        config.control.mode.name(),
        config.arm.mode.name(),
        feedforward_name(&config),
        if config.control.mode.has_wheels() && config.wheels.attitude_feedback {
            "on"
        } else {
            "off"
        },
        config.integrator.step_s,
        config.integrator.substeps,
        args.config
            .as_ref()
            .map_or("built-in default".into(), |p| p.display().to_string()),
    );
    tracing::info!("{}", args.pipeline.describe(&settings));
    let s = run(model, &config, &settings, &options)?;
    let c = &s.counters;
    tracing::info!(
        "stopped after {} steps (t = {:.3} s, real-time factor {:.3}); commands {} accepted, {} \
         rejected, {} refused; wheel commands exact {} newer {} missing {} unusable {}; \
         overruns {}; step p50 {} ns p99 {} ns; lag p50 {} ns p99 {} ns max {} ns",
        c.steps,
        s.sim_time_s,
        s.real_time_factor,
        c.commands_accepted,
        c.rejected(),
        c.commands_refused,
        c.wheel_exact,
        c.wheel_newer,
        c.wheel_missing,
        c.wheel_unusable,
        s.overruns,
        s.step_ns.p50,
        s.step_ns.p99,
        s.lag_ns.p50,
        s.lag_ns.p99,
        s.lag_ns.max
    );
    Ok(())
}
