//! Zero-disturbance paths to an inertial end-effector goal, for redundant arms (spacecraft
//! held in place, or free floating at zero momentum).
//!
//! # Why not follow a straight end-effector line
//! Moving inside `Ker(Z2)` while the end effector follows a prescribed path `x(s)` fixes the
//! joint rates: `q' = N (A N)⁺ x'` (`N` a basis of `Ker(Z2)`, `A` the task Jacobian). For the
//! planar 3-link arm `A N` is 2×2 and goes singular on a surface of joint space
//! (`det [A; Z2] = 0`); about half of the straight end-effector lines tried met it. And
//! `Ker(Z2)` is not integrable (`ω ∧ dω ≠ 0` for the planar 3-link arm), so there is no
//! zero-disturbance *surface* to intersect with the goal locus: the goal configuration must
//! be found together with the path.
//!
//! # The method: Newton on path space
//! By Chow's theorem a bracket-generating distribution connects every pair of nearby
//! configurations by a horizontal curve, and a generic horizontal curve is a *regular* point
//! of the endpoint map: small changes of its control move its endpoint in every direction
//! of joint space, not only along `Ker(Z2)`. So:
//!
//! 1. A path is the horizontal flow `q' = P(q) w(s)` of a polynomial control
//!    ([`crate::horizontal`]): zero disturbance by construction, whatever the control.
//! 2. The control's coefficients `c` are found by Newton's method on the end-effector
//!    residual `r(c) = x(q(1; c)) − x_g` (2 or 3 equations, `K·n` unknowns) with
//!    minimum-norm steps `Δc = −Gᵀ (G Gᵀ)⁻¹ r`, `G = (∂x/∂q) (∂q(1)/∂c)` from the
//!    variational equation, a step cap and a backtracking line search (Divelbiss & Wen's
//!    path-space Newton; Sussmann's continuation method). `G` loses rank only if the end
//!    configuration is a kinematic singularity of the arm (or the control is abnormal),
//!    not on the `det [A; Z2] = 0` surface, which the path crosses freely. The goal
//!    configuration on the goal locus falls out of the iteration; the end-effector path is
//!    whatever curve the arm's tip draws. Joint limits: every node that leaves the limits
//!    (narrowed by `limit_margin`) adds a linearised equation pulling it back to the edge
//!    (the furthest node of each excursion), and the line search minimises end-effector
//!    error + limit violation.
//! 3. Initial controls, tried in turn until one is accepted:
//!    - for arms with more null directions of `Z2` than task axes (a 7-DOF arm and a 3-D
//!      goal), first the kernel flow (`steer/flow.rs`): resolved rates inside `Ker(Z2)` along the
//!      straight end-effector line, fitted to a polynomial control — Newton only polishes
//!      it; the guesses below are built only if it is not accepted;
//!    - constants `q* − q₀` towards the points `q*` of the goal locus ([`crate::locus`],
//!      traced through IK solutions) where the straight joint line from the start has no
//!      net attitude change to first order — the paper's intersection of its
//!      zero-disturbance "surface" with the goal locus, used as a guess only;
//!    - from the zero control, continuation over intermediate goals moved in 8 stages along
//!      the arc about the shoulder (then along the straight line), a loose tolerance on the
//!      intermediate goals;
//!    - the constants `N (A N)⁺ (x_g − x₀)` (when `A N` is regular at the start),
//!      `A⁺ (x_g − x₀)`, and `q* − q₀` towards IK solutions from several seeds;
//!    - a richer control (12 polynomials per joint) by arc continuation in 16 stages.
//! 4. A converged candidate is accepted only if independent checks pass: the end-effector
//!    error (forward kinematics of the last node) ≤ `accept_m`; the RK4 endpoint agrees with
//!    a Dormand–Prince integration of the same control (rtol 1e-12) to `flow_check_rad` (else
//!    the RK4 grid is doubled and Newton resumes), so the discrete path is the true
//!    horizontal flow; every node within the joint limits.
//! 5. If no single path is accepted — typically a swing of more than ≈90° about the
//!    shoulder, which a zero-disturbance motion can only make by long "swimming" loops —
//!    the goal is split into 2, 3, … `max_segments` sub-goals on the arc about the shoulder
//!    and each piece is planned as above from the end of the previous one; the pieces are
//!    joined by [`crate::chain::RestChain`], which stops at every junction (continuous joint
//!    velocity). If that fails too, the planner returns
//!    [`PlanError::ZeroDisturbanceNotFound`] with the best error and each attempt's outcome
//!    — never a path that misses — and, where the kernel flow stopped short, where it
//!    stopped and the end-effector direction that motions inside `Ker(Z2)` lost there
//!    ([`crate::FlowStall`]: the reason a person reads first). A goal beyond a proven bound is refused at once, before
//!    any search (`steer/reach.rs`): held, beyond the chain's length from the shoulder
//!    ([`PlanError::OutOfReach`]); free floating, beyond the virtual manipulator's reach
//!    about the fixed centre of mass ([`PlanError::BeyondFreeFloatingReach`]).
//!
//! A single path is reparameterised by joint arc length ([`crate::arclength`]), so a
//! velocity profile shapes the joint speed.
//!
//! Measured on the Table 2 arm (`examples/ee_survey.rs`, see docs/EXPERIMENTS.md): every
//! problem with a swing of up to 90° about the shoulder solved, held and free floating; the
//! larger swings mostly by chains, with joint travel of tens of radians.
//!
//! Frames: goals and end-effector positions in inertial axes (m), with the spacecraft pose of
//! the task at the start; joint values in rad.

mod chain;
mod checks;
mod driver;
mod flow;
mod guesses;
mod newton;
mod options;
mod reach;
mod task;

pub use driver::{EePath, ee_goal_path, ee_goal_path_with};
pub use options::{Attempt, AttemptOutcome, EeGoalReport, EeSteerOptions, InitialGuess};
pub use reach::FreeFloatingReach;
