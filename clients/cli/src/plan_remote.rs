//! `edm plan --via-planner [--fly]`: the plan problem as a [`PlanRequest`] to a running
//! `edm-planner`, its [`PlanResponse`] back as a [`RemotePlan`].

use std::time::Duration;

use anyhow::{Context, bail};
use edm_bus::Bus;
use edm_ipc::IpcNode;
use edm_model::Model;
use edm_msgs::{
    MAX_JOINTS, PLAN_FRAME_BYTES, PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest,
    PlanResponse, PlanStatus as Wire,
};
use edm_plan::{
    BaseMode, DurationSpec, EeAxes, Goal, Method, PlanProblem, PlanStatus, Profile, TimingLaw,
};

use crate::ipc_args::PipelineArgs;
use crate::plan_output::{Outcome, RemotePlan};

/// How long to wait for a planner to be found, and for its answer (plans take up to seconds;
/// a loaded machine and a debug build take longer).
const FIND_TIMEOUT: Duration = Duration::from_secs(10);
const ANSWER_TIMEOUT: Duration = Duration::from_secs(120);

/// The request for `problem` (`stream`: also stream it as joint commands).
pub(crate) fn request(problem: &PlanProblem, stream: bool) -> anyhow::Result<PlanRequest> {
    let n = problem.from.len();
    if n > MAX_JOINTS {
        bail!("the model has {n} joints; plan requests carry at most {MAX_JOINTS}");
    }
    let mut r = PlanRequest::ZERO;
    r.request_id = u64::from(std::process::id());
    r.dof = n as u32;
    r.from[..n].copy_from_slice(&problem.from);
    r.method = match problem.method {
        Method::Straight => PlanMethod::Straight,
        Method::HotSpot => PlanMethod::HotSpot,
        Method::Relocate => PlanMethod::Relocate,
        Method::ZeroDisturbance => PlanMethod::ZeroDisturbance,
    }
    .code();
    if problem.timing != TimingLaw::Profile {
        bail!(
            "plan requests to edm-planner carry a velocity profile only; plan the \
             min-peak-torque timing locally (without --via-planner)"
        );
    }
    r.profile = match problem.profile {
        Profile::ConstantAcceleration => PlanProfile::ConstantAcceleration,
        Profile::HalfSine => PlanProfile::HalfSine,
        Profile::MinimumJerk => PlanProfile::MinimumJerk,
    }
    .code();
    r.base = match problem.base {
        BaseMode::Held => PlanBase::Held,
        BaseMode::FreeFloating => PlanBase::FreeFloating,
    }
    .code();
    match &problem.goal {
        Goal::Joints(q) => {
            r.goal_kind = PlanGoal::Joints.code();
            r.to[..n].copy_from_slice(q);
        }
        Goal::EndEffector { coordinates, axes } => {
            r.goal_kind = PlanGoal::EndEffector.code();
            r.ee_dims = coordinates.len() as u8;
            r.goal_ee_n_m[..coordinates.len()].copy_from_slice(coordinates);
            r.ee_axes = axes.map_or(0, EeAxes::count) as u8;
        }
    }
    match problem.duration {
        DurationSpec::Seconds(s) => r.duration_s = s,
        DurationSpec::Auto => r.duration_auto = 1,
    }
    // The planner samples at 1/rate; 1/(1/p) is p up to rounding, and the sample count
    // (edm_plan::trajectory::sample_count) absorbs rounding, so both plan the same samples.
    r.stream_rate_hz = 1.0 / problem.sample_period_s;
    if let Some(frame) = &problem.ee_frame {
        if frame.len() > PLAN_FRAME_BYTES {
            bail!(
                "--ee {frame}: plan requests carry frame names of at most {PLAN_FRAME_BYTES} bytes"
            );
        }
        r.set_ee_frame(frame);
    }
    r.stream = u8::from(stream);
    Ok(r)
}

/// The response as what `edm plan` prints; a refusal as an error naming the status.
pub(crate) fn remote_plan(model: &Model, r: &PlanResponse) -> anyhow::Result<RemotePlan> {
    let status = match r.status() {
        Some(Wire::Planned) => PlanStatus::Reached,
        Some(Wire::StoppedShort) => PlanStatus::StoppedShort {
            residual_rad: r.residual_rad,
        },
        Some(s) => bail!("edm-planner: {} ({})", r.note(), s.name()),
        None => bail!("edm-planner answered an unknown status code {}", r.status),
    };
    let count = (r.waypoint_count as usize).min(edm_msgs::PLAN_WAYPOINTS);
    Ok(RemotePlan {
        status,
        samples: r.sample_count as usize,
        sample_period_s: r.sample_period_ns as f64 * 1e-9,
        duration_s: r.duration_s,
        duration_auto: r.duration_auto != 0,
        ee_axes: usize::from(r.ee_axes),
        goal_ee_n: r.goal_ee_n_m,
        rotational_disturbance_rad: r.rotational_disturbance_rad,
        peak_omega_rad_s: r.peak_omega_rad_s,
        peak_wheel_torque_nm: r.peak_wheel_torque_nm,
        peak_wheel_momentum_nms: r.peak_wheel_momentum_nms,
        path_length_rad: r.path_length_rad,
        ee_error_m: r.ee_error_m,
        peak_joint_speed: r.peak_joint_speed,
        peak_joint_acceleration: r.peak_joint_acceleration,
        limit_excess_count: r.limit_excess_count as usize,
        segments: usize::from(r.segments),
        summary: r.note(),
        joint_names: model.joint_names().map(str::to_owned).collect(),
        waypoint_t: r.waypoint_t_s[..count].to_vec(),
        waypoints: (0..count).map(|k| r.waypoint(k).to_vec()).collect(),
        stream_first_sequence: (r.streaming != 0).then_some(r.stream_first_sequence),
    })
}

/// Sends `problem` to the `edm-planner` of `pipeline` and waits for its answer.
pub(crate) fn plan_via_planner(
    model: &Model,
    problem: &PlanProblem,
    pipeline: &PipelineArgs,
    fly: bool,
) -> anyhow::Result<Outcome> {
    let req = request(problem, fly)?;
    let settings = pipeline.settings()?;
    let outcome = {
        let node = IpcNode::create("edm-plan", &settings)?;
        let bus = Bus::new(&node, &pipeline.prefix)?;
        let client = bus.open(Bus::plan_client)?;
        let found = wait_for(FIND_TIMEOUT, || client.server_count() > 0);
        if !found {
            bail!(
                "no edm-planner answers on edm/{}/plan ({}); start one with `edm-planner \
                 --model {} --prefix {}`",
                pipeline.prefix,
                pipeline.describe(&settings),
                model.name(),
                pipeline.prefix
            );
        }
        let waiting = format!(
            "waiting for the edm-planner on edm/{}/plan",
            pipeline.prefix
        );
        let response = crate::spinner::while_running(&waiting, || client.call(req, ANSWER_TIMEOUT))
            .with_context(|| format!("asking the edm-planner on edm/{}/plan", pipeline.prefix))?;
        remote_plan(model, &response)
    };
    crate::ipc_args::release(&settings);
    Ok(Outcome::Remote(Box::new(outcome?)))
}

fn wait_for(timeout: Duration, mut ready: impl FnMut() -> bool) -> bool {
    let start = std::time::Instant::now();
    while start.elapsed() < timeout {
        if ready() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}
