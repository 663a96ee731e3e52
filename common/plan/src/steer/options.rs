//! The planner's settings and its report: options, initial guesses, attempts.

use serde::Serialize;

/// Settings of the end-effector zero-disturbance planner.
#[derive(Debug, Clone, PartialEq)]
pub struct EeSteerOptions {
    /// Legendre polynomials per joint in the control (K).
    pub basis: usize,
    /// RK4 steps of the flow (M).
    pub steps: usize,
    /// Newton iterations per attempt.
    pub max_iterations: usize,
    /// Newton stops below this end-effector error (m).
    pub tolerance_m: f64,
    /// A candidate is accepted at or below this end-effector error (m).
    pub accept_m: f64,
    /// Largest Newton step in coefficient norm (rad per unit s).
    pub max_step: f64,
    /// Largest allowed `|q_RK4(1) − q_DOPRI(1)|` (rad).
    pub flow_check_rad: f64,
    /// Intervals of the arc-length table.
    pub arc_intervals: usize,
    /// How many inverse-kinematics seeds give initial controls.
    pub ik_seeds: usize,
    /// Goal stages of the continuation attempt.
    pub continuation_stages: usize,
    /// Newton tolerance on the intermediate goals of a continuation (m).
    pub stage_tolerance_m: f64,
    /// Goal-locus points (nearest first) that give initial controls.
    pub locus_candidates: usize,
    /// Polynomials per joint of the last-resort attempt (0: none).
    pub rich_basis: usize,
    /// Newton keeps every node this far inside the joint limits (rad or m).
    pub limit_margin: f64,
    /// The RK4 grid is refined (doubled) up to this many steps when the flow check fails.
    pub max_steps: usize,
    /// Most horizontal paths chained (with stops) when no single one is found; 1: none.
    pub max_segments: usize,
}

impl Default for EeSteerOptions {
    fn default() -> Self {
        EeSteerOptions {
            basis: 6,
            steps: 100,
            max_iterations: 40,
            tolerance_m: 1e-12,
            accept_m: 1e-9,
            max_step: 2.0,
            flow_check_rad: 1e-8,
            arc_intervals: 1000,
            ik_seeds: 4,
            continuation_stages: 8,
            stage_tolerance_m: 1e-4,
            locus_candidates: 4,
            rich_basis: 12,
            limit_margin: 0.02,
            max_steps: 1600,
            max_segments: 4,
        }
    }
}

/// Where an initial control came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialGuess {
    /// The Legendre fit of the kernel flow `q' = N (A N)⁺ (x_g − x₀)` along the straight
    /// end-effector line (with feedback towards it), for arms with more null directions of
    /// `Z2` than task axes ([`super::flow`]).
    KernelFlow,
    /// `N (A N)⁺ (x_g − x₀)` at the start.
    KernelDirection,
    /// `A⁺ (x_g − x₀)` at the start.
    TaskDirection,
    /// `q* − q₀` towards the k-th inverse-kinematics solution.
    TowardsIk(usize),
    /// `q* − q₀` towards the k-th nearest point of the goal locus where the straight
    /// joint line from the start has no net attitude change (to first order): the paper's
    /// intersection of the zero-disturbance "surface" with the goal locus.
    TowardsLocus(usize),
    /// From the zero control, Newton on goals moved from the start to the goal in stages
    /// along the straight line.
    LineContinuation,
    /// As `LineContinuation`, the goals moved along an arc about the arm's shoulder (radius
    /// and direction interpolated): the natural path of a large swing.
    ArcContinuation,
    /// `ArcContinuation` with `rich_basis` polynomials and twice the stages.
    RichArcContinuation,
}

/// How an attempt ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AttemptOutcome {
    Accepted,
    /// Newton made no progress (line search failed) or ran out of iterations.
    NotConverged,
    /// `G Gᵀ` was singular (end configuration at a kinematic singularity).
    Singular,
    /// A node left the joint limits.
    JointLimit,
    /// The RK4 flow and the Dormand–Prince check disagreed.
    FlowCheck,
    /// The kernel or the integrator failed on the way.
    Failed,
}

/// One attempt from one initial control.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    pub guess: InitialGuess,
    pub iterations: usize,
    /// End-effector error at the end of the attempt (m).
    pub ee_error_m: f64,
    pub outcome: AttemptOutcome,
}

/// Outcome of the end-effector method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EeGoalReport {
    /// Start and goal end-effector positions, inertial (m).
    pub start_n: [f64; 3],
    pub goal_n: [f64; 3],
    /// `|x(q(1)) − x_g|` of the accepted path (m).
    pub ee_error_m: f64,
    /// The configuration reached (rad): a point of the goal locus.
    pub goal_q: Vec<f64>,
    /// Joint-space arc length of the path (rad).
    pub path_length_rad: f64,
    /// `|q_RK4(1) − q_DOPRI(1)|` (rad): the discrete flow against an adaptive integration.
    pub flow_check_rad: f64,
    /// `(∫|w|² ds)^½` of the accepted control (the largest, for a chain).
    pub control_norm: f64,
    /// Horizontal paths in the chain (1: a single path, no stop).
    pub segments: usize,
    pub attempts: Vec<Attempt>,
}
