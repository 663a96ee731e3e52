//! Numerical building blocks with no knowledge of models, kernels or processes, used by
//! `edm-simulation` (joint trajectories), `edm-map` (zero-disturbance curves) and `edm-plan`
//! (timing and curve paths):
//!
//! - [`profile`]: rest-to-rest time scalings (half-sine, constant acceleration, minimum jerk)
//!   and straight segments through waypoints timed by them ([`ProfiledPath`]);
//! - [`spline`]: the clamped cubic spline through joint samples ([`SplineTrajectory`]);
//! - [`ode`]: a Dormand–Prince 5(4) integrator with error control ([`ode::Dopri5`]);
//! - [`display`]: numbers in error messages ([`display::readable`]).
//!
//! Units: times in s, joint values in rad (m for prismatic joints), rates per s.

pub mod display;
pub mod ode;
pub mod profile;
pub mod spline;

pub use profile::{Profile, ProfiledPath};
pub use spline::SplineTrajectory;

/// Which one-sided limit to take where `q̈` jumps (at the ends of a profile or a spline,
/// between segments). An integrator stage at the start of a step uses the right limit, one at
/// the end of a step the left limit, so a jump on a step boundary costs no accuracy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// Errors from building a profiled path or a spline from waypoints or samples.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    #[error("a trajectory needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    #[error(
        "sample times must be finite and strictly increasing: row {row} has {time} s after {previous} s"
    )]
    NotIncreasing {
        row: usize,
        previous: f64,
        time: f64,
    },
    #[error("sample {row} has {got} values, expected {expected}")]
    RowLength {
        row: usize,
        expected: usize,
        got: usize,
    },
    #[error("sample {row}, joint {joint}: the value is not finite")]
    NonFiniteSample { row: usize, joint: usize },
    #[error("a segment duration or start time must be positive and finite, got {0} s")]
    BadDuration(f64),
}
