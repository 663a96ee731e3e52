//! Errors of the planner.

use edm_dynamics::KernelError;
use edm_lines::LineError;

/// Where the kernel flow — the end effector moved straight to the goal inside `Ker(Z2)` —
/// stopped, and why: there the arm's motions that leave the spacecraft undisturbed cannot
/// move the end effector along one direction.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowStall {
    /// The configuration where the flow stopped (rad or m).
    pub q: Vec<f64>,
    /// How far from the goal the end effector stopped (m).
    pub distance_m: f64,
    /// The direction the motions inside `Ker(Z2)` lost there: unit, inertial axes (the
    /// task's first axes).
    pub lost_direction_n: Vec<f64>,
    /// The smallest singular value of `A N` there (m/rad): how little the end effector
    /// moves along that direction per radian of such motion.
    pub sigma_min_m_per_rad: f64,
}

impl std::fmt::Display for FlowStall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let dir: Vec<String> = self
            .lost_direction_n
            .iter()
            .map(|v| format!("{v:.2}"))
            .collect();
        write!(
            f,
            "moved straight towards it without disturbing the spacecraft, the end effector \
             stops {:.3} m short, where such motions can no longer move it along ({}) \
             (smallest singular value of A N {:.1e} m/rad)",
            self.distance_m,
            dir.join(", "),
            self.sigma_min_m_per_rad
        )
    }
}

/// Everything that can go wrong while planning.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("the dynamics kernel failed")]
    Kernel(#[from] KernelError),
    #[error("tracing a zero-disturbance line")]
    Lines(#[from] LineError),
    #[error("{what} has {got} values, expected {expected}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{0} must be finite and positive")]
    NotPositive(&'static str),
    #[error(
        "a duration of {duration_s:e} s sampled every {sample_period_s:e} s needs more than \
         {limit} samples"
    )]
    TooManySamples {
        duration_s: f64,
        sample_period_s: f64,
        limit: usize,
    },
    #[error("method '{method}' needs {needs}")]
    Unsupported { method: &'static str, needs: String },
    #[error("frame index {0} is out of range")]
    UnknownFrame(usize),
    #[error(
        "no configuration puts the end effector at {target:?} m (inverse kinematics ends \
         {error_m:.3e} m from it)"
    )]
    IkFailed { target: Vec<f64>, error_m: f64 },
    /// One sentence, with the reason the straight motion stops where the kernel flow
    /// found one; the attempts behind it are in `attempts` ([`PlanError::detail`]).
    #[error(
        "no zero-disturbance path found to the end-effector goal {goal_n:?} m: the closest \
         attempt ends {best_error_m:.3e} m from it{}",
        stall.as_ref().map_or(String::new(), |s| format!("; {s}"))
    )]
    ZeroDisturbanceNotFound {
        goal_n: Vec<f64>,
        best_error_m: f64,
        attempts: String,
        /// Where and why the kernel flow along the straight end-effector line stopped.
        stall: Option<FlowStall>,
    },
    #[error(
        "the end-effector goal is {distance_m:.3} m from the shoulder, beyond the arm's reach \
         of {reach_m:.3} m"
    )]
    OutOfReach { distance_m: f64, reach_m: f64 },
    #[error(
        "the end-effector goal is {distance_m:.3} m from the centre of the free-floating arm's \
         reach, beyond its {reach_m:.3} m: no motion at zero momentum with the attitude held \
         gets there (the centre is the system centre of mass, which stays put, plus the fixed \
         part of the virtual manipulator)"
    )]
    BeyondFreeFloatingReach { distance_m: f64, reach_m: f64 },
    #[error("the end effector is already at the goal (error {error_m:.3e} m): nothing to plan")]
    AlreadyAtGoal { error_m: f64 },
    #[error(
        "the path stops in the middle (joint speed {min_speed:.3e} against a mean of \
         {mean_speed:.3e} per unit s): it cannot be traversed by arc length"
    )]
    Cusp { min_speed: f64, mean_speed: f64 },
    #[error("the path integration failed near s = {s:.6} (step below minimum)")]
    IntegrationFailed { s: f64 },
    #[error("no spacecraft rotation puts the goal on the start's zero-disturbance line")]
    NoRelocation,
    #[error("the grid search found no path")]
    NoGraphPath,
    #[error("{what} has a value that is not finite (index {index})")]
    NotFinite { what: &'static str, index: usize },
    #[error(
        "{what}: joint '{joint}' at {} is outside its position limits [{lower}, {upper}] \
         (rad or m)",
        edm_numeric::display::readable(*.value)
    )]
    OutsideLimits {
        what: &'static str,
        joint: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("the model has no frame '{0}'")]
    UnknownFrameName(String),
    #[error(
        "z = {z_m} m is off this planar arm's plane: its end effector stays at z = {plane_z_m} m"
    )]
    OffPlane { z_m: f64, plane_z_m: f64 },
    #[error("{axes} end-effector axes constrained but {coordinates} coordinates given")]
    AxesMismatch { axes: usize, coordinates: usize },
    #[error(
        "this spatial arm takes an X,Y,Z end-effector goal; to constrain x and y only, ask for \
         the axes x,y explicitly"
    )]
    SpatialGoalNeedsZ,
    #[error(
        "an `auto` duration needs joint velocity or acceleration limits, and the model gives \
         none; give the duration in seconds"
    )]
    NoRateLimits,
    #[error(
        "no timing of this path lasts {duration_s:e} s within the joint-rate bounds of the \
         minimum-peak timing"
    )]
    TooFastForRateBounds { duration_s: f64 },
    #[error(
        "a {duration_s:e} s timing of this path is beyond floating-point range: the reference \
         profile's joint accelerations underflow to zero; give a shorter duration"
    )]
    DurationUnderflows { duration_s: f64 },
}

impl PlanError {
    /// The detail behind a one-sentence refusal (the attempts of the zero-disturbance search),
    /// for a `--verbose` output or a log.
    pub fn detail(&self) -> Option<&str> {
        match self {
            PlanError::ZeroDisturbanceNotFound { attempts, .. } => Some(attempts),
            _ => None,
        }
    }
}
