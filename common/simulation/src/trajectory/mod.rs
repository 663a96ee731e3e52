//! Joint trajectories `q(t)` with `q̇(t)` and `q̈(t)` in the model's joint order: from CSV
//! samples (clamped cubic spline, [`edm_numeric::spline`]) or programmatic rest-to-rest
//! profiles ([`edm_numeric::profile`]). Times are simulation time (s); before the first and after the last time the
//! end configuration is held.

use edm_numeric::display::readable;
use edm_numeric::{CurveError, ProfiledPath, Side, SplineTrajectory};

pub mod csv;
pub mod stream;

pub use self::csv::parse_csv;
pub use stream::PiecewiseAccelerationStream;

/// Errors from building or reading a trajectory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("trajectory CSV header: {0}")]
    Header(String),
    #[error("trajectory CSV: {0}")]
    Csv(String),
    #[error("trajectory CSV line {line}, column '{column}': '{text}' is not a number")]
    NotANumber {
        line: usize,
        column: String,
        text: String,
    },
    #[error("trajectory CSV line {line}, column '{column}': the value is not finite")]
    NonFinite { line: usize, column: String },
    #[error(
        "trajectory CSV line {line}, column '{column}': {value:e} is beyond ±{limit:e} \
         (s, rad or m)"
    )]
    OutOfRange {
        line: usize,
        column: String,
        value: f64,
        limit: f64,
    },
    #[error(
        "trajectory CSV line {line}: time {} s is only {:e} s after the previous row \
         ({} s); rows must be at least {min:e} s apart",
        readable(*.time),
        time - previous,
        readable(*.previous)
    )]
    StepTooSmall {
        line: usize,
        previous: f64,
        time: f64,
        min: f64,
    },
    #[error(
        "trajectory CSV line {line}: time {} s does not increase (previous row: {} s); \
         times must be strictly increasing",
        readable(*.time),
        readable(*.previous)
    )]
    NonMonotonic {
        line: usize,
        previous: f64,
        time: f64,
    },
    #[error(transparent)]
    Curve(#[from] CurveError),
}

/// A joint trajectory of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Trajectory {
    Spline(SplineTrajectory),
    Profiled(ProfiledPath),
}

impl Trajectory {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        match self {
            Trajectory::Spline(s) => s.dof(),
            Trajectory::Profiled(p) => p.dof(),
        }
    }
    /// When the motion starts (s).
    pub fn start_time(&self) -> f64 {
        match self {
            Trajectory::Spline(s) => s.start_time(),
            Trajectory::Profiled(p) => p.start_time(),
        }
    }
    /// When the motion ends (s).
    pub fn end_time(&self) -> f64 {
        match self {
            Trajectory::Spline(s) => s.end_time(),
            Trajectory::Profiled(p) => p.end_time(),
        }
    }
    /// Writes `q` (rad or m), `q̇` (/s) and `q̈` (/s²) at time `t` (s); each slice has
    /// [`Trajectory::dof`] entries. Does not allocate.
    pub fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            Trajectory::Spline(s) => s.sample(t, side, q, qd, qdd),
            Trajectory::Profiled(p) => p.sample(t, side, q, qd, qdd),
        }
    }
}

impl From<SplineTrajectory> for Trajectory {
    fn from(s: SplineTrajectory) -> Self {
        Trajectory::Spline(s)
    }
}

impl From<ProfiledPath> for Trajectory {
    fn from(p: ProfiledPath) -> Self {
        Trajectory::Profiled(p)
    }
}
