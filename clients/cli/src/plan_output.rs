//! What `edm plan` prints: the text summary and the self-describing JSON document
//! (`docs/plan.schema.json`), from a plan made here or an `edm-planner` response — the same
//! text for both.

use edm_model::Model;
use edm_plan::{DurationSpec, Goal, Method, Plan, PlanError, PlanProblem, PlanStatus};
use serde_json::{Value, json};

use crate::values::{ensure_finite, largest};

/// The JSON document's schema name and version (`docs/plan.schema.json`).
pub(crate) const SCHEMA: &str = "edm-plan/1";

/// A plan's result as an `edm-planner` response carries it: metrics and decimated waypoints.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RemotePlan {
    pub status: PlanStatus,
    pub samples: usize,
    pub sample_period_s: f64,
    pub duration_s: f64,
    pub duration_auto: bool,
    pub ee_axes: usize,
    pub goal_ee_n: [f64; 3],
    pub rotational_disturbance_rad: f64,
    pub peak_omega_rad_s: f64,
    pub peak_wheel_torque_nm: f64,
    pub peak_wheel_momentum_nms: f64,
    pub path_length_rad: f64,
    pub ee_error_m: f64,
    pub peak_joint_speed: f64,
    pub peak_joint_acceleration: f64,
    pub limit_excess_count: usize,
    pub segments: usize,
    pub summary: String,
    /// Joint names (model order), waypoint times (s) and configurations (rad or m).
    pub joint_names: Vec<String>,
    pub waypoint_t: Vec<f64>,
    pub waypoints: Vec<Vec<f64>>,
    /// The first streamed command's sequence (`--fly`), else `None`.
    pub stream_first_sequence: Option<u64>,
}

/// A plan made here or by `edm-planner`.
#[derive(Debug)]
pub(crate) enum Outcome {
    Local(Box<Plan>),
    Remote(Box<RemotePlan>),
}

/// The numbers the text output shows, from either source.
struct View<'a> {
    method: Method,
    samples: usize,
    duration_s: f64,
    duration_auto: bool,
    status: PlanStatus,
    ee_axes: usize,
    goal_ee_n: [f64; 3],
    rotational: f64,
    peak_omega: f64,
    torque: f64,
    momentum: f64,
    length: f64,
    ee_error: f64,
    speed: f64,
    acceleration: f64,
    limit_excesses: usize,
    summary: &'a str,
}

impl Outcome {
    pub(crate) fn status(&self) -> PlanStatus {
        match self {
            Outcome::Local(p) => p.status,
            Outcome::Remote(r) => r.status,
        }
    }

    /// Joint names, times and positions: every sample here, the waypoints of a response.
    pub(crate) fn positions(&self) -> (Vec<String>, Vec<f64>, Vec<Vec<f64>>) {
        match self {
            Outcome::Local(p) => (
                p.trajectory.joint_names.clone(),
                p.trajectory.t.clone(),
                p.trajectory.q.clone(),
            ),
            Outcome::Remote(r) => (
                r.joint_names.clone(),
                r.waypoint_t.clone(),
                r.waypoints.clone(),
            ),
        }
    }

    fn view(&self, method: Method) -> View<'_> {
        match self {
            Outcome::Local(p) => {
                let m = &p.metrics;
                View {
                    method,
                    samples: p.trajectory.len(),
                    duration_s: p.trajectory.duration(),
                    duration_auto: p.settings.duration_auto,
                    status: p.status,
                    ee_axes: p.settings.ee_axes.len(),
                    goal_ee_n: [p.goal_ee_n.x, p.goal_ee_n.y, p.goal_ee_n.z],
                    rotational: m.rotational_disturbance_rad,
                    peak_omega: m.peak_omega_rad_s,
                    torque: m.peak_wheel_torque_nm,
                    momentum: m.peak_wheel_momentum_nms,
                    length: m.path_length_rad,
                    ee_error: m.ee_error_m.unwrap_or(f64::NAN),
                    speed: m.peak_joint_speed,
                    acceleration: m.peak_joint_acceleration,
                    limit_excesses: m.limit_excesses.len(),
                    summary: &p.summary,
                }
            }
            Outcome::Remote(r) => View {
                method,
                samples: r.samples,
                duration_s: r.duration_s,
                duration_auto: r.duration_auto,
                status: r.status,
                ee_axes: r.ee_axes,
                goal_ee_n: r.goal_ee_n,
                rotational: r.rotational_disturbance_rad,
                peak_omega: r.peak_omega_rad_s,
                torque: r.peak_wheel_torque_nm,
                momentum: r.peak_wheel_momentum_nms,
                length: r.path_length_rad,
                ee_error: r.ee_error_m,
                speed: r.peak_joint_speed,
                acceleration: r.peak_joint_acceleration,
                limit_excesses: r.limit_excess_count,
                summary: &r.summary,
            },
        }
    }
}

/// A planning refusal: the error's one sentence (what is unreachable and why); the detail
/// behind it (the attempts of the zero-disturbance search) on stderr with `--verbose`.
pub(crate) fn refusal(e: PlanError, problem: &PlanProblem, verbose: bool) -> anyhow::Error {
    if matches!(e, PlanError::Kernel(_)) {
        // The kernel met a non-finite number: which of the user's inputs led there.
        let inputs = inputs(problem);
        return anyhow::Error::new(e).context(format!(
            "the plan overflowed double precision: {inputs} are out of range"
        ));
    }
    if matches!(e, PlanError::TooManySamples { .. }) {
        return anyhow::Error::new(e)
            .context("--duration and --sample-period ask for too many samples");
    }
    if let Some(detail) = e.detail() {
        if verbose {
            eprintln!("edm plan: the attempts: {detail}");
            if let PlanError::ZeroDisturbanceNotFound {
                stall: Some(stall), ..
            } = &e
            {
                let q: Vec<String> = stall.q.iter().map(|v| format!("{v:.6}")).collect();
                eprintln!(
                    "edm plan: the straight zero-disturbance motion stopped at q = [{}] (model \
                     order, rad or m)",
                    q.join(", ")
                );
            }
        } else {
            tracing::info!("--verbose lists the attempts behind the refusal");
        }
    }
    anyhow::Error::new(e)
}

/// The inputs that can drive a plan's numbers out of range, each with its largest magnitude.
fn inputs(problem: &PlanProblem) -> String {
    let goal = match &problem.goal {
        Goal::Joints(q) => largest("--to", q),
        Goal::EndEffector { coordinates, .. } => largest("--to-ee", coordinates),
    };
    // A tiny --duration overflows the rates and accelerations as surely as a huge goal does.
    let duration = match problem.duration {
        DurationSpec::Seconds(s) => format!("--duration {s:e}"),
        DurationSpec::Auto => "--duration auto".to_owned(),
    };
    format!("{}, {goal} or {duration}", largest("--from", &problem.from))
}

/// Refuses NaN or infinite results, naming the inputs.
pub(crate) fn ensure_finite_outcome(
    outcome: &Outcome,
    problem: &PlanProblem,
) -> anyhow::Result<()> {
    let inputs = inputs(problem);
    let v = outcome.view(problem.method);
    let (_, _, q) = outcome.positions();
    let mut values: Vec<(&str, f64)> = vec![
        ("rotational disturbance", v.rotational),
        ("peak |ω|", v.peak_omega),
        ("peak wheel torque", v.torque),
        ("peak wheel momentum", v.momentum),
        ("joint path length", v.length),
        ("peak joint speed", v.speed),
        ("peak joint acceleration", v.acceleration),
        ("end-effector error", v.ee_error),
    ];
    values.extend(q.iter().flatten().map(|&x| ("trajectory position", x)));
    if let Outcome::Local(p) = outcome {
        let t = &p.trajectory;
        values.extend(t.qd.iter().flatten().map(|&x| ("trajectory rate", x)));
        values.extend(
            t.qdd
                .iter()
                .flatten()
                .map(|&x| ("trajectory acceleration", x)),
        );
    }
    ensure_finite(values, &inputs)
}

/// The end-effector frame the plan uses: the named one or the model's.
fn frame_name(model: &Model, problem: &PlanProblem) -> (String, bool) {
    match &problem.ee_frame {
        Some(n) => (n.clone(), false),
        None => (
            model
                .frames()
                .get(model.end_effector())
                .map_or_else(|| "?".to_owned(), |f| f.name.clone()),
            true,
        ),
    }
}

/// The text output (the same for a plan made here and one made by `edm-planner`).
pub(crate) fn text(
    model: &Model,
    problem: &PlanProblem,
    outcome: &Outcome,
    verbose: bool,
) -> String {
    use std::fmt::Write;
    let v = outcome.view(problem.method);
    let mut s = String::new();
    let auto = if v.duration_auto { " (auto)" } else { "" };
    let _ = writeln!(
        s,
        "model {} — method {:?}, {} samples over {} s{auto}",
        model.name(),
        v.method,
        v.samples,
        v.duration_s
    );
    let (frame, default) = frame_name(model, problem);
    let [x, y, z] = v.goal_ee_n;
    let axes = ["x", "y", "z"][..v.ee_axes.min(3)].join(",");
    let _ = writeln!(
        s,
        "  end effector: frame '{frame}'{}; goal ({x:.6}, {y:.6}, {z:.6}) m{}",
        if default { " (the model's)" } else { "" },
        if v.ee_axes == 0 {
            " (of the joint goal)".to_owned()
        } else {
            format!(", axes {axes} constrained")
        }
    );
    if let PlanStatus::StoppedShort { residual_rad } = v.status {
        let _ = writeln!(
            s,
            "  WARNING: stopped {residual_rad:.3e} rad short of the joint goal (Ker(Z2) is not \
             integrable; give an end-effector goal instead)"
        );
    }
    let _ = writeln!(
        s,
        "  rotational disturbance ∫|Z2 q̇|dt: {:.6e} rad",
        v.rotational
    );
    let _ = writeln!(s, "  peak |ω|: {:.6e} rad/s", v.peak_omega);
    let _ = writeln!(
        s,
        "  peak wheel torque |τ_w,b|: {:.6e} N·m, momentum |h_w,b|: {:.6e} N·m·s",
        v.torque, v.momentum
    );
    let _ = writeln!(
        s,
        "  joint path length: {:.6} rad; end-effector error {:.3e} m",
        v.length, v.ee_error
    );
    let _ = writeln!(
        s,
        "  peak joint speed {:.4} rad/s, acceleration {:.4} rad/s²",
        v.speed, v.acceleration
    );
    if v.limit_excesses == 0 {
        let _ = writeln!(
            s,
            "  joint limits: within the model's position, velocity and acceleration limits"
        );
    } else {
        let _ = writeln!(
            s,
            "  joint limits EXCEEDED: {} limit(s) (--verbose lists them)",
            v.limit_excesses
        );
    }
    let _ = writeln!(s, "  {}", v.summary);
    let _ = writeln!(s, "  fuel: needs the simulator's lockstep mode");
    if verbose {
        match outcome {
            Outcome::Local(p) => {
                for e in &p.metrics.limit_excesses {
                    let _ = writeln!(s, "  joint limits EXCEEDED: {e}");
                }
                let report = serde_json::to_string(&p.report).unwrap_or_default();
                let _ = writeln!(s, "  report: {report}");
            }
            Outcome::Remote(r) => {
                if let Some(first) = r.stream_first_sequence {
                    let _ = writeln!(
                        s,
                        "  streaming {} joint commands from sequence {first}",
                        r.samples
                    );
                }
                let _ = writeln!(s, "  report: kept by edm-planner (its log)");
            }
        }
    }
    s
}

/// Units of every quantity key of the document.
fn units() -> Value {
    json!({
        "t": "s",
        "q": "rad (m for prismatic joints)",
        "qd": "rad/s (m/s)",
        "qdd": "rad/s² (m/s²)",
        "goal_ee_n": "m (inertial axes)",
        "goal.q": "rad (m for prismatic joints)",
        "goal.coordinates": "m (inertial axes)",
        "status.residual_rad": "rad (joint-space distance)",
        "settings.duration_s": "s",
        "settings.sample_period_s": "s",
        "settings.requested_sample_period_s": "s",
        "rotational_disturbance_rad": "rad",
        "peak_omega_rad_s": "rad/s",
        "peak_wheel_torque_nm": "N·m",
        "peak_wheel_momentum_nms": "N·m·s",
        "path_length_rad": "rad (m for prismatic joints)",
        "duration_s": "s",
        "ee_error_m": "m",
        "peak_joint_speed": "rad/s (m/s)",
        "peak_joint_acceleration": "rad/s² (m/s²)",
        "limit_excesses.value": "rad, rad/s or rad/s² (m, m/s, m/s²) by kind",
        "limit_excesses.t_s": "s",
        "report": "each key names its unit: _rad, _m, _s"
    })
}

fn goal_json(problem: &PlanProblem) -> Value {
    match &problem.goal {
        Goal::Joints(q) => json!({"kind": "joints", "q": q}),
        Goal::EndEffector { coordinates, .. } => {
            json!({"kind": "end_effector", "coordinates": coordinates})
        }
    }
}

/// The self-describing JSON document (`docs/plan.schema.json`).
pub(crate) fn document(
    model: &Model,
    problem: &PlanProblem,
    outcome: &Outcome,
) -> anyhow::Result<Value> {
    let doc = match outcome {
        Outcome::Local(p) => {
            let t = &p.trajectory;
            let mut metrics = serde_json::to_value(&p.metrics)?;
            if let Some(m) = metrics.as_object_mut() {
                m.insert(
                    "limit_excess_count".into(),
                    json!(p.metrics.limit_excesses.len()),
                );
            }
            json!({
                "schema": SCHEMA,
                "source": "edm plan",
                "model": model.name(),
                "status": p.status,
                "settings": p.settings,
                "joint_names": t.joint_names,
                "goal": goal_json(problem),
                "goal_ee_n": [p.goal_ee_n.x, p.goal_ee_n.y, p.goal_ee_n.z],
                "trajectory": {"t": t.t, "q": t.q, "qd": t.qd, "qdd": t.qdd},
                "metrics": metrics,
                "segments": p.segments,
                "summary": p.summary,
                "report": p.report,
                "units": units(),
            })
        }
        Outcome::Remote(r) => {
            let (frame, default) = frame_name(model, problem);
            json!({
                "schema": SCHEMA,
                "source": "edm-planner",
                "model": model.name(),
                "status": r.status,
                "settings": {
                    "method": problem.method,
                    "ee_frame": frame,
                    "ee_frame_is_model_default": default,
                    "ee_axes": &["x", "y", "z"][..r.ee_axes.min(3)],
                    "base": problem.base,
                    "profile": edm_plan::problem::profile_name(problem.profile),
                    "duration_s": r.duration_s,
                    "duration_auto": r.duration_auto,
                    "sample_period_s": r.sample_period_s,
                    "requested_sample_period_s": problem.sample_period_s,
                },
                "joint_names": r.joint_names,
                "goal": goal_json(problem),
                "goal_ee_n": r.goal_ee_n,
                "waypoints": {"t": r.waypoint_t, "q": r.waypoints, "of_samples": r.samples},
                "metrics": {
                    "rotational_disturbance_rad": r.rotational_disturbance_rad,
                    "peak_omega_rad_s": r.peak_omega_rad_s,
                    "peak_wheel_torque_nm": r.peak_wheel_torque_nm,
                    "peak_wheel_momentum_nms": r.peak_wheel_momentum_nms,
                    "path_length_rad": r.path_length_rad,
                    "duration_s": r.duration_s,
                    "ee_error_m": r.ee_error_m,
                    "peak_joint_speed": r.peak_joint_speed,
                    "peak_joint_acceleration": r.peak_joint_acceleration,
                    "limit_excess_count": r.limit_excess_count,
                },
                "segments": r.segments,
                "summary": r.summary,
                "stream_first_sequence": r.stream_first_sequence,
                "units": units(),
            })
        }
    };
    for e in match outcome {
        Outcome::Local(p) => p.metrics.limit_excesses.as_slice(),
        Outcome::Remote(_) => &[],
    } {
        tracing::warn!("the trajectory exceeds a joint limit: {e}");
    }
    Ok(doc)
}
