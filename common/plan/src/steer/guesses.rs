//! The initial controls tried in turn.

use edm_model::Model;
use nalgebra::{DMatrix, DVector, Vector3};

use super::options::{EeSteerOptions, InitialGuess};
use super::task::Task;
use crate::ee::{min_norm_solve, solve_position_ik};
use crate::error::PlanError;
use crate::horizontal::{Controls, HorizontalField};
use crate::locus::{LocusOptions, straight_net_rotation, trace_locus};
use crate::path::dist;

/// The initial controls in the order they are tried: towards the goal locus, the zero
/// control by arc and by line continuation, the other initial controls, and last a richer
/// control by arc continuation.
pub(super) fn ordered_guesses(
    model: &Model,
    task: &mut Task<'_>,
    field: &mut HorizontalField<'_>,
    q0: &[f64],
    goal_n: &Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<Vec<(InitialGuess, Controls)>, PlanError> {
    let n = model.dof();
    let zero = Controls {
        n,
        k: opts.basis,
        c: vec![0.0; n * opts.basis],
    };
    let mut guesses = initial_controls(model, task, field, q0, goal_n, opts)?;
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
    Ok(guesses)
}

/// The constant initial controls (towards the locus, kernel and task directions, towards IK
/// solutions), in the order they are tried.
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
