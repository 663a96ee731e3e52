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
//!    — never a path that misses. A held-spacecraft goal beyond the arm's reach is refused
//!    at once ([`PlanError::OutOfReach`]).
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

use edm_model::Model;
use edm_numeric::ode::{Dopri5, Tolerances};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

use crate::arclength::ArcLengthPath;
use crate::chain::RestChain;
use crate::ee::{BaseMode, EeKinematics, EeTask, min_norm_solve, solve_position_ik};
use crate::error::PlanError;
use crate::horizontal::{
    Controls, HorizontalField, HorizontalPath, SensitiveFlow, flow_nodes, flow_with_sensitivity,
};
use crate::locus::{LocusOptions, TaskMap, straight_net_rotation, trace_locus};
use crate::path::{JointPath, PathPoint, dist};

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

/// Inertial end-effector position (first `dims` axes) and its Jacobian by central
/// differences (dims × n).
struct Task<'m> {
    kin: EeKinematics<'m>,
    dims: usize,
}

impl TaskMap for Task<'_> {
    fn dims(&self) -> usize {
        self.dims
    }
    fn position(&mut self, q: &[f64]) -> Result<DVector<f64>, PlanError> {
        Task::position(self, q)
    }
    fn jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError> {
        Task::jacobian(self, q)
    }
}

impl Task<'_> {
    fn position(&mut self, q: &[f64]) -> Result<DVector<f64>, PlanError> {
        let x = self.kin.position_n(q)?;
        Ok(DVector::from_iterator(
            self.dims,
            (0..self.dims).map(|i| x[i]),
        ))
    }
    fn jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError> {
        let n = q.len();
        let eps = 1e-6;
        let mut j = DMatrix::zeros(self.dims, n);
        let mut p = q.to_vec();
        for c in 0..n {
            p[c] = q[c] + eps;
            let a = self.position(&p)?;
            p[c] = q[c] - eps;
            let b = self.position(&p)?;
            p[c] = q[c];
            j.set_column(c, &((a - b) / (2.0 * eps)));
        }
        Ok(j)
    }
}

/// The inertial position (m, spacecraft at the task's start pose) of the first joint on the
/// chain from the spacecraft to the task's frame: the arm's shoulder.
fn shoulder_n(model: &Model, task: &EeTask) -> Vector3<f64> {
    let mut body = model.frames().get(task.frame).map_or(0, |f| f.body);
    while body > 0 && model.joints()[body - 1].parent != 0 {
        body = model.joints()[body - 1].parent;
    }
    let p_b = if body > 0 {
        model.joints()[body - 1].origin.translation.vector
    } else {
        Vector3::zeros()
    };
    task.pose.to_inertial(&p_b)
}

fn within_limits(model: &Model, nodes: &[Vec<f64>]) -> bool {
    nodes.iter().all(|q| {
        model.joints().iter().zip(q).all(|(j, v)| {
            j.limits
                .position
                .is_none_or(|(lo, hi)| *v >= lo && *v <= hi)
        })
    })
}

/// The endpoint of the control's flow by Dormand–Prince (rtol 1e-12): an integrator
/// independent of the RK4 grid.
fn dopri_endpoint(
    field: &mut HorizontalField<'_>,
    controls: &Controls,
    q0: &[f64],
) -> Result<Vec<f64>, PlanError> {
    let n = q0.len();
    let tol = Tolerances {
        rtol: 1e-12,
        atol: 1e-14,
        h_max: 0.05,
        h_min: 1e-12,
    };
    let mut phi = vec![0.0; controls.k];
    let mut w = vec![0.0; n];
    let mut f = |s: f64, q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
        controls.eval(s, &mut phi, &mut w);
        field.project(q, &w, dq)
    };
    let mut ode = Dopri5::new(n);
    let mut y = q0.to_vec();
    ode.integrate_to(&mut f, 0.0, &mut y, 1.0, 1e-2, &tol)?
        .ok_or(PlanError::IntegrationFailed { s: 0.0 })?;
    Ok(y)
}

/// Joint-position limits narrowed by a margin (rad or m), per joint; `None` if unlimited.
struct Band {
    limits: Vec<Option<(f64, f64)>>,
}

impl Band {
    fn new(model: &Model, margin: f64) -> Band {
        Band {
            limits: model
                .joints()
                .iter()
                .map(|j| {
                    j.limits.position.map(|(lo, hi)| {
                        let m = margin.min(0.25 * (hi - lo));
                        (lo + m, hi - m)
                    })
                })
                .collect(),
        }
    }

    /// Σ over joints of how far the nodes leave the band (rad or m).
    fn violation(&self, nodes: &[Vec<f64>]) -> f64 {
        let mut total = 0.0;
        for (j, lim) in self.limits.iter().enumerate() {
            if let Some((lo, hi)) = lim {
                let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
                for q in nodes {
                    top = top.max(q[j]);
                    bottom = bottom.min(q[j]);
                }
                total += (top - hi).max(0.0) + (lo - bottom).max(0.0);
            }
        }
        total
    }

    /// Linearised constraints that pull every excursion out of the band back to its edge:
    /// for each joint and each run of nodes beyond an edge, the node furthest out gives the
    /// row `∂q_ij/∂c` and the target change `edge − q_ij`.
    fn pull_back(&self, flow: &SensitiveFlow) -> Vec<(Vec<f64>, f64)> {
        let mut rows = Vec::new();
        for (j, lim) in self.limits.iter().enumerate() {
            let Some((lo, hi)) = *lim else { continue };
            for (edge, above) in [(hi, true), (lo, false)] {
                let beyond = |v: f64| if above { v - edge } else { edge - v };
                let mut run: Option<(usize, f64)> = None;
                for (i, q) in flow.nodes.iter().enumerate() {
                    let b = beyond(q[j]);
                    if b > 0.0 {
                        if run.is_none_or(|(_, best)| b > best) {
                            run = Some((i, b));
                        }
                    } else if let Some((k, _)) = run.take() {
                        rows.push((
                            flow.sens[k].row(j).iter().copied().collect(),
                            edge - flow.nodes[k][j],
                        ));
                    }
                }
                if let Some((k, _)) = run {
                    rows.push((
                        flow.sens[k].row(j).iter().copied().collect(),
                        edge - flow.nodes[k][j],
                    ));
                }
            }
        }
        rows
    }
}

/// Newton from one initial control. Returns the converged control, iterations, the
/// end-effector error and the outcome.
#[allow(clippy::too_many_arguments)]
fn newton(
    field: &mut HorizontalField<'_>,
    task: &mut Task<'_>,
    band: &Band,
    q0: &[f64],
    goal: &DVector<f64>,
    mut c: Controls,
    steps: usize,
    opts: &EeSteerOptions,
) -> Result<(Controls, usize, f64, AttemptOutcome), PlanError> {
    // Merit: end-effector error (m) + band violation (rad).
    let merit = |field: &mut HorizontalField<'_>,
                 task: &mut Task<'_>,
                 c: &Controls|
     -> Result<(f64, f64), PlanError> {
        let nodes = flow_nodes(field, c, q0, steps)?;
        let end = nodes.last().map_or(q0, Vec::as_slice);
        Ok(((task.position(end)? - goal).norm(), band.violation(&nodes)))
    };
    let mut err = f64::INFINITY;
    let mut viol = 0.0;
    for it in 0..opts.max_iterations {
        let flow = flow_with_sensitivity(field, &c, q0, steps)?;
        let Some(sens) = flow.end_sensitivity() else {
            return Ok((c, it, err, AttemptOutcome::Failed));
        };
        let r = task.position(flow.end())? - goal;
        err = r.norm();
        viol = band.violation(&flow.nodes);
        if err <= opts.tolerance_m && viol == 0.0 {
            return Ok((c, it, err, AttemptOutcome::Accepted));
        }
        let g = task.jacobian(flow.end())? * sens;
        let pulls = band.pull_back(&flow);
        let rows = task.dims + pulls.len();
        let p = g.ncols();
        let mut a = DMatrix::zeros(rows, p);
        let mut rhs = DVector::zeros(rows);
        a.rows_mut(0, task.dims).copy_from(&g);
        rhs.rows_mut(0, task.dims).copy_from(&(-&r));
        for (k, (row, target)) in pulls.iter().enumerate() {
            for (col, v) in row.iter().enumerate() {
                a[(task.dims + k, col)] = *v;
            }
            rhs[task.dims + k] = *target;
        }
        let aat = &a * a.transpose();
        let scale = aat.trace().max(1e-300);
        let Some(chol) = (aat + DMatrix::identity(rows, rows) * (1e-12 * scale)).cholesky() else {
            return Ok((c, it, err, AttemptOutcome::Singular));
        };
        let mut step = a.transpose() * chol.solve(&rhs);
        if !step.iter().all(|v| v.is_finite()) {
            return Ok((c, it, err, AttemptOutcome::Singular));
        }
        let len = step.norm();
        if len > opts.max_step {
            step *= opts.max_step / len;
        }
        let current = err + viol;
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let mut trial = c.clone();
            for (t, d) in trial.c.iter_mut().zip(step.iter()) {
                *t += alpha * d;
            }
            match merit(field, task, &trial) {
                Ok((e, v))
                    if e + v < current * (1.0 - 1e-4 * alpha)
                        || (e <= opts.tolerance_m && v == 0.0) =>
                {
                    c = trial;
                    accepted = true;
                    break;
                }
                Ok(_) | Err(PlanError::IntegrationFailed { .. }) => alpha *= 0.5,
                Err(e) => return Err(e),
            }
        }
        if !accepted {
            let outcome = if err <= opts.accept_m && viol == 0.0 {
                AttemptOutcome::Accepted
            } else if viol > 0.0 {
                AttemptOutcome::JointLimit
            } else {
                AttemptOutcome::NotConverged
            };
            return Ok((c, it + 1, err, outcome));
        }
    }
    let (e, v) = merit(field, task, &c)?;
    let outcome = if e <= opts.accept_m && v == 0.0 {
        AttemptOutcome::Accepted
    } else if v > 0.0 {
        AttemptOutcome::JointLimit
    } else {
        AttemptOutcome::NotConverged
    };
    let _ = viol;
    Ok((c, opts.max_iterations, e, outcome))
}

/// The intermediate goal at fraction `u` from `x0` to `goal`: on the straight line, or (with
/// a `pivot`) on the arc about it — radius interpolated linearly, direction by the angle in
/// the plane (2 axes) or by spherical interpolation (3 axes; the line if the directions are
/// nearly opposite).
fn stage_goal(
    x0: &DVector<f64>,
    goal: &DVector<f64>,
    pivot: Option<&DVector<f64>>,
    u: f64,
) -> DVector<f64> {
    let line = x0 + (goal - x0) * u;
    let Some(p) = pivot else { return line };
    let (a, b) = (x0 - p, goal - p);
    let (ra, rb) = (a.norm(), b.norm());
    if ra < 1e-9 || rb < 1e-9 {
        return line;
    }
    let r = (1.0 - u) * ra + u * rb;
    if a.len() == 2 {
        let (ta, tb) = (a[1].atan2(a[0]), b[1].atan2(b[0]));
        let mut d = tb - ta;
        d -= (2.0 * std::f64::consts::PI) * (d / (2.0 * std::f64::consts::PI)).round();
        let t = ta + u * d;
        return p + DVector::from_vec(vec![r * t.cos(), r * t.sin()]);
    }
    let (ua, ub) = (a / ra, b / rb);
    let cos = ua.dot(&ub).clamp(-1.0, 1.0);
    let th = cos.acos();
    if !(1e-9..=std::f64::consts::PI - 1e-3).contains(&th) {
        return line;
    }
    let dir = (ua * ((1.0 - u) * th).sin() + ub * (u * th).sin()) / th.sin();
    p + dir * r
}

/// Newton on intermediate goals at `u = k/S`, `k = 1..S` ([`stage_goal`]), each from the
/// previous solution.
#[allow(clippy::too_many_arguments)]
fn continuation(
    field: &mut HorizontalField<'_>,
    task: &mut Task<'_>,
    band: &Band,
    q0: &[f64],
    x0: &DVector<f64>,
    goal: &DVector<f64>,
    pivot: Option<&DVector<f64>>,
    mut c: Controls,
    steps: usize,
    stages: usize,
    opts: &EeSteerOptions,
) -> Result<(Controls, usize, f64, AttemptOutcome), PlanError> {
    let stages = stages.max(1);
    let mut total = 0;
    // Intermediate goals need only be near: Newton stops at a loose tolerance there.
    let loose = EeSteerOptions {
        tolerance_m: opts.stage_tolerance_m.max(opts.tolerance_m),
        accept_m: opts.stage_tolerance_m.max(opts.accept_m),
        ..opts.clone()
    };
    for k in 1..=stages {
        let target = stage_goal(x0, goal, pivot, k as f64 / stages as f64);
        let o = if k == stages { opts } else { &loose };
        let (next, it, err, outcome) = newton(field, task, band, q0, &target, c, steps, o)?;
        total += it;
        c = next;
        if outcome != AttemptOutcome::Accepted || k == stages {
            return Ok((c, total, err, outcome));
        }
    }
    Ok((c, total, f64::INFINITY, AttemptOutcome::NotConverged))
}

/// The initial controls, in the order they are tried.
fn initial_controls(
    model: &Model,
    task: &mut Task<'_>,
    field: &mut HorizontalField<'_>,
    q0: &[f64],
    goal_n: &Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<Vec<(InitialGuess, Controls)>, PlanError> {
    let n = q0.len();
    let x0 = task.position(q0)?;
    let d = DVector::from_iterator(task.dims, (0..task.dims).map(|i| goal_n[i])) - &x0;
    let a = task.jacobian(q0)?;
    let mut out = Vec::new();
    // Null basis of Z2 at the start (from the field's kernel evaluation).
    let mut probe = vec![0.0; n];
    let mut basis = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        field.project(q0, &e, &mut probe)?;
        basis.set_column(j, &DVector::from_column_slice(&probe));
    }
    // P = N Nᵀ: its range is Ker(Z2); N (A N)⁺ d = P (A P)⁺ d.
    let (wk, smin) = min_norm_solve(&(&a * &basis), &d);
    if smin > 1e-6 {
        out.push((
            InitialGuess::KernelDirection,
            Controls::constant((&basis * wk).as_slice(), opts.basis),
        ));
    }
    let (wt, _) = min_norm_solve(&a, &d);
    out.push((
        InitialGuess::TaskDirection,
        Controls::constant(wt.as_slice(), opts.basis),
    ));
    // IK seeds: the start, then the start with joints 2.. mirrored (the other elbow), then
    // deterministic offsets.
    let frame = task.kin.task.frame;
    let pose = task.kin.task.pose;
    let mut seeds: Vec<Vec<f64>> = vec![q0.to_vec()];
    let mut mirrored = q0.to_vec();
    for v in mirrored.iter_mut().skip(1) {
        *v = -*v;
    }
    seeds.push(mirrored);
    for k in 0..opts.ik_seeds.saturating_sub(2) {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        seeds.push(
            (0..n)
                .map(|j| q0[j] + sign * 0.7 * (1.0 + k as f64) * ((j + 1) as f64).cos())
                .collect(),
        );
    }
    let mut solutions: Vec<Vec<f64>> = Vec::new();
    for seed in seeds.iter().take(opts.ik_seeds) {
        // IK for the held spacecraft; for a free-floating task it only seeds the search.
        if let Ok(q) = solve_position_ik(model, frame, pose, task.dims, goal_n, seed)
            && solutions.iter().all(|s| dist(s, &q) > 1e-3)
        {
            solutions.push(q);
        }
    }
    let mut locus = locus_candidates(model, task, q0, goal_n, &solutions)?;
    locus.truncate(opts.locus_candidates);
    let mut first: Vec<(InitialGuess, Controls)> = locus
        .iter()
        .enumerate()
        .map(|(k, q)| {
            let w: Vec<f64> = (0..n).map(|j| q[j] - q0[j]).collect();
            (
                InitialGuess::TowardsLocus(k),
                Controls::constant(&w, opts.basis),
            )
        })
        .collect();
    for (k, q) in solutions.iter().enumerate() {
        let w: Vec<f64> = (0..n).map(|j| q[j] - q0[j]).collect();
        out.push((
            InitialGuess::TowardsIk(k),
            Controls::constant(&w, opts.basis),
        ));
    }
    first.extend(out);
    Ok(first)
}

/// Points of the goal locus (traced through each IK solution, in the free-floating case
/// re-solved for the task's own map) where the straight line from `q0` has no net attitude
/// change: sign changes of its z component for planar arms, local minima of its norm
/// otherwise. Nearest to `q0` first.
fn locus_candidates(
    model: &Model,
    task: &mut Task<'_>,
    q0: &[f64],
    goal_n: &Vector3<f64>,
    solutions: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>, PlanError> {
    let goal = DVector::from_iterator(task.dims, (0..task.dims).map(|i| goal_n[i]));
    let mut ws = edm_dynamics::Workspace::new(model);
    let planar = model.is_planar_about_z();
    let mut found: Vec<Vec<f64>> = Vec::new();
    for seed in solutions {
        let mut q = seed.clone();
        if !newton_onto(task, &goal, &mut q)? {
            continue;
        }
        if found.iter().any(|f| dist(f, &q) < 1e-6) {
            continue;
        }
        let line = trace_locus(model, task, &q, LocusOptions::default())?;
        let mut rot = Vec::with_capacity(line.len());
        for p in &line {
            rot.push(straight_net_rotation(model, &mut ws, q0, p, 16)?);
        }
        for k in 1..line.len() {
            let hit = if planar {
                let (a, b) = (rot[k - 1].z, rot[k].z);
                (a.signum() != b.signum()).then(|| a / (a - b))
            } else if k + 1 < line.len()
                && rot[k].norm() <= rot[k - 1].norm()
                && rot[k].norm() <= rot[k + 1].norm()
            {
                Some(1.0)
            } else {
                None
            };
            if let Some(u) = hit {
                let mut p: Vec<f64> = (0..q0.len())
                    .map(|j| line[k - 1][j] + u * (line[k][j] - line[k - 1][j]))
                    .collect();
                if newton_onto(task, &goal, &mut p)? && found.iter().all(|f| dist(f, &p) > 1e-3) {
                    found.push(p);
                }
            }
        }
    }
    found.sort_by(|a, b| dist(a, q0).total_cmp(&dist(b, q0)));
    Ok(found)
}

/// Minimum-norm Newton onto the goal of `task` (to 1e-12 m); false if it fails.
fn newton_onto(task: &mut Task<'_>, goal: &DVector<f64>, q: &mut [f64]) -> Result<bool, PlanError> {
    for _ in 0..30 {
        let e = goal - task.position(q)?;
        if e.norm() < 1e-12 {
            return Ok(true);
        }
        let j = task.jacobian(q)?;
        let Some(chol) = (&j * j.transpose()).cholesky() else {
            return Ok(false);
        };
        let mut dq = j.transpose() * chol.solve(&e);
        if dq.norm() > 0.3 {
            dq *= 0.3 / dq.norm();
        }
        for (v, d) in q.iter_mut().zip(dq.iter()) {
            *v += d;
        }
    }
    Ok(false)
}

/// The zero-disturbance path to an inertial end-effector goal, with the default options.
pub fn ee_goal_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
) -> Result<(EePath<'m>, EeGoalReport), PlanError> {
    ee_goal_path_with(model, from, task, goal_n, &EeSteerOptions::default())
}

/// The zero-disturbance path to an inertial end-effector goal (see the module docs): one
/// horizontal path if any initial control converges, else a chain of 2, 3, … up to
/// `max_segments` horizontal paths through intermediate goals on the arc about the
/// shoulder, with a stop at each junction.
pub fn ee_goal_path_with<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<(EePath<'m>, EeGoalReport), PlanError> {
    if task.mode == BaseMode::Held
        && let Some(reach) = reach_bound(model, &task)
    {
        let d = (0..task.dims)
            .map(|i| (goal_n[i] - shoulder_n(model, &task)[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d > reach {
            return Err(PlanError::OutOfReach {
                distance_m: d,
                reach_m: reach,
            });
        }
    }
    let first = match solve_direct(model, from, task, goal_n, opts) {
        Ok((path, report)) => return Ok((EePath::Single(Box::new(path)), report)),
        Err(e @ PlanError::ZeroDisturbanceNotFound { .. }) => e,
        Err(e) => return Err(e),
    };
    let dims = task.dims;
    let mut kin = EeKinematics::new(model, task, from)?;
    let x0 = kin.position_n(from)?;
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let p = shoulder_n(model, &task);
    let pivot = DVector::from_iterator(dims, (0..dims).map(|i| p[i]));
    let mut failures = Vec::new();
    'chains: for count in 2..=opts.max_segments {
        let mut segments = Vec::with_capacity(count);
        let mut reports: Vec<EeGoalReport> = Vec::with_capacity(count);
        let mut q = from.to_vec();
        for k in 1..=count {
            let sub = stage_goal(&x0v, &goal, Some(&pivot), k as f64 / count as f64);
            let mut sub_n = goal_n;
            for i in 0..dims {
                sub_n[i] = sub[i];
            }
            // The spacecraft pose where this segment starts (free floating: translated).
            let seg_task = EeTask {
                pose: kin.spacecraft_pose(&q)?,
                ..task
            };
            match solve_direct(model, &q, seg_task, sub_n, opts) {
                Ok((path, report)) => {
                    q = report.goal_q.clone();
                    segments.push(path);
                    reports.push(report);
                }
                Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
                    failures.push(format!(
                        "{count} segments: segment {k} not found (best {best_error_m:.1e} m)"
                    ));
                    continue 'chains;
                }
                Err(e) => return Err(e),
            }
        }
        let x_end = kin.position_n(&q)?;
        let ee_error_m = (0..dims)
            .map(|i| (x_end[i] - goal_n[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if ee_error_m > opts.accept_m {
            failures.push(format!("{count} segments: end error {ee_error_m:.1e} m"));
            continue;
        }
        let Some(chain) = RestChain::new(segments) else {
            continue;
        };
        let report = EeGoalReport {
            start_n: [x0.x, x0.y, x0.z],
            goal_n: [goal_n.x, goal_n.y, goal_n.z],
            ee_error_m,
            goal_q: q,
            path_length_rad: chain.length(),
            flow_check_rad: reports.iter().map(|r| r.flow_check_rad).fold(0.0, f64::max),
            control_norm: reports.iter().map(|r| r.control_norm).fold(0.0, f64::max),
            segments: count,
            attempts: reports.into_iter().flat_map(|r| r.attempts).collect(),
        };
        return Ok((EePath::Chain(chain), report));
    }
    match first {
        PlanError::ZeroDisturbanceNotFound {
            goal_n,
            best_error_m,
            attempts,
        } => Err(PlanError::ZeroDisturbanceNotFound {
            goal_n,
            best_error_m,
            attempts: if failures.is_empty() {
                attempts
            } else {
                format!("{attempts}; then {}", failures.join("; "))
            },
        }),
        other => Err(other),
    }
}

/// A zero-disturbance end-effector path: one horizontal path, or several with stops.
#[derive(Debug, Clone)]
pub enum EePath<'m> {
    Single(Box<ArcLengthPath<HorizontalPath<'m>>>),
    Chain(RestChain<ArcLengthPath<HorizontalPath<'m>>>),
}

impl JointPath for EePath<'_> {
    fn length(&self) -> f64 {
        match self {
            EePath::Single(p) => p.length(),
            EePath::Chain(p) => p.length(),
        }
    }
    fn sample(&mut self, s: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        match self {
            EePath::Single(p) => p.sample(s),
            EePath::Chain(p) => p.sample(s),
        }
    }
}

/// An upper bound (m) on the distance from the shoulder to the task frame: the sum of the
/// joint-to-joint offsets along the chain; `None` if the chain has a prismatic joint.
fn reach_bound(model: &Model, task: &EeTask) -> Option<f64> {
    let frame = model.frames().get(task.frame)?;
    let mut total = frame.placement.translation.vector.norm();
    let mut body = frame.body;
    while body > 0 {
        let joint = &model.joints()[body - 1];
        if !joint.kind.is_rotational() {
            return None;
        }
        if joint.parent != 0 {
            total += joint.origin.translation.vector.norm();
        }
        body = joint.parent;
    }
    Some(total)
}

/// One horizontal path from the first initial control that converges and passes the checks.
fn solve_direct<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<(ArcLengthPath<HorizontalPath<'m>>, EeGoalReport), PlanError> {
    let n = model.dof();
    if from.len() != n {
        return Err(PlanError::WrongLength {
            what: "configuration",
            expected: n,
            got: from.len(),
        });
    }
    if opts.steps == 0 || opts.basis == 0 {
        return Err(PlanError::NotPositive("RK4 steps and basis size"));
    }
    if !goal_n.iter().all(|v| v.is_finite()) {
        return Err(PlanError::NotPositive("end-effector goal (finite)"));
    }
    let dims = task.dims;
    let mut t = Task {
        kin: EeKinematics::new(model, task, from)?,
        dims,
    };
    let x0 = t.kin.position_n(from)?;
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let start_err = (DVector::from_iterator(dims, (0..dims).map(|i| x0[i])) - &goal).norm();
    if start_err <= opts.accept_m {
        return Err(PlanError::AlreadyAtGoal { error_m: start_err });
    }
    let mut field = HorizontalField::new(model);
    let zero = Controls {
        n,
        k: opts.basis,
        c: vec![0.0; n * opts.basis],
    };
    let mut guesses = initial_controls(model, &mut t, &mut field, from, &goal_n, opts)?;
    let locus_end = guesses
        .iter()
        .position(|(g, _)| !matches!(g, InitialGuess::TowardsLocus(_)))
        .unwrap_or(guesses.len());
    guesses.insert(locus_end, (InitialGuess::LineContinuation, zero.clone()));
    guesses.insert(locus_end, (InitialGuess::ArcContinuation, zero));
    if opts.rich_basis > opts.basis {
        // Last resort for large swings: a richer control (more loops in joint space).
        guesses.push((
            InitialGuess::RichArcContinuation,
            Controls {
                n,
                k: opts.rich_basis,
                c: vec![0.0; n * opts.rich_basis],
            },
        ));
    }
    let mut attempts = Vec::new();
    let mut best = f64::INFINITY;
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let band = Band::new(model, opts.limit_margin);
    let pivot = {
        let p = shoulder_n(model, &task);
        DVector::from_iterator(dims, (0..dims).map(|i| p[i]))
    };
    for (guess, c0) in guesses {
        let mut steps = opts.steps;
        let mut c = c0;
        let mut iterations = 0;
        let mut accepted = None;
        let (mut err, mut outcome);
        loop {
            let run = if iterations == 0
                && matches!(
                    guess,
                    InitialGuess::ArcContinuation
                        | InitialGuess::LineContinuation
                        | InitialGuess::RichArcContinuation
                ) {
                let pivot = (guess != InitialGuess::LineContinuation).then_some(&pivot);
                let stages = if guess == InitialGuess::RichArcContinuation {
                    2
                } else {
                    1
                } * opts.continuation_stages;
                continuation(
                    &mut field, &mut t, &band, from, &x0v, &goal, pivot, c, steps, stages, opts,
                )
            } else {
                newton(&mut field, &mut t, &band, from, &goal, c, steps, opts)
            };
            let (next, it, e, o) = match run {
                Ok(v) => v,
                Err(PlanError::IntegrationFailed { .. }) | Err(PlanError::Kernel(_)) => (
                    Controls::constant(&vec![0.0; n], 1),
                    0,
                    f64::NAN,
                    AttemptOutcome::Failed,
                ),
                Err(e) => return Err(e),
            };
            c = next;
            iterations += it;
            err = e;
            outcome = o;
            if outcome != AttemptOutcome::Accepted {
                break;
            }
            // Independent checks of the candidate.
            let path = HorizontalPath::new(model, c.clone(), from, steps)?;
            let end = path.end().to_vec();
            let ee_err = (t.position(&end)? - &goal).norm();
            err = ee_err;
            if ee_err > opts.accept_m {
                outcome = AttemptOutcome::NotConverged;
                break;
            }
            if !within_limits(model, path.nodes()) {
                outcome = AttemptOutcome::JointLimit;
                break;
            }
            match dopri_endpoint(&mut field, &c, from).map(|q| dist(&q, &end)) {
                Ok(d) if d <= opts.flow_check_rad => {
                    accepted = Some((path, ee_err, d));
                    break;
                }
                // A finer RK4 grid, then Newton again from this control.
                Ok(_) if steps < opts.max_steps => steps *= 2,
                _ => {
                    outcome = AttemptOutcome::FlowCheck;
                    break;
                }
            }
        }
        if err.is_finite() {
            best = best.min(err);
        }
        attempts.push(Attempt {
            guess,
            iterations,
            ee_error_m: err,
            outcome,
        });
        if let Some((path, ee_err, check)) = accepted {
            let goal_q = path.end().to_vec();
            let control_norm = c.norm();
            let arc = match ArcLengthPath::new(path, opts.arc_intervals) {
                Ok(a) => a,
                Err(PlanError::Cusp { .. }) => {
                    if let Some(last) = attempts.last_mut() {
                        last.outcome = AttemptOutcome::Failed;
                    }
                    continue;
                }
                Err(e) => return Err(e),
            };
            let report = EeGoalReport {
                start_n: [x0.x, x0.y, x0.z],
                goal_n: [goal_n.x, goal_n.y, goal_n.z],
                ee_error_m: ee_err,
                goal_q,
                path_length_rad: arc.length(),
                flow_check_rad: check,
                control_norm,
                segments: 1,
                attempts,
            };
            return Ok((arc, report));
        }
    }
    Err(PlanError::ZeroDisturbanceNotFound {
        goal_n: goal.iter().copied().collect(),
        best_error_m: best,
        attempts: attempts
            .iter()
            .map(|a| {
                format!(
                    "{:?}: {:?} after {} iterations",
                    a.guess, a.outcome, a.iterations
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
    })
}
