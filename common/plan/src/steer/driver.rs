//! The planner's entry points: one horizontal path from the first initial control that
//! converges and passes the checks, else a chain.

use edm_model::Model;
use nalgebra::{DVector, Vector3};

use super::chain::chain_path;
use super::checks::{dopri_endpoint, within_limits};
use super::flow::{FlowOutcome, Reference, kernel_flow_control};
use super::guesses::ordered_guesses;
use super::newton::{Band, continuation, newton};
use super::options::{Attempt, AttemptOutcome, EeGoalReport, EeSteerOptions, InitialGuess};
use super::reach::refuse_beyond_reach;
use super::task::{Task, shoulder_n};
use crate::arclength::ArcLengthPath;
use crate::chain::RestChain;
use crate::ee::{EeKinematics, EeTask};
use crate::error::PlanError;
use crate::horizontal::{Controls, HorizontalField, HorizontalPath};
use crate::path::{JointPath, PathPoint, dist};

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
    validate(model, from, &goal_n, opts)?;
    refuse_beyond_reach(model, &task, from, &goal_n)?;
    let first = match solve_direct(model, from, task, goal_n, opts) {
        Ok((path, report)) => return Ok((EePath::Single(Box::new(path)), report)),
        Err(e @ PlanError::ZeroDisturbanceNotFound { .. }) => e,
        Err(e) => return Err(e),
    };
    chain_path(model, from, task, goal_n, opts, first)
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

/// One horizontal path, reparameterised by joint arc length.
pub(super) type Single<'m> = ArcLengthPath<HorizontalPath<'m>>;

/// One horizontal path from the first initial control that converges and passes the checks.
pub(super) fn solve_direct<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<(Single<'m>, EeGoalReport), PlanError> {
    validate(model, from, &goal_n, opts)?;
    let dims = task.dims;
    let mut t = Task {
        kin: EeKinematics::new(model, task, from)?,
        dims,
    };
    let x0 = t.kin.position_n(from)?;
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let start_err = (&x0v - &goal).norm();
    if start_err <= opts.accept_m {
        return Err(PlanError::AlreadyAtGoal { error_m: start_err });
    }
    // First, where the arm has null directions to spare, the kernel flow along the straight
    // end-effector line (Newton only polishes it); the other initial controls, whose goal
    // locus tracing costs more, are built only if it is not accepted.
    let p = shoulder_n(model, &task);
    let pivot = DVector::from_iterator(dims, (0..dims).map(|i| p[i]));
    let mut guesses = Vec::new();
    let reference = Reference {
        x0: x0v.clone(),
        goal: goal.clone(),
    };
    // A kernel failure on the way ends the flow like a collapsed `A N`: the other initial
    // controls are still tried (as a failed Newton attempt does).
    let mut stall = None;
    match kernel_flow_control(&mut t, from, &reference, opts.basis) {
        Ok(FlowOutcome::Control(c)) => guesses.push((InitialGuess::KernelFlow, c)),
        Ok(FlowOutcome::Stalled(s)) => stall = Some(s),
        Ok(FlowOutcome::None)
        | Err(PlanError::Kernel(_))
        | Err(PlanError::IntegrationFailed { .. }) => {}
        Err(e) => return Err(e),
    }
    let mut problem = Problem {
        model,
        field: HorizontalField::new(model),
        task: t,
        band: Band::new(model, opts.limit_margin),
        from,
        x0: x0v,
        goal,
        pivot,
        opts,
    };
    let mut attempts = Vec::new();
    let mut best = f64::INFINITY;
    let mut others_added = false;
    let mut next = 0;
    loop {
        if next == guesses.len() && !others_added {
            others_added = true;
            let more = ordered_guesses(
                model,
                &mut problem.task,
                &mut problem.field,
                from,
                &goal_n,
                opts,
            )?;
            guesses.extend(more);
        }
        let Some((guess, c0)) = guesses.get(next).cloned() else {
            break;
        };
        next += 1;
        let (attempt, candidate) = problem.attempt(guess, c0)?;
        if attempt.ee_error_m.is_finite() {
            best = best.min(attempt.ee_error_m);
        }
        attempts.push(attempt);
        let Some(candidate) = candidate else {
            continue;
        };
        let goal_q = candidate.path.end().to_vec();
        let arc = match ArcLengthPath::new(*candidate.path, opts.arc_intervals) {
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
            ee_error_m: candidate.ee_error_m,
            goal_q,
            path_length_rad: arc.length(),
            flow_check_rad: candidate.flow_check_rad,
            control_norm: candidate.control.norm(),
            segments: 1,
            attempts,
        };
        return Ok((arc, report));
    }
    Err(PlanError::ZeroDisturbanceNotFound {
        goal_n: problem.goal.iter().copied().collect(),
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
        stall,
    })
}

/// The start configuration's length, the grid and basis sizes, a finite goal.
fn validate(
    model: &Model,
    from: &[f64],
    goal_n: &Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<(), PlanError> {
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
    Ok(())
}

/// What every attempt of one single-path problem works with. Goal, start position and
/// pivot (the shoulder) in inertial axes (m), first `dims` components.
struct Problem<'a, 'm> {
    model: &'m Model,
    field: HorizontalField<'m>,
    task: Task<'m>,
    band: Band,
    from: &'a [f64],
    x0: DVector<f64>,
    goal: DVector<f64>,
    pivot: DVector<f64>,
    opts: &'a EeSteerOptions,
}

/// A control that passed every check: its path, end-effector error (m) and flow check (rad).
struct Candidate<'m> {
    path: Box<HorizontalPath<'m>>,
    control: Controls,
    ee_error_m: f64,
    flow_check_rad: f64,
}

/// The checks' verdict on a converged control.
enum Verdict<'m> {
    /// Accepted: the path, end-effector error (m), flow check (rad).
    Accept(Box<HorizontalPath<'m>>, f64, f64),
    /// Rejected with this outcome and end-effector error (m).
    Reject(AttemptOutcome, f64),
    /// The flow check failed on this RK4 grid: double it and run Newton again.
    Refine,
}

impl<'m> Problem<'_, 'm> {
    /// One initial control: Newton (continuation first for the continuation guesses), the
    /// checks, and a finer RK4 grid while the flow check asks for one.
    fn attempt(
        &mut self,
        guess: InitialGuess,
        c0: Controls,
    ) -> Result<(Attempt, Option<Candidate<'m>>), PlanError> {
        let mut steps = self.opts.steps;
        let mut c = c0;
        let mut iterations = 0;
        loop {
            let (next, it, err, outcome) = self.run(guess, iterations == 0, c, steps)?;
            c = next;
            iterations += it;
            let attempt = |ee_error_m, outcome| Attempt {
                guess,
                iterations,
                ee_error_m,
                outcome,
            };
            if outcome != AttemptOutcome::Accepted {
                return Ok((attempt(err, outcome), None));
            }
            match self.check(&c, steps)? {
                Verdict::Accept(path, ee_error_m, flow_check_rad) => {
                    let done = attempt(ee_error_m, AttemptOutcome::Accepted);
                    let candidate = Candidate {
                        path,
                        control: c,
                        ee_error_m,
                        flow_check_rad,
                    };
                    return Ok((done, Some(candidate)));
                }
                Verdict::Reject(outcome, ee_error_m) => {
                    return Ok((attempt(ee_error_m, outcome), None));
                }
                Verdict::Refine => steps *= 2,
            }
        }
    }

    /// Newton from `c` (by continuation on the `first` run of a continuation guess). An
    /// integration or kernel failure ends the attempt as [`AttemptOutcome::Failed`].
    fn run(
        &mut self,
        guess: InitialGuess,
        first: bool,
        c: Controls,
        steps: usize,
    ) -> Result<(Controls, usize, f64, AttemptOutcome), PlanError> {
        let opts = self.opts;
        let run = if first
            && matches!(
                guess,
                InitialGuess::ArcContinuation
                    | InitialGuess::LineContinuation
                    | InitialGuess::RichArcContinuation
            ) {
            let pivot = (guess != InitialGuess::LineContinuation).then_some(&self.pivot);
            let stages = if guess == InitialGuess::RichArcContinuation {
                2
            } else {
                1
            } * opts.continuation_stages;
            continuation(
                &mut self.field,
                &mut self.task,
                &self.band,
                self.from,
                &self.x0,
                &self.goal,
                pivot,
                c,
                steps,
                stages,
                opts,
            )
        } else {
            newton(
                &mut self.field,
                &mut self.task,
                &self.band,
                self.from,
                &self.goal,
                c,
                steps,
                opts,
            )
        };
        match run {
            Err(PlanError::IntegrationFailed { .. }) | Err(PlanError::Kernel(_)) => Ok((
                Controls::constant(&vec![0.0; self.from.len()], 1),
                0,
                f64::NAN,
                AttemptOutcome::Failed,
            )),
            other => other,
        }
    }

    /// The independent checks of a converged control on an RK4 grid of `steps`: the
    /// end-effector error of the last node, the joint limits, the Dormand–Prince endpoint.
    fn check(&mut self, c: &Controls, steps: usize) -> Result<Verdict<'m>, PlanError> {
        let path = HorizontalPath::new(self.model, c.clone(), self.from, steps)?;
        let end = path.end().to_vec();
        let ee_err = (self.task.position(&end)? - &self.goal).norm();
        if ee_err > self.opts.accept_m {
            return Ok(Verdict::Reject(AttemptOutcome::NotConverged, ee_err));
        }
        if !within_limits(self.model, path.nodes()) {
            return Ok(Verdict::Reject(AttemptOutcome::JointLimit, ee_err));
        }
        Ok(
            match dopri_endpoint(&mut self.field, c, self.from).map(|q| dist(&q, &end)) {
                Ok(d) if d <= self.opts.flow_check_rad => {
                    Verdict::Accept(Box::new(path), ee_err, d)
                }
                Ok(_) if steps < self.opts.max_steps => Verdict::Refine,
                _ => Verdict::Reject(AttemptOutcome::FlowCheck, ee_err),
            },
        )
    }
}
