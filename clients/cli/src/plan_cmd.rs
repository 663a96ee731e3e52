//! `edm plan`: a joint trajectory by one of the EDM path methods, with its metrics.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use edm_plan::ee::{BaseMode, EeTask, solve_position_ik};
use edm_plan::hotspot::{HotSpotOptions, hot_spot_path};
use edm_plan::metrics::shortest_duration_within_rate_limits;
use edm_plan::path::{JointPath, StraightPath};
use edm_plan::relocate::relocate_path;
use edm_plan::zero::{ee_goal_path, joint_goal_path};
use edm_plan::{Profile, SpacecraftPose, Timing, compute_metrics, time_parameterize};
use nalgebra::Vector3;
use serde_json::{Value, json};

use crate::Format;
use crate::values::{ensure_finite, largest, parse_joint_vector};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// The straight line in joint space.
    Straight,
    /// Least ∫|Z2 dq| + λ·length, by graph search on the map (2 or 3 joints).
    HotSpot,
    /// Rotate the spacecraft about the start end-effector point so that the goal lies on the
    /// start's zero-disturbance line, then follow it (planar, 2 joints).
    Relocate,
    /// Stay in Ker(Z2) (redundant arms): towards --to (the paper's method) or to --to-ee.
    ZeroDisturbance,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ProfileArg {
    /// Constant acceleration to the midpoint, then constant deceleration.
    ConstantAcceleration,
    /// Half-sine velocity.
    HalfSine,
    /// Minimum jerk (quintic).
    MinimumJerk,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Base {
    /// Spacecraft held in place (spacecraft-held Jacobian).
    Held,
    /// Free floating at zero momentum (generalized Jacobian; centre of mass fixed).
    FreeFloating,
}

#[derive(Debug, Args)]
pub(crate) struct PlanArgs {
    /// Model: a .toml or .urdf file, or a built-in name.
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    #[arg(long, value_enum)]
    method: Method,
    /// Start configuration (rad or m, model order), e.g. --from=-0.5,1,0.2
    #[arg(long, allow_hyphen_values = true)]
    from: String,
    /// Goal configuration (rad or m, model order).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "to_ee")]
    to: Option<String>,
    /// Goal end-effector position in inertial axes (m): X,Y (planar) or X,Y,Z. The spacecraft
    /// starts at the inertial origin with body axes = inertial axes.
    #[arg(long, allow_hyphen_values = true)]
    to_ee: Option<String>,
    /// End-effector frame (default: the model's end effector).
    #[arg(long)]
    ee: Option<String>,
    /// Spacecraft during zero-disturbance end-effector paths.
    #[arg(long, value_enum, default_value_t = Base::Held)]
    base: Base,
    /// Duration of the motion (s), or `auto`: the shortest at which the path and profile stay
    /// within the model's joint velocity and acceleration limits.
    #[arg(long, default_value = "1", value_parser = parse_duration, allow_hyphen_values = true)]
    duration: DurationArg,
    /// Velocity profile along the path.
    #[arg(long, value_enum, default_value_t = ProfileArg::ConstantAcceleration)]
    profile: ProfileArg,
    /// Sample period of the trajectory (s); at most
    /// `edm_plan::trajectory::MAX_TRAJECTORY_SAMPLES` samples over the duration.
    #[arg(long, default_value_t = 1e-3, value_parser = parse_sample_period)]
    sample_period: f64,
    /// Write the trajectory as CSV (header t,<joint names…>; s, rad).
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// `--duration`: seconds, or sized by the joint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
enum DurationArg {
    Seconds(f64),
    Auto,
}

fn parse_duration(text: &str) -> Result<DurationArg, String> {
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(DurationArg::Auto);
    }
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(DurationArg::Seconds(s)),
        _ => Err(format!(
            "'{text}': give a positive number of seconds or `auto`"
        )),
    }
}

fn parse_sample_period(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!("'{text}': give a positive number of seconds")),
    }
}

/// Checks the sample count of a timing up front, naming the options (not only the library's
/// quantities) in the error.
fn check_samples(timing: &Timing) -> anyhow::Result<()> {
    edm_plan::trajectory::sample_count(timing)
        .map(|_| ())
        .context("--duration / --sample-period: give a longer sample period or a shorter duration")
}

pub(crate) fn run(args: PlanArgs) -> anyhow::Result<()> {
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let names: Vec<&str> = model.joint_names().collect();
    let from = parse_joint_vector("--from", &args.from, n, &names)?;
    let to = args
        .to
        .as_deref()
        .map(|t| parse_joint_vector("--to", t, n, &names))
        .transpose()?;
    let goal_ee: Option<Vec<f64>> = args
        .to_ee
        .as_deref()
        .map(|t| {
            let v: Vec<f64> = t
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .context("--to-ee: not a number")?;
            if !(2..=3).contains(&v.len()) || v.iter().any(|x| !x.is_finite()) {
                bail!("--to-ee: give X,Y or X,Y,Z (m)");
            }
            Ok(v)
        })
        .transpose()?;
    if to.is_none() && goal_ee.is_none() {
        bail!("give a goal: --to Q or --to-ee X,Y[,Z]");
    }
    let frame = match &args.ee {
        Some(name) => model
            .frame_index(name)
            .with_context(|| format!("--ee: no frame '{name}'"))?,
        None => model.end_effector(),
    };
    let pose = SpacecraftPose::default();
    let dims = goal_ee.as_ref().map_or(2, Vec::len);
    let goal_n = match (&goal_ee, &to) {
        (Some(v), _) => Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0)),
        (None, Some(q)) => {
            let mut kin = edm_plan::ee::EeKinematics::new(
                &model,
                EeTask {
                    frame,
                    pose,
                    dims: 3,
                    mode: BaseMode::Held,
                },
                q,
            )?;
            kin.position_n(q)?
        }
        (None, None) => unreachable_goal()?,
    };
    let timing = Timing {
        duration_s: 1.0,
        profile: match args.profile {
            ProfileArg::ConstantAcceleration => Profile::ConstantAcceleration,
            ProfileArg::HalfSine => Profile::HalfSine,
            ProfileArg::MinimumJerk => Profile::MinimumJerk,
        },
        sample_period_s: args.sample_period,
    };
    let joint_names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let goal_q = || -> anyhow::Result<Vec<f64>> {
        match &to {
            Some(q) => Ok(q.clone()),
            None => Ok(solve_position_ik(
                &model, frame, pose, dims, &goal_n, &from,
            )?),
        }
    };
    let mut final_pose = pose;
    let (mut path, report): (Box<dyn JointPath>, Value) = match args.method {
        Method::Straight => {
            let p = StraightPath {
                from: from.clone(),
                to: goal_q()?,
            };
            (Box::new(p), json!({}))
        }
        Method::HotSpot => {
            let (p, r) = hot_spot_path(&model, &from, &goal_q()?, &HotSpotOptions::default())?;
            (Box::new(p), serde_json::to_value(&r)?)
        }
        Method::Relocate => {
            let (p, r, pose1) = relocate_path(&model, &from, goal_n, pose, frame, to.as_deref())?;
            final_pose = pose1;
            (Box::new(p), serde_json::to_value(&r)?)
        }
        Method::ZeroDisturbance => match (&goal_ee, &to) {
            (Some(_), _) => {
                let mode = match args.base {
                    Base::Held => BaseMode::Held,
                    Base::FreeFloating => BaseMode::FreeFloating,
                };
                let task = EeTask {
                    frame,
                    pose,
                    dims,
                    mode,
                };
                let (p, r) = ee_goal_path(&model, &from, task, goal_n)?;
                (Box::new(p), serde_json::to_value(&r)?)
            }
            (None, Some(q)) => {
                let (p, r) = joint_goal_path(&model, &from, q)?;
                (Box::new(p), serde_json::to_value(&r)?)
            }
            (None, None) => unreachable_goal()?,
        },
    };
    let mut timed = |duration_s: f64| -> anyhow::Result<_> {
        let timing = Timing {
            duration_s,
            ..timing
        };
        check_samples(&timing)?;
        Ok(time_parameterize(
            path.as_mut(),
            timing,
            joint_names.clone(),
        )?)
    };
    let traj = match args.duration {
        DurationArg::Seconds(s) => timed(s)?,
        DurationArg::Auto => {
            let first = timed(1.0)?;
            let Some(t) = shortest_duration_within_rate_limits(&model, &first) else {
                bail!(
                    "--duration auto: the model gives no joint velocity or acceleration limit \
                     to size the motion by; give the duration in seconds"
                );
            };
            timed(t)?
        }
    };
    // End-effector error, recomputed from the last sample.
    let end = traj.q.last().context("empty trajectory")?;
    let mode = if args.method == Method::ZeroDisturbance && args.base == Base::FreeFloating {
        BaseMode::FreeFloating
    } else {
        BaseMode::Held
    };
    let mut kin = edm_plan::ee::EeKinematics::new(
        &model,
        EeTask {
            frame,
            pose: final_pose,
            dims: 3,
            mode,
        },
        &from,
    )?;
    let x_end = kin.position_n(end)?;
    let ee_error = (0..dims)
        .map(|i| (x_end[i] - goal_n[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let inputs = format!(
        "{}, {} or --duration {}",
        largest("--from", &from),
        to.as_deref()
            .map_or_else(|| "--to-ee".to_owned(), |t| largest("--to", t)),
        traj.duration()
    );
    // A kernel failure here (e.g. infinite accelerations of a tiny --duration) names the
    // options, not only the kernel's quantity.
    let metrics = compute_metrics(&model, &traj, Some(ee_error))
        .with_context(|| format!("the plan's metrics overflowed: {inputs} are out of range"))?;
    ensure_finite(
        [
            ("rotational disturbance", metrics.rotational_disturbance_rad),
            ("peak |ω|", metrics.peak_omega_rad_s),
            ("peak wheel torque", metrics.peak_wheel_torque_nm),
            ("peak wheel momentum", metrics.peak_wheel_momentum_nms),
            ("joint path length", metrics.path_length_rad),
            ("peak joint speed", metrics.peak_joint_speed),
            ("peak joint acceleration", metrics.peak_joint_acceleration),
            ("end-effector error", ee_error),
        ]
        .into_iter()
        .chain(traj.q.iter().flatten().map(|&v| ("trajectory position", v)))
        .chain(traj.qd.iter().flatten().map(|&v| ("trajectory rate", v)))
        .chain(
            traj.qdd
                .iter()
                .flatten()
                .map(|&v| ("trajectory acceleration", v)),
        ),
        &inputs,
    )?;
    if let Some(path) = &args.out {
        let nm: Vec<&str> = traj.joint_names.iter().map(String::as_str).collect();
        edm_map::pathfile::write_path_csv(path, &nm, &traj.t, &traj.q)?;
    }
    match args.format {
        Format::Json => {
            for e in &metrics.limit_excesses {
                tracing::warn!("the trajectory exceeds a joint limit: {e}");
            }
            let out = json!({
                "model": model.name(),
                "method": format!("{:?}", args.method),
                "joint_names": traj.joint_names,
                "trajectory": traj.rows(),
                "metrics": metrics,
                "report": report,
                "goal_ee_n": [goal_n.x, goal_n.y, goal_n.z],
                "units": {"t": "s", "q": "rad (m for prismatic joints)", "rotational_disturbance_rad": "rad", "peak_omega_rad_s": "rad/s", "peak_wheel_torque_nm": "N·m", "peak_wheel_momentum_nms": "N·m·s", "ee_error_m": "m", "peak_joint_speed": "rad/s (m/s)", "peak_joint_acceleration": "rad/s² (m/s²)"},
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Format::Text => {
            println!(
                "model {} — method {:?}, {} samples over {} s",
                model.name(),
                args.method,
                traj.len(),
                traj.duration()
            );
            println!(
                "  rotational disturbance ∫|Z2 q̇|dt: {:.6e} rad",
                metrics.rotational_disturbance_rad
            );
            println!("  peak |ω|: {:.6e} rad/s", metrics.peak_omega_rad_s);
            println!(
                "  peak wheel torque |τ_w,b|: {:.6e} N·m, momentum |h_w,b|: {:.6e} N·m·s",
                metrics.peak_wheel_torque_nm, metrics.peak_wheel_momentum_nms
            );
            println!(
                "  joint path length: {:.6} rad; end-effector error {:.3e} m",
                metrics.path_length_rad, ee_error
            );
            println!(
                "  peak joint speed {:.4} rad/s, acceleration {:.4} rad/s²",
                metrics.peak_joint_speed, metrics.peak_joint_acceleration
            );
            if metrics.limit_excesses.is_empty() {
                println!(
                    "  joint limits: within the model's position, velocity and acceleration limits"
                );
            }
            for e in &metrics.limit_excesses {
                println!("  joint limits EXCEEDED: {e}");
            }
            println!("  fuel: needs the simulator's lockstep mode");
            if report != json!({}) {
                println!("  report: {report}");
            }
        }
    }
    Ok(())
}

fn unreachable_goal<T>() -> anyhow::Result<T> {
    bail!("give a goal: --to Q or --to-ee X,Y[,Z]")
}
