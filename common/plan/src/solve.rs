//! The one planning entry point: a [`PlanProblem`] in, a [`Plan`] (trajectory, metrics,
//! status, resolved settings) out. `edm plan` and `edm-planner` both call [`plan`], so a
//! command-line plan and a service reply for the same request are the same trajectory.

use edm_model::{FrameIndex, Model};
use nalgebra::Vector3;

use crate::ee::{BaseMode, EeKinematics, EeTask, solve_position_ik};
use crate::error::PlanError;
use crate::hotspot::{HotSpotOptions, hot_spot_path};
use crate::metrics::{compute_metrics, shortest_duration_within_rate_limits};
use crate::path::{JointPath, StraightPath};
use crate::peak_timing::{MinPeakOptions, min_peak_torque_trajectory};
use crate::pose::SpacecraftPose;
use crate::problem::{
    DurationSpec, EeAxes, Goal, Method, MethodReport, Plan, PlanProblem, PlanSettings, PlanStatus,
    TimingLaw, timing_name,
};
use crate::relocate::relocate_path;
use crate::trajectory::{Timing, Trajectory, sample_count, time_parameterize};
use crate::zero::{ee_goal_path, joint_goal_path};

/// A resolved end-effector goal: the target (m, inertial; a planar arm's z is its plane's)
/// and the axes it constrains.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EeGoal {
    target_n: Vector3<f64>,
    axes: EeAxes,
}

/// Rounding allowed between a planar arm's plane and a given z (m).
const PLANE_TOLERANCE_M: f64 = 1e-9;

/// Plans `problem` on `model` (see the module docs).
pub fn plan(model: &Model, problem: &PlanProblem) -> Result<Plan, PlanError> {
    let n = model.dof();
    check_configuration(model, "the start configuration", &problem.from, n)?;
    if let Goal::Joints(q) = &problem.goal {
        check_configuration(model, "the joint goal", q, n)?;
    }
    let (frame, frame_name, is_default) = resolve_frame(model, problem.ee_frame.as_deref())?;
    let pose = SpacecraftPose::default();
    let held = |dims| EeTask {
        frame,
        pose,
        dims,
        mode: BaseMode::Held,
    };
    let ee_goal = match &problem.goal {
        Goal::EndEffector { coordinates, axes } => {
            let mut kin = EeKinematics::new(model, held(3), &problem.from)?;
            let start_n = kin.position_n(&problem.from)?;
            Some(resolve_ee_goal(model, coordinates, *axes, start_n)?)
        }
        Goal::Joints(_) => None,
    };
    let goal_n = match (&problem.goal, &ee_goal) {
        (_, Some(g)) => g.target_n,
        (Goal::Joints(q), None) => EeKinematics::new(model, held(3), q)?.position_n(q)?,
        (Goal::EndEffector { .. }, None) => unreachable_goal()?,
    };
    let dims = ee_goal.map_or(3, |g| g.axes.count());
    let goal_q = || -> Result<Vec<f64>, PlanError> {
        match &problem.goal {
            Goal::Joints(q) => Ok(q.clone()),
            Goal::EndEffector { .. } => {
                solve_position_ik(model, frame, pose, dims, &goal_n, &problem.from)
            }
        }
    };
    let mut final_pose = pose;
    let mut mode = BaseMode::Held;
    let mut segments = 1;
    let mut status = PlanStatus::Reached;
    let (mut path, report, summary): (Box<dyn JointPath + '_>, MethodReport, String) =
        match problem.method {
            Method::Straight => {
                let p = StraightPath {
                    from: problem.from.clone(),
                    to: goal_q()?,
                };
                (
                    Box::new(p),
                    MethodReport::Straight {},
                    "straight".to_owned(),
                )
            }
            Method::HotSpot => {
                let (p, r) =
                    hot_spot_path(model, &problem.from, &goal_q()?, &HotSpotOptions::default())?;
                let summary = format!(
                    "hot-spot ({:?}): search estimate ∫|Z2 dq| {:.4} rad vs straight {:.4} rad",
                    r.chosen, r.searched_disturbance_rad, r.straight_disturbance_rad
                );
                (Box::new(p), MethodReport::HotSpot(r), summary)
            }
            Method::Relocate => {
                let hint = match &problem.goal {
                    Goal::Joints(q) => Some(q.as_slice()),
                    Goal::EndEffector { .. } => None,
                };
                let (p, r, pose1) = relocate_path(model, &problem.from, goal_n, pose, frame, hint)?;
                final_pose = pose1;
                let summary = format!(
                    "relocate: rotate the spacecraft by {:.6} rad about the start end-effector \
                     point, to ({:.4}, {:.4}) m, yaw {:.6} rad",
                    r.theta_rad, r.pose_after.x_m, r.pose_after.y_m, r.pose_after.yaw_rad
                );
                (Box::new(p), MethodReport::Relocate(r), summary)
            }
            Method::ZeroDisturbance => match &problem.goal {
                Goal::EndEffector { .. } => {
                    mode = problem.base;
                    let task = EeTask {
                        frame,
                        pose,
                        dims,
                        mode,
                    };
                    let (p, r) = ee_goal_path(model, &problem.from, task, goal_n)?;
                    segments = r.segments;
                    let summary = format!(
                        "zero-disturbance to the end-effector goal ({mode:?}): {} segment(s), \
                         {:.3} rad of joint travel",
                        r.segments, r.path_length_rad
                    );
                    (Box::new(p), MethodReport::EndEffector(r), summary)
                }
                Goal::Joints(q) => {
                    let (p, r) = joint_goal_path(model, &problem.from, q)?;
                    let summary = if r.reached {
                        "zero-disturbance to the joint goal".to_owned()
                    } else {
                        status = PlanStatus::StoppedShort {
                            residual_rad: r.goal_error_rad,
                        };
                        format!(
                            "zero-disturbance towards the joint goal: stopped {:.3e} rad short \
                             (Ker(Z2) is not integrable; give an end-effector goal instead)",
                            r.goal_error_rad
                        )
                    };
                    (Box::new(p), MethodReport::JointGoal(r), summary)
                }
            },
        };
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    let timing = |duration_s: f64| Timing {
        duration_s,
        profile: problem.profile,
        sample_period_s: problem.sample_period_s,
    };
    let mut timed = |duration_s: f64| -> Result<Trajectory, PlanError> {
        let t = timing(duration_s);
        sample_count(&t)?;
        match problem.timing {
            TimingLaw::Profile => time_parameterize(path.as_mut(), t, names.clone()),
            TimingLaw::MinPeakTorque => min_peak_torque_trajectory(
                model,
                path.as_mut(),
                t,
                names.clone(),
                MinPeakOptions::default(),
            )
            .map(|(traj, _)| traj),
        }
    };
    let (trajectory, duration_auto) = match problem.duration {
        DurationSpec::Seconds(s) => (timed(s)?, false),
        DurationSpec::Auto => {
            let first = timed(1.0)?;
            let t = shortest_duration_within_rate_limits(model, &first)
                .ok_or(PlanError::NoRateLimits)?;
            (timed(t)?, true)
        }
    };
    let end = trajectory
        .q
        .last()
        .ok_or(PlanError::NotPositive("samples"))?;
    let mut kin = EeKinematics::new(
        model,
        EeTask {
            frame,
            pose: final_pose,
            dims: 3,
            mode,
        },
        &problem.from,
    )?;
    let x_end = kin.position_n(end)?;
    let ee_error = (0..dims)
        .map(|i| (x_end[i] - goal_n[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let metrics = compute_metrics(model, &trajectory, Some(ee_error))?;
    let summary = match metrics.limit_excesses.first() {
        None => summary,
        Some(worst) => format!(
            "{summary}; EXCEEDS {} joint limit(s), e.g. {worst}",
            metrics.limit_excesses.len()
        ),
    };
    let actual_period = if trajectory.len() > 1 {
        trajectory.t[1] - trajectory.t[0]
    } else {
        0.0
    };
    let settings = PlanSettings {
        method: problem.method,
        ee_frame: frame_name,
        ee_frame_is_model_default: is_default,
        ee_axes: ee_goal.map_or(vec![], |g| g.axes.names().to_vec()),
        base: mode,
        profile: timing_name(problem.profile, problem.timing),
        duration_s: trajectory.duration(),
        duration_auto,
        sample_period_s: actual_period,
        requested_sample_period_s: problem.sample_period_s,
    };
    Ok(Plan {
        trajectory,
        metrics,
        status,
        settings,
        goal_ee_n: goal_n,
        report,
        segments,
        summary,
    })
}

fn unreachable_goal<T>() -> Result<T, PlanError> {
    Err(PlanError::NotPositive("end-effector goal"))
}

/// `q` has one finite value per joint, each inside the joint's position limits (a path
/// that starts or ends outside them cannot be flown, and a hot-spot grid cannot span a goal
/// far outside them).
fn check_configuration(
    model: &Model,
    what: &'static str,
    q: &[f64],
    n: usize,
) -> Result<(), PlanError> {
    if q.len() != n {
        return Err(PlanError::WrongLength {
            what,
            expected: n,
            got: q.len(),
        });
    }
    if let Some(j) = q.iter().position(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite { what, index: j });
    }
    for (joint, &value) in model.joints().iter().zip(q) {
        if let Some((lower, upper)) = joint.limits.position
            && !(lower..=upper).contains(&value)
        {
            return Err(PlanError::OutsideLimits {
                what,
                joint: joint.name.clone(),
                value,
                lower,
                upper,
            });
        }
    }
    Ok(())
}

/// The end-effector frame: the named one or the model's; with its name and whether it is the
/// model's default.
fn resolve_frame(
    model: &Model,
    name: Option<&str>,
) -> Result<(FrameIndex, String, bool), PlanError> {
    let default = model.end_effector();
    let frame = match name {
        None => default,
        Some(n) => model
            .frame_index(n)
            .ok_or_else(|| PlanError::UnknownFrameName(n.to_owned()))?,
    };
    let frame_name = model
        .frames()
        .get(frame)
        .map(|f| f.name.clone())
        .ok_or(PlanError::UnknownFrame(frame))?;
    Ok((frame, frame_name, frame == default))
}

/// Which axes a goal of `coordinates` constrains on `model` (see [`Goal::EndEffector`]);
/// `start_n` is the end effector at the start (held), which fixes a planar arm's plane.
fn resolve_ee_goal(
    model: &Model,
    coordinates: &[f64],
    axes: Option<EeAxes>,
    start_n: Vector3<f64>,
) -> Result<EeGoal, PlanError> {
    if !(2..=3).contains(&coordinates.len()) {
        return Err(PlanError::WrongLength {
            what: "the end-effector goal",
            expected: 3,
            got: coordinates.len(),
        });
    }
    if let Some(j) = coordinates.iter().position(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite {
            what: "the end-effector goal",
            index: j,
        });
    }
    let planar = model.is_planar_about_z();
    let given = coordinates.len();
    let z = coordinates.get(2).copied();
    if planar {
        if let Some(z) = z
            && (z - start_n.z).abs() > PLANE_TOLERANCE_M
        {
            return Err(PlanError::OffPlane {
                z_m: z,
                plane_z_m: start_n.z,
            });
        }
        if axes == Some(EeAxes::Xyz) && z.is_none() {
            return Err(PlanError::AxesMismatch {
                axes: EeAxes::Xyz.count(),
                coordinates: given,
            });
        }
        return Ok(EeGoal {
            target_n: Vector3::new(coordinates[0], coordinates[1], start_n.z),
            axes: EeAxes::Xy,
        });
    }
    let axes = match axes {
        Some(a) => a,
        None if given == 3 => EeAxes::Xyz,
        None => return Err(PlanError::SpatialGoalNeedsZ),
    };
    if axes.count() != given {
        return Err(PlanError::AxesMismatch {
            axes: axes.count(),
            coordinates: given,
        });
    }
    Ok(EeGoal {
        target_n: Vector3::new(coordinates[0], coordinates[1], z.unwrap_or(start_n.z)),
        axes,
    })
}
