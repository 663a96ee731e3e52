//! Swimming: a chain of horizontal paths for goals the motion inside `Ker(Z2)` alone does
//! not reach.
//!
//! On a redundant arm (`Ker(Z2)` of more dimensions than the task) the kernel flow towards a
//! goal can run into configurations where `A N` (task Jacobian × null basis of `Z2`) loses a
//! direction: no zero-disturbance velocity moves the end effector that way (measured on
//! `arm7_large_spacecraft`, docs/EXPERIMENTS.md §5b: 5–8 cm short of goals 0.3 m away). The
//! end effector can still move that way by *loops*: the flow of the control
//! `w(s) = 2πρ (−sin 2πs eₐ + cos 2πs e_b)` (projected onto `Ker(Z2)` like every control,
//! so horizontal) traces a small loop whose net displacement is, to leading order, its area
//! `πρ²` times the Lie bracket `[P eₐ, P e_b]` of the two horizontal fields — a direction
//! outside `Ker(Z2)`. So, from the start, in rounds:
//!
//! 1. the longest prefix of the kernel flow towards the goal that keeps the end effector on
//!    the straight line with `A N` well conditioned ([`super::flow::kernel_flow_prefix`]):
//!    a horizontal path as far as the direct motion goes;
//! 2. the loop (joint pair `(a, b)`, orientation, radius from [`LOOP_RADII`]) whose end
//!    effector moves furthest towards the goal, simulated from where the prefix ended, all
//!    its nodes [`LOOP_MARGIN`] inside the joint limits;
//! 3. from there, the kernel flow polished by Newton on path space to the goal itself
//!    ([`super::driver::solve_direct_with`], kernel flow only); if it is accepted the chain
//!    ends, else the next round.
//!
//! The pieces are joined with a stop at each junction ([`crate::chain::RestChain`]). Every
//! piece is a horizontal path whose RK4 grid is refined until its endpoint agrees with a
//! Dormand–Prince integration of the same control to `flow_check_rad`, inside the joint
//! limits; the last one passes the planner's full checks (end-effector error ≤ `accept_m`).
//!
//! Frames: goals and end-effector positions in inertial axes (m), the spacecraft at the
//! task's start pose (free floating: translated so the centre of mass stays put); joint
//! values in rad.

use edm_model::Model;
use nalgebra::{DVector, Vector3};

use super::checks::{dopri_endpoint, within_limits};
use super::driver::{EePath, Guesses, Single, solve_direct_with};
use super::flow::{Reference, kernel_flow_miss, kernel_flow_prefix, kernel_flow_reach};
use super::options::{Attempt, EeGoalReport, EeSteerOptions};
use super::task::Task;
use crate::arclength::ArcLengthPath;
use crate::chain::RestChain;
use crate::ee::{EeKinematics, EeTask};
use crate::error::PlanError;
use crate::horizontal::{Controls, HorizontalField, HorizontalPath, flow_nodes, legendre_basis};
use crate::path::{JointPath, dist};

/// Most rounds (prefix, loop, attempt at the goal).
const MAX_ROUNDS: usize = 12;
/// Loop radii `ρ` tried (rad): the loop's area is `πρ²`.
const LOOP_RADII: [f64; 3] = [0.1, 0.25, 0.5];
/// Legendre polynomials per joint of a loop control.
const LOOP_BASIS: usize = 12;
/// Radii of the loops in the planes of largest bracket weight (rad).
const BRACKET_RADII: [f64; 6] = [0.1, 0.2, 0.3, 0.5, 0.7, 0.9];
/// RK4 steps of a loop (refined by the flow check).
const LOOP_STEPS: usize = 200;
/// A loop's nodes stay this far inside the joint limits (rad).
const LOOP_MARGIN: f64 = 0.05;
/// A loop must move the end effector at least this far towards the goal (m).
const MIN_GAIN_M: f64 = 1e-4;
/// Gain of the joint centring in the prefix flows (1 per unit `s`).
const CENTRING_GAIN: f64 = 1.0;
/// Weight of the end-effector error across the weak direction of `A N` in a loop's score.
const PERPENDICULAR_WEIGHT: f64 = 0.25;
/// Newton onto the goal is tried from the best loops leaving at most this error (m).
const POLISH_BELOW_M: f64 = 0.03;
/// How many of the best loops (by their score) are scored again by the direct motion after them.
const RESCORE: usize = 8;
/// How many of the best loops are polished by Newton per round.
const POLISH_TRIES: usize = 2;
/// Uniform nodes of the Simpson quadrature of the loop's Legendre coefficients (even).
const LOOP_FIT_NODES: usize = 400;

/// The pieces of a chain so far.
struct Pieces<'m> {
    segments: Vec<Single<'m>>,
    attempts: Vec<Attempt>,
    flow_check_rad: f64,
    control_norm: f64,
}

/// A swimming chain from `from` to the inertial goal `goal_n` (see the module docs), or
/// `Ok(None)` with a line describing how far it got in `notes`.
pub(super) fn swim_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
    notes: &mut Vec<String>,
) -> Result<Option<(EePath<'m>, EeGoalReport)>, PlanError> {
    let dims = task.dims;
    let n = model.dof();
    let mut kin = EeKinematics::new(model, task, from)?;
    let x0 = kin.position_n(from)?;
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let mut field = HorizontalField::new(model);
    let (alpha, beta) = unit_loop();
    let ranges: Vec<Option<(f64, f64)>> = model
        .joints()
        .iter()
        .map(|j| {
            j.limits
                .position
                .map(|(lo, hi)| (0.5 * (lo + hi), 0.5 * (hi - lo)))
        })
        .collect();
    let mut q = from.to_vec();
    let mut pieces = Pieces {
        segments: Vec::new(),
        attempts: Vec::new(),
        flow_check_rad: 0.0,
        control_norm: 0.0,
    };
    let mut best_error = f64::INFINITY;
    for round in 0..MAX_ROUNDS {
        let seg_task = EeTask {
            pose: kin.spacecraft_pose(&q)?,
            ..task
        };
        // The goal itself (round 0: the full planner has just failed from the start).
        if round > 0 {
            match solve_direct_with(model, &q, seg_task, goal_n, opts, Guesses::KernelFlowOnly) {
                Ok((path, report)) => {
                    pieces.flow_check_rad = pieces.flow_check_rad.max(report.flow_check_rad);
                    pieces.control_norm = pieces.control_norm.max(report.control_norm);
                    pieces.attempts.extend(report.attempts);
                    pieces.segments.push(path);
                    q = report.goal_q;
                    return finish(&mut kin, x0, goal_n, q, pieces, opts, notes);
                }
                Err(PlanError::AlreadyAtGoal { .. }) => {
                    return finish(&mut kin, x0, goal_n, q, pieces, opts, notes);
                }
                Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
                    best_error = best_error.min(best_error_m);
                }
                Err(e) => return Err(e),
            }
        }
        // 1. As far as the direct motion inside Ker(Z2) goes.
        let mut t = Task {
            kin: EeKinematics::new(model, seg_task, &q)?,
            dims,
        };
        let reference = Reference {
            x0: t.position(&q)?,
            goal: goal.clone(),
            centring: Some((ranges.clone(), CENTRING_GAIN)),
        };
        let prefix = match kernel_flow_prefix(&mut t, &q, &reference, opts.basis) {
            Ok(c) => c,
            Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => None,
            Err(e) => return Err(e),
        };
        if let Some(c) = prefix.filter(|_| std::env::var_os("EDM_NOPREFIX").is_none()) {
            push_free(model, &mut field, c, &mut q, &mut pieces, opts)?;
        }
        // 2. The loops, best first: the end-effector error each leaves, its component along
        // the direction A N lacks counted in full, the rest (which the direct motion can
        // remove) at [`PERPENDICULAR_WEIGHT`].
        let x = position(&mut kin, &q, dims)?;
        let e = &goal - &x;
        let mut dir = &e / e.norm().max(1e-300);
        if std::env::var_os("EDM_NOPREFIX").is_some() {
            let mut t = Task {
                kin: EeKinematics::new(model, seg_task, &q)?,
                dims,
            };
            let reference = Reference {
                x0: t.position(&q)?,
                goal: goal.clone(),
                centring: Some((ranges.clone(), CENTRING_GAIN)),
            };
            if let Ok(miss) = kernel_flow_miss(&mut t, &q, &reference) {
                dir = &miss / miss.norm().max(1e-300);
            }
        }
        let mut t = Task {
            kin: EeKinematics::new(model, seg_task, &q)?,
            dims,
        };
        let weak = if std::env::var_os("EDM_NOPREFIX").is_some() {
            dir.clone()
        } else {
            weak_direction(&mut t, &q)?.unwrap_or_else(|| dir.clone())
        };
        let score = |r: &DVector<f64>| {
            let along = weak.dot(r);
            let rest = (r - &weak * along).norm_squared();
            (along * along + PERPENDICULAR_WEIGHT * rest).sqrt()
        };
        let now = score(&e);
        let mut candidates = coordinate_loops(n, &alpha, &beta);
        candidates.extend(bracket_loops(&mut t, &mut field, &q, &dir, &alpha, &beta)?);
        let mut ranked: Vec<(f64, f64, Controls)> = Vec::new();
        let mut rejected = 0;
        let total = candidates.len();
        for c in candidates {
            let nodes = match flow_nodes(&mut field, &c, &q, LOOP_STEPS) {
                Ok(nodes) => nodes,
                Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => {
                    continue;
                }
                Err(e) => return Err(e),
            };
            if !inside(model, &nodes, LOOP_MARGIN) {
                rejected += 1;
                continue;
            }
            let end = nodes.last().map_or(q.as_slice(), Vec::as_slice);
            let r = &goal - position(&mut kin, end, dims)?;
            ranked.push((score(&r), r.norm(), c));
        }
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The best few again by the true measure: how close the direct motion gets after them.
        ranked.truncate(RESCORE);
        for entry in ranked.iter_mut() {
            let nodes = flow_nodes(&mut field, &entry.2, &q, LOOP_STEPS)?;
            let end = nodes.last().map_or(q.as_slice(), Vec::as_slice).to_vec();
            let end_task = EeTask {
                pose: kin.spacecraft_pose(&end)?,
                ..task
            };
            let mut te = Task {
                kin: EeKinematics::new(model, end_task, &end)?,
                dims,
            };
            let reference = Reference {
                x0: te.position(&end)?,
                goal: goal.clone(),
                centring: Some((ranges.clone(), CENTRING_GAIN)),
            };
            entry.0 = match kernel_flow_reach(&mut te, &end, &reference) {
                Ok(d) => d,
                Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => entry.1,
                Err(e) => return Err(e),
            }
            .min(entry.1);
        }
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let now = now.min(e.norm());
        // 3. Newton from the best loops onto the goal itself, once they end near it.
        for (_, residual, c) in ranked.iter().take(POLISH_TRIES) {
            if *residual > POLISH_BELOW_M {
                continue;
            }
            match solve_direct_with(model, &q, seg_task, goal_n, opts, Guesses::Only(c.clone())) {
                Ok((path, report)) => {
                    pieces.flow_check_rad = pieces.flow_check_rad.max(report.flow_check_rad);
                    pieces.control_norm = pieces.control_norm.max(report.control_norm);
                    pieces.attempts.extend(report.attempts);
                    pieces.segments.push(path);
                    q = report.goal_q;
                    return finish(&mut kin, x0, goal_n, q, pieces, opts, notes);
                }
                Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
                    best_error = best_error.min(best_error_m);
                }
                Err(e) => return Err(e),
            }
        }
        if std::env::var_os("EDM_SWIM_DEBUG").is_some() {
            eprintln!(
                "swim round {round}: off {:.4} m (weighted {now:.4}) after prefix, best loop leaves {:.4?}, best Newton {best_error:.1e}",
                e.norm(),
                ranked.first().map(|r| (r.0, r.1, r.2.norm()))
            );
            eprintln!("   rejected {rejected}/{total}, q {:.2?}", q);
        }
        let Some((_, _, c)) = ranked
            .into_iter()
            .next()
            .filter(|(sc, _, _)| *sc <= now - MIN_GAIN_M)
        else {
            notes.push(format!(
                "swimming: no loop gains towards the goal after {round} rounds (best {best_error:.1e} m)"
            ));
            return Ok(None);
        };
        if !push_free(model, &mut field, c, &mut q, &mut pieces, opts)? {
            notes.push(format!(
                "swimming: the best loop failed its checks after {round} rounds"
            ));
            return Ok(None);
        }
    }
    notes.push(format!(
        "swimming: not accepted after {MAX_ROUNDS} rounds (best {best_error:.1e} m)"
    ));
    Ok(None)
}

/// The first `dims` inertial end-effector coordinates at `q` (m).
fn position(kin: &mut EeKinematics<'_>, q: &[f64], dims: usize) -> Result<DVector<f64>, PlanError> {
    let x = kin.position_n(q)?;
    Ok(DVector::from_iterator(dims, (0..dims).map(|i| x[i])))
}

/// Every node at least `margin` inside the joint limits.
fn inside(model: &Model, nodes: &[Vec<f64>], margin: f64) -> bool {
    nodes.iter().all(|q| {
        model.joints().iter().zip(q).all(|(j, v)| {
            j.limits
                .position
                .is_none_or(|(lo, hi)| *v >= lo + margin && *v <= hi - margin)
        })
    })
}

/// The Legendre coefficients `(α_k, β_k)` of `−2π sin 2πs` and `2π cos 2πs` on `[0, 1]`
/// ([`LOOP_BASIS`] of each): a loop of unit radius in the integrated control.
fn unit_loop() -> (Vec<f64>, Vec<f64>) {
    let mut alpha = vec![0.0; LOOP_BASIS];
    let mut beta = vec![0.0; LOOP_BASIS];
    let mut phi = vec![0.0; LOOP_BASIS];
    let tau = 2.0 * std::f64::consts::PI;
    for i in 0..=LOOP_FIT_NODES {
        let s = i as f64 / LOOP_FIT_NODES as f64;
        let w = if i == 0 || i == LOOP_FIT_NODES {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        } / (3.0 * LOOP_FIT_NODES as f64);
        legendre_basis(s, &mut phi);
        for k in 0..LOOP_BASIS {
            alpha[k] -= w * phi[k] * tau * (tau * s).sin();
            beta[k] += w * phi[k] * tau * (tau * s).cos();
        }
    }
    (alpha, beta)
}

/// The task direction `A N` moves the end effector least (unit, the left singular vector of
/// its smallest singular value) at `q`; `None` without a kernel.
fn weak_direction(t: &mut Task<'_>, q: &[f64]) -> Result<Option<DVector<f64>>, PlanError> {
    let (a, nb) = t.kin.task_and_null(q)?;
    if nb.ncols() == 0 {
        return Ok(None);
    }
    let svd = (&a * &nb).svd(true, false);
    let Some(u) = svd.u else { return Ok(None) };
    let (i, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |best, (i, v)| if *v < best.1 { (i, *v) } else { best },
        );
    if svd.singular_values.len() < t.dims {
        return Ok(None);
    }
    Ok(Some(u.column(i).into_owned()))
}

/// Loops in every ordered pair of joint axes, of each radius in [`LOOP_RADII`].
fn coordinate_loops(n: usize, alpha: &[f64], beta: &[f64]) -> Vec<Controls> {
    let mut out = Vec::new();
    for a in 0..n {
        for b in 0..n {
            if a != b {
                for rho in LOOP_RADII {
                    out.push(loop_control(n, a, b, rho, alpha, beta));
                }
            }
        }
    }
    out
}

/// Loops in the planes of `Ker(Z2)` at `q` whose Lie brackets move the end effector most
/// along `dir`: with `X_i = P(q) N_i` (N an orthonormal basis of the kernel at `q`), the skew
/// form `B_ij = dirᵀ A [X_i, X_j]` (brackets by central differences of the projected fields),
/// its two invariant planes of largest weight, each with both orientations and the radii
/// [`BRACKET_RADII`] (rad).
fn bracket_loops(
    t: &mut Task<'_>,
    field: &mut HorizontalField<'_>,
    q: &[f64],
    dir: &DVector<f64>,
    alpha: &[f64],
    beta: &[f64],
) -> Result<Vec<Controls>, PlanError> {
    let n = q.len();
    let (_, nb) = t.kin.task_and_null(q)?;
    let k = nb.ncols();
    let a = t.jacobian(q)?;
    let cols: Vec<Vec<f64>> = (0..k)
        .map(|i| nb.column(i).iter().copied().collect())
        .collect();
    // D X_j · X_i by central differences.
    let eps = 1e-6;
    let mut dxv = vec![vec![DVector::<f64>::zeros(n); k]; k];
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    let mut qp = vec![0.0; n];
    for i in 0..k {
        for j in 0..k {
            if i == j {
                continue;
            }
            for m in 0..n {
                qp[m] = q[m] + eps * cols[i][m];
            }
            field.project(&qp, &cols[j], &mut plus)?;
            for m in 0..n {
                qp[m] = q[m] - eps * cols[i][m];
            }
            field.project(&qp, &cols[j], &mut minus)?;
            dxv[j][i] =
                DVector::from_iterator(n, (0..n).map(|m| (plus[m] - minus[m]) / (2.0 * eps)));
        }
    }
    let mut b = nalgebra::DMatrix::<f64>::zeros(k, k);
    for i in 0..k {
        for j in 0..k {
            if i != j {
                let bracket = &dxv[j][i] - &dxv[i][j];
                b[(i, j)] = dir.dot(&(&a * bracket));
            }
        }
    }
    let svd = b.clone().svd(false, true);
    let Some(vt) = svd.v_t else {
        return Ok(Vec::new());
    };
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|x, y| svd.singular_values[*y].total_cmp(&svd.singular_values[*x]));
    let mut out = Vec::new();
    for &p in order.iter().step_by(2).take(2) {
        let x: DVector<f64> = vt.row(p).transpose();
        let y = &b * &x;
        if y.norm() < 1e-12 {
            continue;
        }
        let y = y.normalize();
        let gx = &nb * x;
        let gy = &nb * y;
        for sign in [1.0, -1.0] {
            for rho in BRACKET_RADII {
                out.push(plane_loop(
                    gx.as_slice(),
                    (&gy * sign).as_slice(),
                    rho,
                    alpha,
                    beta,
                ));
            }
        }
    }
    Ok(out)
}

/// The loop control of radius `rho` (rad) in the plane of joint directions `gx`, `gy`.
fn plane_loop(gx: &[f64], gy: &[f64], rho: f64, alpha: &[f64], beta: &[f64]) -> Controls {
    let n = gx.len();
    let k = alpha.len();
    let mut c = vec![0.0; n * k];
    for kk in 0..k {
        for j in 0..n {
            c[kk * n + j] = rho * (alpha[kk] * gx[j] + beta[kk] * gy[j]);
        }
    }
    Controls { n, k, c }
}

/// The loop control of radius `rho` (rad) in joints `a` and `b`.
fn loop_control(n: usize, a: usize, b: usize, rho: f64, alpha: &[f64], beta: &[f64]) -> Controls {
    let k = alpha.len();
    let mut c = vec![0.0; n * k];
    for kk in 0..k {
        c[kk * n + a] = rho * alpha[kk];
        c[kk * n + b] = rho * beta[kk];
    }
    Controls { n, k, c }
}

/// Appends the horizontal path of control `c` from `q` (RK4 grid refined until the flow
/// check passes, inside the joint limits) and moves `q` to its end; false (nothing appended)
/// if it fails a check.
fn push_free<'m>(
    model: &'m Model,
    field: &mut HorizontalField<'_>,
    c: Controls,
    q: &mut Vec<f64>,
    pieces: &mut Pieces<'m>,
    opts: &EeSteerOptions,
) -> Result<bool, PlanError> {
    let reference = match dopri_endpoint(field, &c, q) {
        Ok(end) => end,
        Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => return Ok(false),
        Err(e) => return Err(e),
    };
    let mut steps = opts.steps.max(LOOP_STEPS);
    loop {
        let path = match HorizontalPath::new(model, c.clone(), q, steps) {
            Ok(p) => p,
            Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => {
                return Ok(false);
            }
            Err(e) => return Err(e),
        };
        if !within_limits(model, path.nodes()) {
            return Ok(false);
        }
        let d = dist(&reference, path.end());
        if d <= opts.flow_check_rad {
            let end = path.end().to_vec();
            let norm = path.controls().norm();
            let arc = match ArcLengthPath::new(path, opts.arc_intervals) {
                Ok(a) => a,
                Err(PlanError::Cusp { .. }) => return Ok(false),
                Err(e) => return Err(e),
            };
            pieces.segments.push(arc);
            pieces.flow_check_rad = pieces.flow_check_rad.max(d);
            pieces.control_norm = pieces.control_norm.max(norm);
            *q = end;
            return Ok(true);
        }
        if steps >= opts.max_steps {
            return Ok(false);
        }
        steps *= 2;
    }
}

/// The chain of `pieces` ending at `q`, if its end effector is within `accept_m` of the goal.
fn finish<'m>(
    kin: &mut EeKinematics<'_>,
    x0: Vector3<f64>,
    goal_n: Vector3<f64>,
    q: Vec<f64>,
    pieces: Pieces<'m>,
    opts: &EeSteerOptions,
    notes: &mut Vec<String>,
) -> Result<Option<(EePath<'m>, EeGoalReport)>, PlanError> {
    let dims = kin.task.dims;
    let x_end = kin.position_n(&q)?;
    let ee_error_m = (0..dims)
        .map(|i| (x_end[i] - goal_n[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    if ee_error_m > opts.accept_m {
        notes.push(format!(
            "swimming: chain ends {ee_error_m:.1e} m from the goal"
        ));
        return Ok(None);
    }
    let count = pieces.segments.len();
    let Some(chain) = RestChain::new(pieces.segments) else {
        return Ok(None);
    };
    let report = EeGoalReport {
        start_n: [x0.x, x0.y, x0.z],
        goal_n: [goal_n.x, goal_n.y, goal_n.z],
        ee_error_m,
        goal_q: q,
        path_length_rad: chain.length(),
        flow_check_rad: pieces.flow_check_rad,
        control_norm: pieces.control_norm,
        segments: count,
        attempts: pieces.attempts,
    };
    Ok(Some((EePath::Chain(chain), report)))
}
