//! Planning one request with edm-plan: method, goal, timing, metrics. No IPC.

use edm_model::Model;
use edm_msgs::{PlanMethod, PlanStatus};
use edm_plan::ee::{EeKinematics, solve_position_ik};
use edm_plan::hotspot::{HotSpotOptions, hot_spot_path};
use edm_plan::path::{JointPath, StraightPath};
use edm_plan::relocate::relocate_path;
use edm_plan::zero::{ee_goal_path, joint_goal_path};
use edm_plan::{
    BaseMode, EeTask, Metrics, PlanError, SpacecraftPose, Timing, Trajectory, compute_metrics,
    time_parameterize,
};
use nalgebra::Vector3;

use crate::request::{Goal, PlanSpec, RequestError};

/// Why a request was not planned; each maps to one [`PlanStatus`].
#[derive(Debug, thiserror::Error)]
pub enum PlanFailure {
    #[error("invalid request")]
    Request(#[from] RequestError),
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(
        "the joint-goal zero-disturbance path stalls {0:.3e} rad short of the goal (Ker(Z2) is \
         not integrable; give an end-effector goal instead)"
    )]
    Stalled(f64),
}

impl PlanFailure {
    /// The response status of this failure.
    pub fn status(&self) -> PlanStatus {
        match self {
            PlanFailure::Request(_) => PlanStatus::InvalidRequest,
            PlanFailure::Stalled(_) => PlanStatus::NotFound,
            PlanFailure::Plan(e) => match e {
                PlanError::WrongLength { .. }
                | PlanError::NotPositive(_)
                | PlanError::UnknownFrame(_)
                | PlanError::AlreadyAtGoal { .. } => PlanStatus::InvalidRequest,
                PlanError::Unsupported { .. } => PlanStatus::Unsupported,
                PlanError::OutOfReach { .. } => PlanStatus::OutOfReach,
                PlanError::IkFailed { .. }
                | PlanError::ZeroDisturbanceNotFound { .. }
                | PlanError::NoRelocation
                | PlanError::NoGraphPath => PlanStatus::NotFound,
                _ => PlanStatus::Failed,
            },
        }
    }
}

/// A planned trajectory with its metrics.
#[derive(Debug, Clone)]
pub struct Planned {
    /// Evenly spaced samples at the request's rate, both ends included.
    pub trajectory: Trajectory,
    pub metrics: Metrics,
    /// Horizontal segments of a zero-disturbance end-effector path (1 otherwise).
    pub segments: usize,
    /// A one-line summary for logs and the response note.
    pub summary: String,
}

/// Plans for one model.
#[derive(Debug, Clone)]
pub struct Planner {
    model: Model,
}

impl Planner {
    pub fn new(model: Model) -> Planner {
        Planner { model }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Plans `spec`. The spacecraft starts at the inertial origin, body axes = inertial axes.
    pub fn plan(&self, spec: &PlanSpec) -> Result<Planned, PlanFailure> {
        let model = &self.model;
        let frame = model.end_effector();
        let pose = SpacecraftPose::default();
        let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
        let timing = Timing {
            duration_s: spec.duration_s,
            profile: spec.profile,
            sample_period_s: spec.sample_period_s(),
        };
        let held = |dims| EeTask {
            frame,
            pose,
            dims,
            mode: BaseMode::Held,
        };
        let (goal_n, dims, ee_goal) = match &spec.goal {
            Goal::EndEffector { position_n, dims } => (*position_n, *dims, true),
            Goal::Joints(q) => {
                let mut kin = EeKinematics::new(model, held(3), q)?;
                (kin.position_n(q)?, 3, false)
            }
        };
        let goal_q = || -> Result<Vec<f64>, PlanError> {
            match &spec.goal {
                Goal::Joints(q) => Ok(q.clone()),
                Goal::EndEffector { .. } => {
                    solve_position_ik(model, frame, pose, dims, &goal_n, &spec.from)
                }
            }
        };
        let mut final_pose = pose;
        let mut mode = BaseMode::Held;
        let mut segments = 1;
        let (trajectory, summary) = match spec.method {
            PlanMethod::Straight => {
                let mut p = StraightPath {
                    from: spec.from.clone(),
                    to: goal_q()?,
                };
                (
                    time_parameterize(&mut p, timing, names)?,
                    "straight".to_owned(),
                )
            }
            PlanMethod::HotSpot => {
                let (mut p, r) =
                    hot_spot_path(model, &spec.from, &goal_q()?, &HotSpotOptions::default())?;
                let summary = format!(
                    "hot-spot ({:?}): ∫|Z2 dq| {:.4} rad vs straight {:.4} rad",
                    r.chosen, r.searched_disturbance_rad, r.straight_disturbance_rad
                );
                (time_parameterize(&mut p, timing, names)?, summary)
            }
            PlanMethod::Relocate => {
                let hint = match &spec.goal {
                    Goal::Joints(q) => Some(q.as_slice()),
                    Goal::EndEffector { .. } => None,
                };
                let (mut p, r, pose1) =
                    relocate_path(model, &spec.from, goal_n, pose, frame, hint)?;
                final_pose = pose1;
                let summary = format!(
                    "relocate: rotate the spacecraft by {:.6} rad about the start end-effector \
                     point, to ({:.4}, {:.4}) m, yaw {:.6} rad",
                    r.theta_rad, r.pose_after.x_m, r.pose_after.y_m, r.pose_after.yaw_rad
                );
                (time_parameterize(&mut p, timing, names)?, summary)
            }
            PlanMethod::ZeroDisturbance => match &spec.goal {
                Goal::EndEffector { .. } => {
                    mode = spec.base;
                    let task = EeTask {
                        frame,
                        pose,
                        dims,
                        mode,
                    };
                    let (mut p, r) = ee_goal_path(model, &spec.from, task, goal_n)?;
                    segments = r.segments;
                    let summary = format!(
                        "zero-disturbance to the end-effector goal ({:?}): {} segment(s), \
                         {:.3} rad of joint travel",
                        mode,
                        r.segments,
                        p.length()
                    );
                    (time_parameterize(&mut p, timing, names)?, summary)
                }
                Goal::Joints(q) => {
                    let (mut p, r) = joint_goal_path(model, &spec.from, q)?;
                    if !r.reached {
                        return Err(PlanFailure::Stalled(r.goal_error_rad));
                    }
                    let summary = "zero-disturbance to the joint goal".to_owned();
                    (time_parameterize(&mut p, timing, names)?, summary)
                }
            },
        };
        let ee_error = if ee_goal {
            let end = trajectory
                .q
                .last()
                .ok_or(PlanError::NotPositive("samples"))?;
            let mut kin = EeKinematics::new(
                model,
                EeTask {
                    frame,
                    pose: final_pose,
                    dims,
                    mode,
                },
                &spec.from,
            )?;
            let x: Vector3<f64> = kin.position_n(end)?;
            Some(
                (0..dims)
                    .map(|i| (x[i] - goal_n[i]).powi(2))
                    .sum::<f64>()
                    .sqrt(),
            )
        } else {
            None
        };
        let metrics = compute_metrics(model, &trajectory, ee_error)?;
        let summary = match metrics.limit_excesses.first() {
            None => summary,
            Some(worst) => format!(
                "{summary}; EXCEEDS {} joint limit(s), e.g. {worst}",
                metrics.limit_excesses.len()
            ),
        };
        Ok(Planned {
            trajectory,
            metrics,
            segments,
            summary,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_plan::Profile;

    fn spec(method: PlanMethod, goal: Goal) -> PlanSpec {
        PlanSpec {
            request_id: 1,
            method,
            profile: Profile::HalfSine,
            base: BaseMode::Held,
            from: vec![0.3, 1.0, 0.8],
            goal,
            duration_s: 2.0,
            rate_hz: 250.0,
            stream: false,
        }
    }

    #[test]
    fn a_zero_disturbance_plan_reaches_the_goal_and_failures_map_to_statuses() {
        let planner = Planner::new(edm_testkit::shipped_model("table2_three_link"));
        let goal = Goal::EndEffector {
            position_n: Vector3::new(1.5, 1.8, 0.0),
            dims: 2,
        };
        let p = planner
            .plan(&spec(PlanMethod::ZeroDisturbance, goal))
            .unwrap();
        assert_eq!(p.trajectory.len(), 501);
        assert!(p.metrics.rotational_disturbance_rad < 1e-9);
        assert!(p.metrics.ee_error_m.unwrap() < 1e-9);
        // The straight line to the same joint goal disturbs the spacecraft.
        let q_end = p.trajectory.q.last().unwrap().clone();
        let s = planner
            .plan(&spec(PlanMethod::Straight, Goal::Joints(q_end)))
            .unwrap();
        assert!(s.metrics.rotational_disturbance_rad > 0.01);
        let far = Goal::EndEffector {
            position_n: Vector3::new(5.0, 0.0, 0.0),
            dims: 2,
        };
        let e = planner
            .plan(&spec(PlanMethod::ZeroDisturbance, far))
            .unwrap_err();
        assert_eq!(e.status(), PlanStatus::OutOfReach);
        let e = planner
            .plan(&spec(PlanMethod::Relocate, Goal::Joints(vec![0.0; 3])))
            .unwrap_err();
        assert_eq!(e.status(), PlanStatus::Unsupported);
    }
}
