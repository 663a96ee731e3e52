//! Decoding a [`PlanRequest`]: every code checked, lengths and values validated once, into a
//! [`PlanSpec`] the planner can use without further checks.

use edm_model::Model;
use edm_msgs::{
    PLAN_ACTION_CANCEL, PLAN_ACTION_PLAN, PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest,
};
use edm_plan::{BaseMode, DurationSpec, EeAxes, Goal, Method, PlanProblem, Profile, TimingLaw};

/// Longest accepted motion (s).
pub const MAX_DURATION_S: f64 = 600.0;
/// Stream / sample rates accepted (Hz).
pub const RATE_RANGE_HZ: (f64, f64) = (1.0, 10_000.0);

/// Why a request cannot be planned as sent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequestError {
    #[error("unknown {field} code {code}")]
    UnknownCode { field: &'static str, code: u8 },
    #[error("the request has {got} joints, the model {expected}")]
    WrongDof { expected: usize, got: usize },
    #[error("{field} is not finite")]
    NonFinite { field: &'static str },
    #[error("duration {0} s: must be in (0, {MAX_DURATION_S}] s")]
    BadDuration(f64),
    #[error("rate {0} Hz: must be in [1, 10000] Hz")]
    BadRate(f64),
    #[error("end-effector goals have 2 or 3 coordinates, not {0}")]
    BadEeDims(u8),
    #[error("end-effector axes code {0}: give 0 (every axis of the arm), 2 (x, y) or 3 (x, y, z)")]
    BadEeAxes(u8),
}

/// What a request asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Plan (and maybe stream) this.
    Plan(Box<PlanSpec>),
    /// Cancel the plan being computed.
    Cancel,
}

/// A checked plan request.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSpec {
    pub request_id: u64,
    /// The problem for [`edm_plan::plan`], the same one `edm plan` solves.
    pub problem: PlanProblem,
    /// Sample and stream rate (Hz).
    pub rate_hz: f64,
    pub stream: bool,
}

fn finite(field: &'static str, v: &[f64]) -> Result<(), RequestError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(RequestError::NonFinite { field })
    }
}

/// The request's method as the library's.
pub fn method(m: PlanMethod) -> Method {
    match m {
        PlanMethod::Straight => Method::Straight,
        PlanMethod::HotSpot => Method::HotSpot,
        PlanMethod::Relocate => Method::Relocate,
        PlanMethod::ZeroDisturbance => Method::ZeroDisturbance,
    }
}

impl Action {
    /// Checks `req` against `model`; `default_rate_hz` applies when the request gives 0.
    pub fn parse(
        req: &PlanRequest,
        model: &Model,
        default_rate_hz: f64,
    ) -> Result<Action, RequestError> {
        let code = |field: &'static str, code: u8| RequestError::UnknownCode { field, code };
        match req.action {
            PLAN_ACTION_CANCEL => return Ok(Action::Cancel),
            PLAN_ACTION_PLAN => {}
            other => return Err(code("action", other)),
        }
        Ok(Action::Plan(Box::new(PlanSpec::parse(
            req,
            model,
            default_rate_hz,
        )?)))
    }
}

impl PlanSpec {
    /// Checks a plan request against `model`; `default_rate_hz` applies when it gives 0.
    pub fn parse(
        req: &PlanRequest,
        model: &Model,
        default_rate_hz: f64,
    ) -> Result<PlanSpec, RequestError> {
        let code = |field: &'static str, code: u8| RequestError::UnknownCode { field, code };
        let m = PlanMethod::from_code(req.method).ok_or(code("method", req.method))?;
        let profile =
            match PlanProfile::from_code(req.profile).ok_or(code("profile", req.profile))? {
                PlanProfile::ConstantAcceleration => Profile::ConstantAcceleration,
                PlanProfile::HalfSine => Profile::HalfSine,
                PlanProfile::MinimumJerk => Profile::MinimumJerk,
            };
        let base = match PlanBase::from_code(req.base).ok_or(code("base", req.base))? {
            PlanBase::Held => BaseMode::Held,
            PlanBase::FreeFloating => BaseMode::FreeFloating,
        };
        let goal_kind =
            PlanGoal::from_code(req.goal_kind).ok_or(code("goal_kind", req.goal_kind))?;
        let n = model.dof();
        if req.dof as usize != n {
            return Err(RequestError::WrongDof {
                expected: n,
                got: req.dof as usize,
            });
        }
        let from = req.from().to_vec();
        finite("from", &from)?;
        let goal = match goal_kind {
            PlanGoal::Joints => {
                let to = req.to().to_vec();
                finite("to", &to)?;
                Goal::Joints(to)
            }
            PlanGoal::EndEffector => {
                if !(2..=3).contains(&req.ee_dims) {
                    return Err(RequestError::BadEeDims(req.ee_dims));
                }
                let coordinates = req.goal_ee_n_m[..usize::from(req.ee_dims)].to_vec();
                finite("goal_ee_n_m", &coordinates)?;
                let axes = match req.ee_axes {
                    0 => None,
                    2 => Some(EeAxes::Xy),
                    3 => Some(EeAxes::Xyz),
                    other => return Err(RequestError::BadEeAxes(other)),
                };
                Goal::EndEffector { coordinates, axes }
            }
        };
        let duration = match req.duration_auto {
            0 => {
                let d = req.duration_s;
                if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
                    return Err(RequestError::BadDuration(d));
                }
                DurationSpec::Seconds(d)
            }
            1 => DurationSpec::Auto,
            other => return Err(code("duration_auto", other)),
        };
        let rate_hz = if req.stream_rate_hz == 0.0 {
            default_rate_hz
        } else {
            req.stream_rate_hz
        };
        if !(rate_hz.is_finite() && (RATE_RANGE_HZ.0..=RATE_RANGE_HZ.1).contains(&rate_hz)) {
            return Err(RequestError::BadRate(rate_hz));
        }
        let frame = req.ee_frame();
        Ok(PlanSpec {
            request_id: req.request_id,
            problem: PlanProblem {
                method: method(m),
                from,
                goal,
                ee_frame: (!frame.is_empty()).then_some(frame),
                base,
                profile,
                timing: TimingLaw::Profile,
                duration,
                sample_period_s: 1.0 / rate_hz,
            },
            rate_hz,
            stream: req.stream != 0,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn request(n: usize) -> PlanRequest {
        let mut r = PlanRequest::ZERO;
        r.dof = n as u32;
        r.duration_s = 2.0;
        r.method = PlanMethod::ZeroDisturbance.code();
        r.profile = PlanProfile::HalfSine.code();
        r.goal_kind = PlanGoal::EndEffector.code();
        r.ee_dims = 2;
        r.goal_ee_n_m = [1.0, 2.0, 0.0];
        r
    }

    #[test]
    fn a_good_request_parses_and_bad_ones_say_why() {
        let m = edm_testkit::shipped_model("table2_three_link");
        let s = PlanSpec::parse(&request(3), &m, 500.0).unwrap();
        assert_eq!(s.rate_hz, 500.0);
        assert_eq!(s.problem.sample_period_s, 2e-3);
        assert_eq!(
            s.problem.goal,
            Goal::EndEffector {
                coordinates: vec![1.0, 2.0],
                axes: None
            }
        );
        assert_eq!(s.problem.duration, DurationSpec::Seconds(2.0));
        let mut r = request(3);
        r.duration_auto = 1;
        r.ee_axes = 3;
        r.set_ee_frame("tip");
        let s = PlanSpec::parse(&r, &m, 500.0).unwrap();
        assert_eq!(s.problem.duration, DurationSpec::Auto);
        assert_eq!(s.problem.ee_frame.as_deref(), Some("tip"));
        let mut r = request(3);
        r.action = PLAN_ACTION_CANCEL;
        assert_eq!(Action::parse(&r, &m, 500.0), Ok(Action::Cancel));
        r.action = 7;
        assert!(matches!(
            Action::parse(&r, &m, 500.0),
            Err(RequestError::UnknownCode {
                field: "action",
                code: 7
            })
        ));
        let mut r = request(3);
        r.ee_axes = 1;
        assert_eq!(
            PlanSpec::parse(&r, &m, 500.0),
            Err(RequestError::BadEeAxes(1))
        );
        assert!(matches!(
            PlanSpec::parse(&request(2), &m, 500.0),
            Err(RequestError::WrongDof {
                expected: 3,
                got: 2
            })
        ));
        let mut r = request(3);
        r.method = 9;
        assert!(matches!(
            PlanSpec::parse(&r, &m, 500.0),
            Err(RequestError::UnknownCode {
                field: "method",
                ..
            })
        ));
        let mut r = request(3);
        r.from[1] = f64::NAN;
        assert!(matches!(
            PlanSpec::parse(&r, &m, 500.0),
            Err(RequestError::NonFinite { field: "from" })
        ));
        let mut r = request(3);
        r.duration_s = -1.0;
        assert!(PlanSpec::parse(&r, &m, 500.0).is_err());
        let mut r = request(3);
        r.stream_rate_hz = 1e6;
        assert!(matches!(
            PlanSpec::parse(&r, &m, 500.0),
            Err(RequestError::BadRate(_))
        ));
        let mut r = request(3);
        r.ee_dims = 4;
        assert!(matches!(
            PlanSpec::parse(&r, &m, 500.0),
            Err(RequestError::BadEeDims(4))
        ));
    }
}
