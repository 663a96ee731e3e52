//! `edm demo`: the whole pipeline on a built-in scenario, in a private iceoryx2 domain.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use clap::Args;
use edm_bus::Bus;
use edm_ipc::{IpcNode, IpcSettings, shutdown_requested};
use edm_msgs::{
    DisturbanceReport, Event, EventCode, Health, JointCommand, SaturationWarning, SimState,
    WheelCommand,
};
use edm_numeric::{Profile, ProfiledPath};
use edm_os::now_ns;
use edm_simulation::trajectory::{PiecewiseAccelerationStream, Trajectory};
use edm_simulation::{ControlMode, SimConfig, Simulator};

#[derive(Debug, Args)]
pub(crate) struct DemoArgs {
    /// Model (a built-in name or a file).
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Maneuver duration (s); half-sine velocity profile, as in the paper's Table 2 study.
    #[arg(long, default_value_t = 2.0)]
    duration: f64,
    /// Start configuration (rad), comma separated; default: the paper-like Table 2 move.
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    /// Goal configuration (rad), comma separated.
    #[arg(long, allow_hyphen_values = true)]
    to: Option<String>,
    /// Record the run to this MCAP file (edm-record joins the pipeline before the services
    /// start; the commands then go out at their real 1 kHz rate).
    #[arg(long)]
    record: Option<PathBuf>,
}

/// The two services, stopped (SIGTERM, then waited for) when dropped.
struct Services {
    children: Vec<(String, Child)>,
}

impl Drop for Services {
    fn drop(&mut self) {
        for (_, child) in &mut self.children {
            // SAFETY: kill(2) on our own child.
            unsafe {
                libc::kill(child.id() as i32, libc::SIGTERM);
            }
        }
        for (name, child) in &mut self.children {
            let deadline = Instant::now() + Duration::from_secs(5);
            loop {
                match child.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if Instant::now() < deadline => {
                        std::thread::sleep(Duration::from_millis(10))
                    }
                    _ => {
                        eprintln!("{name} did not stop; killing it");
                        let _ = child.kill();
                        let _ = child.wait();
                        break;
                    }
                }
            }
        }
    }
}

fn sibling(name: &str) -> anyhow::Result<PathBuf> {
    let exe = std::env::current_exe().context("locating edm")?;
    let path = exe
        .parent()
        .map(|d| d.join(name))
        .unwrap_or_else(|| PathBuf::from(name));
    if !path.exists() {
        bail!(
            "{} not found next to edm: build the workspace first (cargo build --release)",
            path.display()
        );
    }
    Ok(path)
}

fn spawn(path: &Path, args: &[&str], settings: &IpcSettings, log: &Path) -> anyhow::Result<Child> {
    Command::new(path)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log)?)
        .env("EDM_IPC_PREFIX", settings.prefix())
        .env("EDM_IPC_ROOT", settings.root_path())
        .env("RUST_LOG", "warn")
        .spawn()
        .with_context(|| format!("starting {}", path.display()))
}

fn rotation_angle(wxyz: &[f64; 4]) -> f64 {
    let v = (wxyz[1] * wxyz[1] + wxyz[2] * wxyz[2] + wxyz[3] * wxyz[3]).sqrt();
    2.0 * v.atan2(wxyz[0].abs())
}

pub(crate) fn run(args: DemoArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.duration.is_finite() && args.duration > 0.0,
        "--duration must be positive"
    );
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let names: Vec<&str> = model.joint_names().collect();
    let default_move = model.name() == "table2_three_link";
    let (lo, hi): (Vec<f64>, Vec<f64>) = model
        .joints()
        .iter()
        .map(|j| j.limits.position.unwrap_or((-1.0, 1.0)))
        .unzip();
    let from = match &args.from {
        Some(t) => crate::values::parse_joint_vector("--from", t, n, &names)?,
        None if default_move => vec![0.3, 0.8, -0.6],
        None => (0..n).map(|j| lo[j] + 0.35 * (hi[j] - lo[j])).collect(),
    };
    let to = match &args.to {
        Some(t) => crate::values::parse_joint_vector("--to", t, n, &names)?,
        None if default_move => vec![1.6, -0.6, 1.2],
        None => (0..n).map(|j| lo[j] + 0.65 * (hi[j] - lo[j])).collect(),
    };
    let trajectory: Trajectory =
        ProfiledPath::between(&from, &to, args.duration, Profile::HalfSine)?.into();
    let step_s = 0.001;
    let steps = (args.duration / step_s).round() as u64 + 1;

    // What free floating would do: the same maneuver, nothing acting on the spacecraft.
    let mut free_config = SimConfig::default();
    free_config.control.mode = ControlMode::Free;
    free_config.integrator.step_s = step_s;
    let mut free = Simulator::with_trajectory(model.clone(), &free_config, trajectory.clone())?;
    for _ in 0..steps {
        free.step()?;
    }
    let free_angle = free.attitude_error_rad();

    // A private domain, so the demo never meets another pipeline.
    let root = std::env::temp_dir().join(format!("edm-demo-{}", std::process::id()));
    std::fs::create_dir_all(&root)?;
    let settings = IpcSettings::builder()
        .prefix(format!("edmdemo{}_", std::process::id()))
        .root_path(root.join("ipc/"))
        .build()?;
    let outcome = pipeline(
        &args.model,
        &model,
        &trajectory,
        (steps, step_s),
        &settings,
        &root,
        args.record.as_deref(),
    );
    // Every process of the domain has stopped: nothing of it may remain in /dev/shm.
    let _ = edm_ipc::release_domain_if_unused(&settings);
    // A listing that fails is an error, not "0 left".
    let listed = settings.list_files();
    let _ = settings.remove_files();
    let _ = std::fs::remove_dir_all(&root);
    let run = outcome?;
    let leftovers = listed
        .context("listing the demo domain's shared-memory files after shutdown")?
        .shm
        .len();

    println!();
    println!(
        "Enhanced Disturbance Map pipeline demo — model {} ({} joints)",
        model.name(),
        n
    );
    println!(
        "  maneuver: {:?} → {:?} rad, {} s half-sine, {} commands at 1 kHz",
        from, to, args.duration, steps
    );
    println!(
        "  processes: edm-disturbance (on-command) → edm-sim (lockstep, wheels from the service's wheel commands), private iceoryx2 domain"
    );
    println!();
    println!(
        "  spacecraft rotation, free floating (no control):   {:>10.4} rad ({:.2}°)",
        free_angle,
        free_angle.to_degrees()
    );
    println!(
        "  spacecraft rotation, wheels fed by the service:     {:>10.3e} rad (largest during the move)",
        run.max_attitude_error
    );
    println!(
        "  largest disturbance rate |Z2 q̇| the service saw:    {:>10.4} rad/s",
        run.max_omega
    );
    println!(
        "  largest σmax (hot-spot index) on the way:           {:>10.4} rad/rad",
        run.max_sigma
    );
    println!(
        "  peak wheel torque applied:                          {:>10.4} N·m",
        run.max_wheel_torque
    );
    println!(
        "  wheel momentum at the end:                          {:>10.4} N·m·s (largest wheel)",
        run.final_wheel_momentum
    );
    println!(
        "  reports {}, saturation warnings {}, rejected commands {}, service slips {}",
        run.reports, run.warnings, run.rejected, run.slips
    );
    println!("  shared-memory files left after shutdown: {leftovers}");
    if let Some(path) = &args.record {
        println!("  recorded to {}", path.display());
    }
    if run.max_attitude_error > 1e-3 {
        bail!(
            "the wheels did not hold the attitude ({:.3e} rad)",
            run.max_attitude_error
        );
    }
    Ok(())
}

/// Starts `edm-record` on the demo's pipeline, writing `path`; stopped when dropped, a
/// moment after the services (so their last messages are in the file).
fn start_recorder(
    path: &Path,
    model_spec: &str,
    settings: &IpcSettings,
    root: &Path,
) -> anyhow::Result<Recorder> {
    let exe = sibling("edm-record")?;
    let out = path.to_str().context("the --record path is not UTF-8")?;
    let child = spawn(
        &exe,
        &[
            "--out", out, "--prefix", "demo", "--model", model_spec, "--quiet",
        ],
        settings,
        &root.join("record.log"),
    )?;
    Ok(Recorder {
        _process: Services {
            children: vec![("edm-record".into(), child)],
        },
    })
}

/// The recorder process (see [`start_recorder`]).
struct Recorder {
    /// Stopped (SIGTERM, waited for) after [`Recorder`]'s own drop.
    _process: Services,
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Let it take what the services published last.
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[derive(Debug, Default)]
struct RunSummary {
    max_attitude_error: f64,
    max_omega: f64,
    max_sigma: f64,
    max_wheel_torque: f64,
    final_wheel_momentum: f64,
    reports: u64,
    warnings: u64,
    rejected: u64,
    slips: u64,
}

fn pipeline(
    model_spec: &str,
    model: &edm_model::Model,
    trajectory: &Trajectory,
    (steps, step_s): (u64, f64),
    settings: &IpcSettings,
    root: &Path,
    record: Option<&Path>,
) -> anyhow::Result<RunSummary> {
    let service = sibling("edm-disturbance")?;
    let simulator = sibling("edm-sim")?;
    let node = IpcNode::create("edm-demo", settings)?;
    let bus = Bus::new(&node, "demo")?;
    let commands = bus.publisher::<JointCommand>()?;
    let states = bus.subscriber::<SimState>()?;
    let health = bus.subscriber::<Health>()?;
    let reports = bus.subscriber::<DisturbanceReport>()?;
    let wheels = bus.subscriber::<WheelCommand>()?;
    let warnings = bus.subscriber::<SaturationWarning>()?;
    let events = bus.subscriber::<Event>()?;
    let step_arg = step_s.to_string();
    // Declared before the services, so dropped (stopped) after them: it records their
    // last events.
    let recorder = match record {
        Some(path) => Some(start_recorder(path, model_spec, settings, root)?),
        None => None,
    };
    if recorder.is_some() {
        // Subscribed before the services start, so it receives their first messages live
        // (not later, from history).
        let deadline = Instant::now() + Duration::from_secs(10);
        while commands.subscriber_count() < 1 {
            if Instant::now() > deadline || shutdown_requested() {
                bail!(
                    "edm-record did not subscribe within 10 s\n{}",
                    std::fs::read_to_string(root.join("record.log")).unwrap_or_default()
                );
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    let _services = Services {
        children: vec![
            (
                "edm-disturbance".into(),
                spawn(
                    &service,
                    &[
                        "--model",
                        model_spec,
                        "--prefix",
                        "demo",
                        "--mode",
                        "on-command",
                    ],
                    settings,
                    &root.join("service.log"),
                )?,
            ),
            (
                "edm-sim".into(),
                spawn(
                    &simulator,
                    &[
                        "--model",
                        model_spec,
                        "--prefix",
                        "demo",
                        "--mode",
                        "lockstep",
                        "--control",
                        "wheels",
                        "--feedforward",
                        "external",
                        "--feedback",
                        "off",
                        "--wheels",
                        "pyramid4",
                        "--step",
                        &step_arg,
                    ],
                    settings,
                    &root.join("sim.log"),
                )?,
            ),
        ],
    };
    let log_tail = |name: &str| std::fs::read_to_string(root.join(name)).unwrap_or_default();
    let wait_for = |what: &str,
                    timeout: Duration,
                    mut ready: Box<dyn FnMut() -> anyhow::Result<bool> + '_>|
     -> anyhow::Result<()> {
        let start = Instant::now();
        while !ready()? {
            if shutdown_requested() {
                bail!("interrupted");
            }
            if start.elapsed() > timeout {
                bail!(
                    "{what} did not come within {timeout:?}\nservice log:\n{}\nsimulator log:\n{}",
                    log_tail("service.log"),
                    log_tail("sim.log")
                );
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        Ok(())
    };
    wait_for(
        "the service's health",
        Duration::from_secs(10),
        Box::new(|| Ok(health.take_latest()?.is_some())),
    )?;
    wait_for(
        "the simulator's initial state",
        Duration::from_secs(10),
        Box::new(|| Ok(states.take_latest()?.is_some_and(|s| s.step == 0))),
    )?;
    if recorder.is_some() {
        // The service, the simulator and the recorder take the commands.
        wait_for(
            "the recorder",
            Duration::from_secs(10),
            Box::new(|| Ok(commands.subscriber_count() >= 3)),
        )?;
    }

    let mut summary = RunSummary::default();
    let n = model.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut latest: Option<SimState> = None;
    // C¹ along the constant-acceleration motion the simulator and the service assume between
    // commands (pointwise samples would jump q̇ a little at every command).
    let mut stream = PiecewiseAccelerationStream::new(trajectory.clone(), step_s);
    let paced_from = now_ns();
    for k in 1..=steps {
        if recorder.is_some() {
            // Real time: one command per step period.
            edm_os::sleep_until_ns(paced_from + (k as f64 * step_s * 1e9) as u64)?;
        }
        stream.next_command(&mut q, &mut qd, &mut qdd);
        let cmd = JointCommand::new(k, now_ns(), &q, &qd, &qdd).context("building a command")?;
        commands.publish(cmd)?;
        // Lockstep: the simulator answers each accepted command with the state of one step.
        let deadline = Instant::now() + Duration::from_secs(5);
        loop {
            states.poll_all(|s| latest = Some(*s))?;
            if latest.is_some_and(|s| s.step >= k) {
                break;
            }
            if Instant::now() > deadline || shutdown_requested() {
                bail!(
                    "the simulator did not step for command {k}\nsimulator log:\n{}",
                    log_tail("sim.log")
                );
            }
            std::hint::spin_loop();
        }
        let s = latest.unwrap_or(SimState::ZERO);
        summary.max_attitude_error = summary
            .max_attitude_error
            .max(rotation_angle(&s.attitude_wxyz));
        let m = (s.wheel_count as usize).min(edm_msgs::MAX_WHEELS);
        summary.final_wheel_momentum = s.wheel_momentum_nms[..m]
            .iter()
            .fold(0.0, |a, h| a.max(h.abs()));
        reports.poll_all(|r| {
            summary.reports += 1;
            let w = &r.omega_b_rad_s;
            summary.max_omega = summary
                .max_omega
                .max((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt());
            summary.max_sigma = summary.max_sigma.max(r.sigma_max);
        })?;
        wheels.poll_all(|w| {
            summary.max_wheel_torque = w
                .applied()
                .iter()
                .fold(summary.max_wheel_torque, |a, u| a.max(u.abs()));
        })?;
    }
    warnings.take_all(|_| summary.warnings += 1)?;
    events.take_all(|e| {
        if e.code == EventCode::CommandRejected.code() {
            summary.rejected += 1;
        }
    })?;
    std::thread::sleep(Duration::from_millis(120));
    if let Some(h) = health.take_latest()? {
        summary.slips = h.cycle_slips;
        summary.rejected = summary.rejected.max(h.rejected());
    }
    Ok(summary)
}
