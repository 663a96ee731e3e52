//! Decoding a [`PlanRequest`]: every code checked, lengths and values validated once, into a
//! [`PlanSpec`] the planner can use without further checks.

use edm_model::Model;
use edm_msgs::{PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest};
use edm_plan::{BaseMode, Profile};
use nalgebra::Vector3;

/// Longest accepted motion (s).
pub const MAX_DURATION_S: f64 = 600.0;
/// Stream / sample rates accepted (Hz).
pub const RATE_RANGE_HZ: (f64, f64) = (1.0, 10_000.0);
/// Most samples of one trajectory.
pub const MAX_SAMPLES: usize = 1_000_000;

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
    #[error("{samples} samples ({duration_s} s at {rate_hz} Hz) exceed {MAX_SAMPLES}")]
    TooManySamples {
        samples: usize,
        duration_s: f64,
        rate_hz: f64,
    },
    #[error("end-effector goals have 2 or 3 axes, not {0}")]
    BadEeDims(u8),
}

/// The goal of a plan.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Joint values (rad or m), model order.
    Joints(Vec<f64>),
    /// Inertial end-effector position (m), first `dims` axes used.
    EndEffector {
        position_n: Vector3<f64>,
        dims: usize,
    },
}

/// A checked request.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSpec {
    pub request_id: u64,
    pub method: PlanMethod,
    pub profile: Profile,
    pub base: BaseMode,
    /// Start configuration (rad or m).
    pub from: Vec<f64>,
    pub goal: Goal,
    /// Duration (s).
    pub duration_s: f64,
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

impl PlanSpec {
    /// Checks `req` against `model`; `default_rate_hz` applies when the request gives 0.
    pub fn parse(
        req: &PlanRequest,
        model: &Model,
        default_rate_hz: f64,
    ) -> Result<PlanSpec, RequestError> {
        let code = |field: &'static str, code: u8| RequestError::UnknownCode { field, code };
        let method = PlanMethod::from_code(req.method).ok_or(code("method", req.method))?;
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
                let dims = usize::from(req.ee_dims);
                let g = &req.goal_ee_n_m;
                finite("goal_ee_n_m", &g[..dims])?;
                let z = if dims == 3 { g[2] } else { 0.0 };
                Goal::EndEffector {
                    position_n: Vector3::new(g[0], g[1], z),
                    dims,
                }
            }
        };
        let d = req.duration_s;
        if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
            return Err(RequestError::BadDuration(d));
        }
        let rate_hz = if req.stream_rate_hz == 0.0 {
            default_rate_hz
        } else {
            req.stream_rate_hz
        };
        if !(rate_hz.is_finite() && (RATE_RANGE_HZ.0..=RATE_RANGE_HZ.1).contains(&rate_hz)) {
            return Err(RequestError::BadRate(rate_hz));
        }
        let samples = (d * rate_hz).round() as usize + 1;
        if samples > MAX_SAMPLES {
            return Err(RequestError::TooManySamples {
                samples,
                duration_s: d,
                rate_hz,
            });
        }
        Ok(PlanSpec {
            request_id: req.request_id,
            method,
            profile,
            base,
            from,
            goal,
            duration_s: d,
            rate_hz,
            stream: req.stream != 0,
        })
    }

    /// The sample period (s): the duration divided into a whole number of periods of about
    /// `1/rate` (so the last sample lands on the duration).
    pub fn sample_period_s(&self) -> f64 {
        let intervals = (self.duration_s * self.rate_hz).round().max(1.0);
        self.duration_s / intervals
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
        assert!((s.sample_period_s() - 2e-3).abs() < 1e-15);
        assert_eq!(
            s.goal,
            Goal::EndEffector {
                position_n: Vector3::new(1.0, 2.0, 0.0),
                dims: 2
            }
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
