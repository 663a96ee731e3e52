//! `edm plan`: a joint trajectory by one of the EDM path methods, with its metrics — planned
//! here, or by a running `edm-planner` (`--via-planner`), both with edm-plan's one entry
//! point ([`edm_plan::plan`]), so both print the same result.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use edm_plan::{
    BaseMode, DurationSpec, EeAxes, Goal, Method, PlanProblem, PlanStatus, Profile, TimingLaw,
};

use crate::Format;
use crate::ipc_args::PipelineArgs;
use crate::plan_output::{self, Outcome};
use crate::values::parse_joint_vector;

/// Exit code when the plan stops short of its joint goal (the paper's joint-goal method; the
/// trajectory is still printed and written).
pub(crate) const EXIT_STOPPED_SHORT: u8 = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MethodArg {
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
    /// The lowest peak wheel torque over the duration, keeping every joint's speed and
    /// acceleration within the constant-acceleration profile's peaks (edm_plan::peak_timing).
    MinPeakTorque,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Base {
    /// Spacecraft held in place (spacecraft-held Jacobian).
    Held,
    /// Free floating at zero momentum (generalized Jacobian; centre of mass fixed).
    FreeFloating,
}

/// Plan a joint trajectory. Exit codes: 0 planned and reached, 3 planned but stopped short of
/// the joint goal (the zero-disturbance joint-goal method; the trajectory is still printed),
/// 1 not planned (the error says why).
#[derive(Debug, Args)]
pub(crate) struct PlanArgs {
    /// Model: a .toml or .urdf file, or a built-in name.
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Start configuration (rad or m, model order), e.g. --from=-0.5,1,0.2
    #[arg(long, allow_hyphen_values = true)]
    from: String,
    /// Goal configuration (rad or m, model order).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "to_ee")]
    to: Option<String>,
    /// Goal end-effector position in inertial axes (m): X,Y,Z (a spatial arm) or X,Y (an arm
    /// planar about z; a Z given must lie in its plane). The spacecraft starts at the
    /// inertial origin with body axes = inertial axes.
    #[arg(long, allow_hyphen_values = true)]
    to_ee: Option<String>,
    /// Inertial axes the end-effector goal constrains: x,y or x,y,z (default: every axis of
    /// the arm — x,y planar, x,y,z spatial). x,y on a spatial arm takes --to-ee X,Y.
    #[arg(long, requires = "to_ee")]
    ee_axes: Option<String>,
    /// End-effector frame (default: the model's end effector; the output names it).
    #[arg(long)]
    ee: Option<String>,
    /// Spacecraft during zero-disturbance end-effector paths.
    #[arg(long, value_enum, default_value_t = Base::Held)]
    base: Base,
    /// Duration of the motion (s), or `auto`: the shortest at which the path and profile stay
    /// within the model's joint velocity and acceleration limits.
    #[arg(long, default_value = "1", value_parser = parse_duration, allow_hyphen_values = true)]
    duration: DurationSpec,
    /// Velocity profile along the path, or `min-peak-torque`: the lowest peak wheel torque
    /// within the constant-acceleration profile's joint-rate peaks.
    #[arg(long, value_enum, default_value_t = ProfileArg::ConstantAcceleration)]
    profile: ProfileArg,
    /// Largest sample spacing of the trajectory (s); at most
    /// `edm_plan::trajectory::MAX_TRAJECTORY_SAMPLES` samples over the duration.
    #[arg(long, default_value_t = 1e-3, value_parser = parse_sample_period)]
    sample_period: f64,
    /// Write the trajectory as CSV (header t,<joint names…>; s, rad).
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    /// Text output: add the method's report and every joint-limit excess; a refusal: the
    /// attempts behind it.
    #[arg(long)]
    verbose: bool,
    /// Send the request to a running `edm-planner` (on --prefix) instead of planning here;
    /// it plans with the same code and prints the same result.
    #[arg(long)]
    via_planner: bool,
    /// With --via-planner: the planner also streams the trajectory as joint commands into
    /// the pipeline (edm-disturbance → edm-sim; watch with `edm monitor`).
    #[arg(long, requires = "via_planner")]
    fly: bool,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

fn parse_duration(text: &str) -> Result<DurationSpec, String> {
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(DurationSpec::Auto);
    }
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(DurationSpec::Seconds(s)),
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

/// The problem the options describe.
fn problem(args: &PlanArgs, model: &edm_model::Model) -> anyhow::Result<PlanProblem> {
    let n = model.dof();
    let names: Vec<&str> = model.joint_names().collect();
    let from = parse_joint_vector("--from", &args.from, n, &names)?;
    let goal = match (&args.to, &args.to_ee) {
        (Some(t), _) => Goal::Joints(parse_joint_vector("--to", t, n, &names)?),
        (None, Some(t)) => {
            let coordinates: Vec<f64> = t
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("--to-ee {t}: not a list of numbers"))?;
            if !(2..=3).contains(&coordinates.len()) || coordinates.iter().any(|x| !x.is_finite()) {
                bail!("--to-ee {t}: give X,Y,Z or, for a planar arm, X,Y (finite, m)");
            }
            let axes = args
                .ee_axes
                .as_deref()
                .map(|a| {
                    EeAxes::parse(a).with_context(|| format!("--ee-axes {a}: give x,y or x,y,z"))
                })
                .transpose()?;
            Goal::EndEffector { coordinates, axes }
        }
        (None, None) => bail!("give a goal: --to Q or --to-ee X,Y,Z"),
    };
    Ok(PlanProblem {
        method: match args.method {
            MethodArg::Straight => Method::Straight,
            MethodArg::HotSpot => Method::HotSpot,
            MethodArg::Relocate => Method::Relocate,
            MethodArg::ZeroDisturbance => Method::ZeroDisturbance,
        },
        from,
        goal,
        ee_frame: args.ee.clone(),
        base: match args.base {
            Base::Held => BaseMode::Held,
            Base::FreeFloating => BaseMode::FreeFloating,
        },
        profile: match args.profile {
            ProfileArg::ConstantAcceleration | ProfileArg::MinPeakTorque => {
                Profile::ConstantAcceleration
            }
            ProfileArg::HalfSine => Profile::HalfSine,
            ProfileArg::MinimumJerk => Profile::MinimumJerk,
        },
        timing: match args.profile {
            ProfileArg::MinPeakTorque => TimingLaw::MinPeakTorque,
            _ => TimingLaw::Profile,
        },
        duration: args.duration,
        sample_period_s: args.sample_period,
    })
}

/// Runs `edm plan`; the exit code tells reached (0) from stopped short
/// ([`EXIT_STOPPED_SHORT`]).
pub(crate) fn run(args: PlanArgs) -> anyhow::Result<ExitCode> {
    // With --ee the model's default end effector is not used: no word about how it was chosen.
    let model = crate::load_model_reporting(&args.model, args.ee.is_none())?;
    let problem = problem(&args, &model)?;
    let outcome = if args.via_planner {
        crate::plan_remote::plan_via_planner(&model, &problem, &args.pipeline, args.fly)?
    } else {
        let plan =
            crate::spinner::while_running(&format!("planning ({:?})", problem.method), || {
                edm_plan::plan(&model, &problem)
            })
            .map_err(|e| plan_output::refusal(e, &problem, args.verbose))?;
        Outcome::Local(Box::new(plan))
    };
    plan_output::ensure_finite_outcome(&outcome, &problem)?;
    if let Some(path) = &args.out {
        let (names, t, q) = outcome.positions();
        let nm: Vec<&str> = names.iter().map(String::as_str).collect();
        edm_map::pathfile::write_path_csv(path, &nm, &t, &q)?;
    }
    match args.format {
        Format::Json => {
            let doc = plan_output::document(&model, &problem, &outcome)?;
            println!("{}", serde_json::to_string_pretty(&doc)?);
        }
        Format::Text => print!(
            "{}",
            plan_output::text(&model, &problem, &outcome, args.verbose)
        ),
    }
    if let PlanStatus::StoppedShort { residual_rad } = outcome.status() {
        tracing::warn!(
            "the plan stopped {residual_rad:.3e} rad short of the joint goal (exit code \
             {EXIT_STOPPED_SHORT})"
        );
        return Ok(ExitCode::from(EXIT_STOPPED_SHORT));
    }
    Ok(ExitCode::SUCCESS)
}
