//! Planning one request with edm-plan's one entry point ([`edm_plan::plan`], the same one
//! `edm plan` calls) and the status of a failure. No IPC.

use edm_model::Model;
use edm_msgs::PlanStatus;
use edm_plan::{Plan, PlanError};

use crate::request::{PlanSpec, RequestError};

/// Why a request was not planned; each maps to one [`PlanStatus`].
#[derive(Debug, thiserror::Error)]
pub enum PlanFailure {
    #[error("invalid request")]
    Request(#[from] RequestError),
    #[error(transparent)]
    Plan(#[from] PlanError),
}

impl PlanFailure {
    /// The response status of this failure.
    pub fn status(&self) -> PlanStatus {
        match self {
            PlanFailure::Request(_) => PlanStatus::InvalidRequest,
            PlanFailure::Plan(e) => plan_error_status(e),
        }
    }
}

/// The status of a planning error: a bad request (named), a method that does not apply, an
/// unreachable goal, no path found, or a failure of the machinery.
pub fn plan_error_status(e: &PlanError) -> PlanStatus {
    match e {
        PlanError::WrongLength { .. }
        | PlanError::NotPositive(_)
        | PlanError::NotFinite { .. }
        | PlanError::OutsideLimits { .. }
        | PlanError::UnknownFrame(_)
        | PlanError::UnknownFrameName(_)
        | PlanError::AxesMismatch { .. }
        | PlanError::SpatialGoalNeedsZ
        | PlanError::NoRateLimits
        | PlanError::TooManySamples { .. }
        | PlanError::AlreadyAtGoal { .. }
        | PlanError::DurationUnderflows { .. } => PlanStatus::InvalidRequest,
        PlanError::Unsupported { .. } => PlanStatus::Unsupported,
        PlanError::OutOfReach { .. }
        | PlanError::BeyondFreeFloatingReach { .. }
        | PlanError::OffPlane { .. } => PlanStatus::OutOfReach,
        PlanError::IkFailed { .. }
        | PlanError::ZeroDisturbanceNotFound { .. }
        | PlanError::NoRelocation
        | PlanError::NoGraphPath
        | PlanError::TooFastForRateBounds { .. } => PlanStatus::NotFound,
        PlanError::Kernel(_)
        | PlanError::Lines(_)
        | PlanError::Cusp { .. }
        | PlanError::IntegrationFailed { .. } => PlanStatus::Failed,
    }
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

    /// Plans `spec` with [`edm_plan::plan`].
    pub fn plan(&self, spec: &PlanSpec) -> Result<Plan, PlanFailure> {
        Ok(edm_plan::plan(&self.model, &spec.problem)?)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_plan::{BaseMode, DurationSpec, Goal, Method, PlanProblem, Profile, TimingLaw};

    fn spec(method: Method, goal: Goal) -> PlanSpec {
        PlanSpec {
            request_id: 1,
            problem: PlanProblem {
                method,
                from: vec![0.3, 1.0, 0.8],
                goal,
                ee_frame: None,
                base: BaseMode::Held,
                profile: Profile::HalfSine,
                timing: TimingLaw::Profile,
                duration: DurationSpec::Seconds(2.0),
                sample_period_s: 1.0 / 250.0,
            },
            rate_hz: 250.0,
            stream: false,
        }
    }

    #[test]
    fn a_zero_disturbance_plan_reaches_the_goal_and_failures_map_to_statuses() {
        let planner = Planner::new(edm_testkit::shipped_model("table2_three_link"));
        let goal = Goal::EndEffector {
            coordinates: vec![1.5, 1.8],
            axes: None,
        };
        let p = planner.plan(&spec(Method::ZeroDisturbance, goal)).unwrap();
        assert_eq!(p.trajectory.len(), 501);
        assert!(p.metrics.rotational_disturbance_rad < 1e-9);
        assert!(p.metrics.ee_error_m.unwrap() < 1e-9);
        // The straight line to the same joint goal disturbs the spacecraft.
        let q_end = p.trajectory.q.last().unwrap().clone();
        let s = planner
            .plan(&spec(Method::Straight, Goal::Joints(q_end)))
            .unwrap();
        assert!(s.metrics.rotational_disturbance_rad > 0.01);
        let far = Goal::EndEffector {
            coordinates: vec![5.0, 0.0],
            axes: None,
        };
        let e = planner
            .plan(&spec(Method::ZeroDisturbance, far.clone()))
            .unwrap_err();
        assert_eq!(e.status(), PlanStatus::OutOfReach);
        // Free floating, the same goal is beyond the virtual manipulator's reach.
        let mut floating = spec(Method::ZeroDisturbance, far);
        floating.problem.base = BaseMode::FreeFloating;
        let e = planner.plan(&floating).unwrap_err();
        assert_eq!(e.status(), PlanStatus::OutOfReach);
        assert!(e.to_string().contains("free-floating arm's reach"), "{e}");
        let e = planner
            .plan(&spec(Method::Relocate, Goal::Joints(vec![0.0; 3])))
            .unwrap_err();
        assert_eq!(e.status(), PlanStatus::Unsupported);
        // Too many samples is a bad request, named, not a failure of the planner.
        let mut s = spec(Method::Straight, Goal::Joints(vec![0.0; 3]));
        s.problem.duration = DurationSpec::Seconds(500.0);
        s.problem.sample_period_s = 1e-4;
        let e = planner.plan(&s).unwrap_err();
        assert_eq!(e.status(), PlanStatus::InvalidRequest, "{e}");
        assert!(e.to_string().contains("samples"), "{e}");
        // A z off the planar arm's plane is unreachable, and says so.
        let off = Goal::EndEffector {
            coordinates: vec![1.5, 1.8, 0.3],
            axes: None,
        };
        let e = planner
            .plan(&spec(Method::ZeroDisturbance, off))
            .unwrap_err();
        assert_eq!(e.status(), PlanStatus::OutOfReach);
        assert!(e.to_string().contains("planar arm's plane"), "{e}");
    }
}
