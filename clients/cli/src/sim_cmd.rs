//! `edm sim`: run a whole joint trajectory through the simulator in-process and print the
//! final state and the figures of merit.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, ValueEnum};
use edm_simulation::{
    ArmMode, ControlMode, Feedforward, LimitKind, SimConfig, Simulator, trajectory::parse_csv,
};
use serde_json::json;

use crate::Format;

/// What acts on the spacecraft.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ModeArg {
    /// Nothing: a free-floating spacecraft, no wheels, no jets.
    Free,
    /// Reaction wheels: feedforward from the disturbance kernel (and the attitude PD if on).
    Wheels,
    /// Reaction jets: attitude and position PD; fuel is counted.
    Jets,
    /// Wheels for the attitude; jets hold the position and back the wheels up beyond
    /// jets.backup_attitude_deadband_rad.
    #[value(name = "wheels+jets")]
    WheelsJets,
}

/// How the arm moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ArmArg {
    /// The trajectory is imposed exactly; the joint efforts it needs are reported.
    Prescribed,
    /// A computed-torque controller follows the trajectory (gains in the config's [arm]).
    Tracking,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum OnOff {
    On,
    Off,
}

#[derive(Debug, Args)]
#[command(
    after_long_help = "Output: attitude_quat_wxyz (unit quaternion, body to inertial \
axes), rotation_vector (rad), position_n (m, spacecraft frame origin, inertial axes), fuel \
(kg of propellant: rotational = ∫|τ|/(arm·Isp·g0) dt, translational = ∫|F|/(Isp·g0) dt, \
total; zero without jets), max_attitude_error_rad (from the initial attitude), \
rotational_disturbance_rad (∫|ω_b| dt), momentum_drift (relative; jet impulses accounted \
for), joint_tracking_error_max (rad or m), wheel clipping (which wheel, which limit, when) \
and the real-time factor. JSON adds the final state (q, q̇, joint efforts, wheel speeds and \
momenta, total momentum, kinetic energy, work). Build with --release for speed; a progress \
bar shows on long runs when stderr is a terminal."
)]
pub(crate) struct SimArgs {
    /// Model: a .toml or .urdf file, or a built-in name.
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Joint trajectory CSV. Header `t,<joint names…>` (every joint of the model once, any
    /// order); rows: time (s, strictly increasing) then joint positions (rad, or m for
    /// prismatic joints). Lines starting with # are comments. Interpolated by a clamped cubic
    /// spline (C², the arm at rest at both ends); the first row is held before its time, the
    /// last after it. The simulation starts at t = 0 s and ends at the last time (+ --settle).
    #[arg(long)]
    trajectory: PathBuf,
    /// What acts on the spacecraft.
    #[arg(long, value_enum, default_value_t = ModeArg::Free)]
    mode: ModeArg,
    /// How the arm moves.
    #[arg(long, value_enum, default_value_t = ArmArg::Prescribed)]
    arm: ArmArg,
    /// Wheel feedforward u = G⁺ τ_w,b (N·m per wheel), from the commanded q, q̇, q̈ by the
    /// disturbance kernel [default: the config's wheels.feedforward, built-in: on].
    #[arg(long, value_enum)]
    feedforward: Option<OnOff>,
    /// Attitude PD feedback added to the wheel command (gains: wheels.attitude_bandwidth_rad_s,
    /// wheels.attitude_damping_ratio) [default: the config's wheels.attitude_feedback,
    /// built-in: on].
    #[arg(long, value_enum)]
    feedback: Option<OnOff>,
    /// Simulator config (TOML) laid over the built-in default (configs/sim/default.toml): step
    /// (s), RK4 substeps, initial state, gains (rad/s, 1), the wheel cluster (built-in
    /// three_orthogonal or pyramid4, or a file of [[wheel]] tables; N·m, N·m·s, W, rad/s) and
    /// jets (Isp s, moment arm m, limits N and N·m, minimum impulse N·s).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Extra simulated time after the trajectory ends (s), e.g. to watch a drift.
    #[arg(long, default_value_t = 0.0)]
    settle: f64,
    /// Output format: text, or json (the keys listed below and the final state).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// One (wheel, limit) pair's clipping over the run.
struct ClipSummary {
    wheel: usize,
    limit: LimitKind,
    first_s: f64,
    last_s: f64,
    steps: u64,
    episodes: usize,
    max_clipped_nm: f64,
}

/// Most steps one `edm sim` run may take (2.8 hours of simulated time at the default 1 ms
/// step), so a huge `--settle` or trajectory time is
/// an error instead of an endless run.
const MAX_SIM_STEPS: u64 = 10_000_000;

pub(crate) fn run(args: SimArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.settle.is_finite() && args.settle >= 0.0,
        "--settle must be a non-negative number of seconds"
    );
    let model = crate::load_model(&args.model)?;
    let names: Vec<&str> = model.joint_names().collect();
    let file = std::fs::File::open(&args.trajectory)
        .with_context(|| format!("opening the trajectory {}", args.trajectory.display()))?;
    let trajectory = parse_csv(std::io::BufReader::new(file), &names)
        .with_context(|| format!("reading the trajectory {}", args.trajectory.display()))?;
    let mut config = match &args.config {
        Some(p) => SimConfig::load(p)?,
        None => SimConfig::default(),
    };
    config.control.mode = match args.mode {
        ModeArg::Free => ControlMode::Free,
        ModeArg::Wheels => ControlMode::Wheels,
        ModeArg::Jets => ControlMode::Jets,
        ModeArg::WheelsJets => ControlMode::WheelsJets,
    };
    config.arm.mode = match args.arm {
        ArmArg::Prescribed => ArmMode::Prescribed,
        ArmArg::Tracking => ArmMode::Tracking,
    };
    match args.feedforward {
        Some(OnOff::On) => config.wheels.feedforward = Feedforward::Kernel,
        Some(OnOff::Off) => config.wheels.feedforward = Feedforward::Off,
        None => {}
    }
    if config.wheels.feedforward == Feedforward::External {
        // Nothing outside feeds an offline run.
        config.wheels.feedforward = Feedforward::Off;
    }
    if let Some(f) = args.feedback {
        config.wheels.attitude_feedback = f == OnOff::On;
    }
    let last = trajectory.end_time();
    anyhow::ensure!(
        last > 0.0,
        "the trajectory {} ends at t = {last} s: the simulation starts at t = 0 s, so there \
         is nothing to simulate (shift its times)",
        args.trajectory.display()
    );
    let end = last + args.settle;
    let mut sim = Simulator::with_trajectory(model, &config, trajectory.into())
        .context("setting up the simulator")?;
    let steps_f = (end / sim.step_s()).ceil();
    anyhow::ensure!(
        steps_f <= MAX_SIM_STEPS as f64,
        "{end:e} s (the trajectory's {last:e} s + --settle {:e} s) at a step of {:e} s is \
         {steps_f:e} steps, more than the limit of {MAX_SIM_STEPS}: shorten --settle or the \
         trajectory, or lengthen the step",
        args.settle,
        sim.step_s()
    );
    let steps = steps_f as u64;
    let progress = (std::io::stderr().is_terminal() && steps >= 20_000).then(|| {
        let bar = indicatif::ProgressBar::new(steps);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps ({percent}%), {elapsed} elapsed, {eta} left",
        ) {
            bar.set_style(style);
        }
        bar
    });
    let start = Instant::now();
    for k in 0..steps {
        sim.step()
            .with_context(|| format!("step {k} (t = {:.6} s)", sim.time()))?;
        if let Some(bar) = &progress
            && k % 1000 == 999
        {
            bar.inc(1000);
        }
    }
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    let wall = start.elapsed().as_secs_f64();
    print(&args, &config, &sim, wall)
}

fn clip_summary(sim: &Simulator) -> Vec<ClipSummary> {
    let mut out: Vec<ClipSummary> = Vec::new();
    for e in sim.clip_episodes() {
        match out
            .iter_mut()
            .find(|s| s.wheel == e.wheel && s.limit == e.limit)
        {
            Some(s) => {
                s.last_s = e.end_s;
                s.steps += e.steps;
                s.episodes += 1;
                s.max_clipped_nm = s.max_clipped_nm.max(e.max_clipped_nm);
            }
            None => out.push(ClipSummary {
                wheel: e.wheel,
                limit: e.limit,
                first_s: e.start_s,
                last_s: e.end_s,
                steps: e.steps,
                episodes: 1,
                max_clipped_nm: e.max_clipped_nm,
            }),
        }
    }
    out
}

fn print(args: &SimArgs, config: &SimConfig, sim: &Simulator, wall: f64) -> anyhow::Result<()> {
    let s = sim.state();
    let m = sim.metrics();
    let attitude = sim.attitude();
    let rv = attitude.scaled_axis();
    let fuel = s.fuel;
    let wheel_names = sim.wheel_names();
    let clips = clip_summary(sim);
    let saturated: Vec<_> = sim
        .severity_changes()
        .iter()
        .filter(|c| c.to == "saturated")
        .collect();
    // A run too short to time has no real-time factor (not an infinite one).
    let rtf = (wall > 0.0).then(|| s.time_s / wall);
    crate::values::ensure_finite(
        [("simulated time", s.time_s)]
            .into_iter()
            .chain(s.attitude_wxyz.iter().map(|&v| ("attitude", v)))
            .chain(s.position_n_m.iter().map(|&v| ("spacecraft position", v)))
            .chain(s.velocity_b_m_s.iter().map(|&v| ("spacecraft velocity", v)))
            .chain(
                s.angular_velocity_b_rad_s
                    .iter()
                    .map(|&v| ("spacecraft angular velocity", v)),
            )
            .chain(
                s.q.iter()
                    .chain(&s.qd)
                    .chain(&s.qdd)
                    .map(|&v| ("joint state", v)),
            )
            .chain(s.wheel_speed_rad_s.iter().map(|&v| ("wheel speed", v)))
            .chain(
                s.wheel_momentum_n_m_s
                    .iter()
                    .map(|&v| ("wheel momentum", v)),
            )
            .chain([
                ("rotational fuel", fuel.rotational_kg),
                ("translational fuel", fuel.translational_kg),
                ("rotational disturbance", s.rotational_disturbance_rad),
                ("largest attitude error", m.max_attitude_error_rad),
            ]),
        &format!("the trajectory {} or the config", args.trajectory.display()),
    )?;
    let feedforward = match (sim.mode().has_wheels(), config.wheels.feedforward) {
        (false, _) => "n/a",
        (true, Feedforward::Kernel) => "on",
        (true, _) => "off",
    };
    match args.format {
        Format::Json => {
            let out = json!({
                "model": sim.model().name(),
                "mode": sim.mode().name(),
                "arm": sim.arm_mode().name(),
                "feedforward": feedforward,
                "attitude_feedback": config.wheels.attitude_feedback,
                "duration_s": s.time_s,
                "step_s": sim.step_s(),
                "steps": sim.steps(),
                "attitude_quat_wxyz": s.attitude_wxyz,
                "rotation_vector": [rv.x, rv.y, rv.z],
                "position_n": s.position_n_m,
                "fuel": {
                    "rotational": fuel.rotational_kg,
                    "translational": fuel.translational_kg,
                    "total": fuel.total_kg(),
                },
                "max_attitude_error_rad": m.max_attitude_error_rad,
                "rotational_disturbance_rad": s.rotational_disturbance_rad,
                "momentum_drift": m.momentum_drift(),
                "joint_tracking_error_max": m.joint_tracking_error_max,
                "final_state": s,
                "wheels": {
                    "names": wheel_names,
                    "clipping": clips.iter().map(|c| json!({
                        "wheel": c.wheel, "name": wheel_names[c.wheel], "limit": c.limit.name(),
                        "first_s": c.first_s, "last_s": c.last_s, "steps": c.steps,
                        "episodes": c.episodes, "max_clipped_nm": c.max_clipped_nm,
                    })).collect::<Vec<_>>(),
                    "saturations": saturated.iter().map(|c| json!({
                        "time_s": c.time_s, "wheel": c.wheel, "name": wheel_names[c.wheel], "kind": c.kind,
                    })).collect::<Vec<_>>(),
                    "dropped_events": sim.dropped_events(),
                },
                "jets": {
                    "force_limited_steps": m.jet_force_limited_steps,
                    "torque_limited_steps": m.jet_torque_limited_steps,
                },
                "arm_effort_clipped_steps": m.effort_clipped_steps,
                "wall_time_s": wall,
                "real_time_factor": rtf,
                "units": {
                    "attitude_quat_wxyz": "unit quaternion (w, x, y, z), body axes to inertial axes",
                    "rotation_vector": "rad, the attitude as a rotation vector (inertial = body components)",
                    "position_n": "m, spacecraft frame origin, inertial axes",
                    "fuel": "kg of propellant; rotational = ∫|τ|/(arm·Isp·g0) dt, translational = ∫|F|/(Isp·g0) dt",
                    "max_attitude_error_rad": "rad, largest rotation from the initial attitude",
                    "rotational_disturbance_rad": "rad, ∫|ω_b| dt",
                    "momentum_drift": "1, largest momentum-balance residual (jet impulse included) over the largest momentum scale",
                    "joint_tracking_error_max": "rad or m, largest |q − q_cmd|",
                    "real_time_factor": "simulated time / wall time",
                },
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Format::Text => {
            println!(
                "model {}, mode {}, arm {}, feedforward {feedforward}, attitude feedback {}: {:.3} s in {} steps of {} s",
                sim.model().name(),
                sim.mode().name(),
                sim.arm_mode().name(),
                if config.wheels.attitude_feedback {
                    "on"
                } else {
                    "off"
                },
                s.time_s,
                sim.steps(),
                sim.step_s()
            );
            let [w, x, y, z] = s.attitude_wxyz;
            println!("attitude (w, x, y, z):        {w:.9} {x:.9} {y:.9} {z:.9}");
            println!(
                "rotation vector:              {:.6e} {:.6e} {:.6e} rad ({:.4} deg)",
                rv.x,
                rv.y,
                rv.z,
                rv.norm().to_degrees()
            );
            let [px, py, pz] = s.position_n_m;
            println!("position (inertial):          {px:.6e} {py:.6e} {pz:.6e} m");
            println!(
                "fuel (kg of propellant):      rotational {:.6e}, translational {:.6e}, total {:.6e}",
                fuel.rotational_kg,
                fuel.translational_kg,
                fuel.total_kg()
            );
            println!(
                "max attitude error:           {:.6e} rad",
                m.max_attitude_error_rad
            );
            println!(
                "rotational disturbance ∫|ω|:  {:.6e} rad",
                s.rotational_disturbance_rad
            );
            println!("momentum drift (relative):    {:.3e}", m.momentum_drift());
            println!(
                "joint tracking error max:     {:.3e} rad or m",
                m.joint_tracking_error_max
            );
            for c in &clips {
                println!(
                    "wheel {} ({}): {} limit clipped {} steps in {} episodes, {:.3}–{:.3} s, up to {:.4} N·m",
                    c.wheel,
                    wheel_names[c.wheel],
                    c.limit.name(),
                    c.steps,
                    c.episodes,
                    c.first_s,
                    c.last_s,
                    c.max_clipped_nm
                );
            }
            for c in &saturated {
                println!(
                    "wheel {} ({}): {} saturated at {:.3} s",
                    c.wheel, wheel_names[c.wheel], c.kind, c.time_s
                );
            }
            match rtf {
                Some(rtf) => println!("wall time {wall:.3} s ({rtf:.0}× real time)"),
                None => println!("wall time {wall:.3} s"),
            }
        }
    }
    Ok(())
}
