//! Detours: reach the goal from another side, through a waypoint next to it.
//!
//! Experimental stage (see docs/EXPERIMENTS.md §5b).

use edm_model::Model;
use nalgebra::{DVector, Vector3};

use super::checks::{dopri_endpoint, within_limits};
use super::driver::{EePath, GuessSet, solve_direct_with};
use super::flow::{Reference, kernel_flow_control, kernel_flow_miss};
use super::options::{EeGoalReport, EeSteerOptions};
use super::task::Task;
use crate::arclength::ArcLengthPath;
use crate::chain::RestChain;
use crate::ee::{EeKinematics, EeTask};
use crate::error::PlanError;
use crate::horizontal::{Controls, HorizontalField, HorizontalPath};
use crate::path::{JointPath, dist};

/// The 26 directions of a 3 × 3 × 3 cube's cells about its centre, normalised.
fn directions() -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(26);
    for i in -1..=1 {
        for j in -1..=1 {
            for k in -1..=1 {
                if (i, j, k) != (0, 0, 0) {
                    out.push(Vector3::new(i as f64, j as f64, k as f64).normalize());
                }
            }
        }
    }
    out
}

/// The horizontal path of `c` from `from` on an RK4 grid fine enough that its endpoint
/// agrees with Dormand–Prince to `flow_check_rad`, inside the joint limits; else `None`.
fn checked_path<'m>(
    model: &'m Model,
    c: &Controls,
    from: &[f64],
    opts: &EeSteerOptions,
) -> Result<Option<(HorizontalPath<'m>, f64)>, PlanError> {
    let mut field = HorizontalField::new(model);
    let Ok(reference) = dopri_endpoint(&mut field, c, from) else {
        return Ok(None);
    };
    let mut steps = opts.steps;
    while steps <= opts.max_steps {
        let path = match HorizontalPath::new(model, c.clone(), from, steps) {
            Ok(p) => p,
            Err(PlanError::IntegrationFailed { .. }) | Err(PlanError::Kernel(_)) => {
                return Ok(None);
            }
            Err(e) => return Err(e),
        };
        let d = dist(path.end(), &reference);
        if d <= opts.flow_check_rad {
            return Ok(within_limits(model, path.nodes()).then_some((path, d)));
        }
        steps *= 2;
    }
    Ok(None)
}

/// A two-piece path: the kernel flow to a waypoint beside the goal, then a single path
/// from there, for each waypoint direction in turn; `None` if none is accepted.
pub(super) fn detour_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<Option<(EePath<'m>, EeGoalReport)>, PlanError> {
    let dims = task.dims;
    let mut t = Task {
        kin: EeKinematics::new(model, task, from)?,
        dims,
    };
    let x0 = t.kin.position_n(from)?;
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let r = (&goal - &x0v).norm();
    let verbose = std::env::var_os("EDM_DEBUG_DETOUR").is_some();
    for radius in [0.5 * r, r] {
        for u in directions() {
            let u = DVector::from_iterator(dims, (0..dims).map(|i| u[i]));
            let waypoint = &goal + u * radius;
            let reference = Reference {
                x0: x0v.clone(),
                goal: waypoint,
                circle: None,
            };
            let c = match kernel_flow_control(&mut t, from, &reference, opts.basis) {
                Ok(Some(c)) => c,
                Ok(None) | Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => {
                    continue;
                }
                Err(e) => return Err(e),
            };
            let Some((leg1, check1)) = checked_path(model, &c, from, opts)? else {
                continue;
            };
            let q1 = leg1.end().to_vec();
            let leg_task = EeTask {
                pose: t.kin.spacecraft_pose(&q1)?,
                ..task
            };
            let second =
                solve_direct_with(model, &q1, leg_task, goal_n, opts, GuessSet::KernelFlowOnly);
            let (leg2, report2) = match second {
                Ok(v) => v,
                Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
                    if verbose {
                        eprintln!(
                            "detour r {radius:.3} dir {:?}: leg 2 best {best_error_m:.1e}",
                            reference.goal.as_slice()
                        );
                    }
                    continue;
                }
                Err(PlanError::AlreadyAtGoal { .. }) => continue,
                Err(e) => return Err(e),
            };
            let leg1 = match ArcLengthPath::new(leg1, opts.arc_intervals) {
                Ok(a) => a,
                Err(PlanError::Cusp { .. }) => continue,
                Err(e) => return Err(e),
            };
            let Some(chain) = RestChain::new(vec![leg1, leg2]) else {
                continue;
            };
            if verbose {
                eprintln!("detour r {radius:.3}: solved");
            }
            let report = EeGoalReport {
                start_n: [x0.x, x0.y, x0.z],
                goal_n: [goal_n.x, goal_n.y, goal_n.z],
                ee_error_m: report2.ee_error_m,
                goal_q: report2.goal_q.clone(),
                path_length_rad: chain.length(),
                flow_check_rad: report2.flow_check_rad.max(check1),
                control_norm: report2.control_norm.max(c.norm()),
                segments: 2,
                attempts: report2.attempts,
            };
            return Ok(Some((EePath::Chain(chain), report)));
        }
    }
    Ok(None)
}

/// A tiny deterministic generator (xorshift64*): reproducible exploration without a
/// dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A node of the exploration tree: its configuration, parent and the path from the parent.
struct TreeNode<'m> {
    q: Vec<f64>,
    /// Where the kernel flow from here to the goal stops (m from the goal).
    miss: f64,
    parent: Option<usize>,
    edge: Option<ArcLengthPath<HorizontalPath<'m>>>,
}

/// Random exploration: a tree of horizontal paths of constant control from the start; from
/// each new node the kernel flow to the goal is tried. `None` if none reaches it.
pub(super) fn explore_path<'m>(
    model: &'m Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
    nodes_max: usize,
    travel: f64,
) -> Result<Option<(EePath<'m>, EeGoalReport)>, PlanError> {
    let n = model.dof();
    let dims = task.dims;
    let mut kin = EeKinematics::new(model, task, from)?;
    let x0 = kin.position_n(from)?;
    let verbose = std::env::var_os("EDM_DEBUG_DETOUR").is_some();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let goal_v = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let mut pose_kin = EeKinematics::new(model, task, from)?;
    let mut miss_of = |q: &[f64]| -> Result<f64, PlanError> {
        let mut t = Task {
            kin: EeKinematics::new(
                model,
                EeTask {
                    pose: pose_kin.spacecraft_pose(q)?,
                    ..task
                },
                q,
            )?,
            dims,
        };
        let x = t.position(q)?;
        match kernel_flow_miss(
            &mut t,
            q,
            &Reference {
                x0: x,
                goal: goal_v.clone(),
                circle: None,
            },
        ) {
            Ok(m) => Ok(m),
            Err(PlanError::Kernel(_)) | Err(PlanError::IntegrationFailed { .. }) => {
                Ok(f64::INFINITY)
            }
            Err(e) => Err(e),
        }
    };
    let greedy = std::env::var_os("EDM_EXPLORE_GREEDY").is_some();
    let root_miss = miss_of(from)?;
    let mut tree: Vec<TreeNode<'m>> = vec![TreeNode {
        miss: root_miss,
        q: from.to_vec(),
        parent: None,
        edge: None,
    }];
    let mut tries = 0;
    while tree.len() < nodes_max && tries < 4 * nodes_max {
        tries += 1;
        let pick = if greedy && rng.uniform() < 0.7 {
            (0..tree.len())
                .min_by(|&a, &b| tree[a].miss.total_cmp(&tree[b].miss))
                .unwrap_or(0)
        } else {
            (rng.uniform() * tree.len() as f64) as usize
        };
        let q = tree[pick.min(tree.len() - 1)].q.clone();
        let mut w: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
        w.iter_mut().for_each(|v| *v *= travel / norm);
        let c = Controls::constant(&w, 1);
        let Some((edge, _)) = checked_path(model, &c, &q, opts)? else {
            continue;
        };
        let q1 = edge.end().to_vec();
        let edge = match ArcLengthPath::new(edge, opts.arc_intervals) {
            Ok(a) => a,
            Err(PlanError::Cusp { .. }) => continue,
            Err(e) => return Err(e),
        };
        let miss = if greedy { miss_of(&q1)? } else { f64::INFINITY };
        if verbose && greedy {
            eprintln!("node {} from {pick}: miss {miss:.4} m", tree.len());
        }
        tree.push(TreeNode {
            miss,
            q: q1.clone(),
            parent: Some(pick),
            edge: Some(edge),
        });
        let leg_task = EeTask {
            pose: kin.spacecraft_pose(&q1)?,
            ..task
        };
        let (last, report) =
            match solve_direct_with(model, &q1, leg_task, goal_n, opts, GuessSet::KernelFlowOnly) {
                Ok(v) => v,
                Err(PlanError::ZeroDisturbanceNotFound { .. })
                | Err(PlanError::AlreadyAtGoal { .. }) => {
                    continue;
                }
                Err(e) => return Err(e),
            };
        // The edges from the root to this node, in order, then the last leg.
        let mut chain_nodes = Vec::new();
        let mut at = tree.len() - 1;
        while let Some(parent) = tree[at].parent {
            chain_nodes.push(at);
            at = parent;
        }
        let mut segments = Vec::with_capacity(chain_nodes.len() + 1);
        for &i in chain_nodes.iter().rev() {
            if let Some(e) = tree[i].edge.take() {
                segments.push(e);
            }
        }
        segments.push(last);
        if verbose {
            eprintln!(
                "explore: solved after {} nodes, {} segments",
                tree.len(),
                segments.len()
            );
        }
        let count = segments.len();
        let Some(chain) = RestChain::new(segments) else {
            continue;
        };
        let _ = dims;
        let report = EeGoalReport {
            start_n: [x0.x, x0.y, x0.z],
            goal_n: [goal_n.x, goal_n.y, goal_n.z],
            path_length_rad: chain.length(),
            segments: count,
            ..report
        };
        return Ok(Some((EePath::Chain(chain), report)));
    }
    if verbose {
        eprintln!("explore: not found in {} nodes", tree.len());
    }
    Ok(None)
}

/// Diagnostic (held only): goal configurations by IK from random seeds, σ(A N) there, and
/// where the backward kernel flow from each lands on the start's fiber.
pub(super) fn diagnose(
    model: &Model,
    from: &[f64],
    task: EeTask,
    goal_n: Vector3<f64>,
    opts: &EeSteerOptions,
) -> Result<(), PlanError> {
    let n = model.dof();
    let dims = task.dims;
    let mut kin0 = EeKinematics::new(model, task, from)?;
    let x0 = kin0.position_n(from)?;
    let x0v = DVector::from_iterator(dims, (0..dims).map(|i| x0[i]));
    let goal = DVector::from_iterator(dims, (0..dims).map(|i| goal_n[i]));
    let mut rng = Rng(12345);
    let mut found = 0;
    for _ in 0..400 {
        let seed: Vec<f64> = (0..n).map(|j| from[j] + 0.9 * rng.normal()).collect();
        let Ok(qg) =
            crate::ee::solve_position_ik(model, task.frame, task.pose, dims, &goal_n, &seed)
        else {
            continue;
        };
        if !within_limits(model, std::slice::from_ref(&qg)) {
            continue;
        }
        found += 1;
        let mut t = Task {
            kin: EeKinematics::new(model, task, &qg)?,
            dims,
        };
        let (a, nb) = t.kin.task_and_null(&qg)?;
        let sv = (&a * &nb).singular_values();
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        let reference = Reference {
            x0: goal.clone(),
            goal: x0v.clone(),
            circle: None,
        };
        let landing = match kernel_flow_control(&mut t, &qg, &reference, 12) {
            Ok(Some(c)) => match checked_path(model, &c, &qg, opts)? {
                Some((p, _)) => {
                    let q1 = p.end();
                    let d: f64 = (0..6)
                        .map(|j| (q1[j] - from[j]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let vf = [-0.038, -0.008, -0.049, 0.008, -0.056, 0.020];
                    let nv: f64 = vf.iter().map(|v: &f64| v * v).sum::<f64>().sqrt();
                    let along: f64 = (0..6).map(|j| (q1[j] - from[j]) * vf[j] / nv).sum();
                    let perp = (d * d - along * along).max(0.0).sqrt();
                    format!(
                        "lands {d:.3} rad (joints 1-6) from the start, along {along:.3} perp {perp:.3}, q7 {:.2}",
                        q1[6]
                    )
                }
                None => "flow leaves limits".into(),
            },
            _ => "backward flow stalls".into(),
        };
        eprintln!(
            "goal q {:.2?} σmin(A N) {smin:.3}: {landing}",
            qg.iter()
                .map(|v| (v * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
    eprintln!("{found} goal configurations within limits");
    Ok(())
}

/// Diagnostic: the holonomy of end-effector loops at `from` — for circles of each plane and
/// radius, followed by the kernel flow, where the configuration ends up.
pub(super) fn swim_diag(
    model: &Model,
    from: &[f64],
    task: EeTask,
    opts: &EeSteerOptions,
) -> Result<(), PlanError> {
    let dims = task.dims;
    let mut t = Task {
        kin: EeKinematics::new(model, task, from)?,
        dims,
    };
    let x0 = t.position(from)?;
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        for r in [0.05, -0.05, 0.1, -0.1, 0.2] {
            let reference = Reference {
                x0: x0.clone(),
                goal: x0.clone(),
                circle: Some((i, j, r)),
            };
            let c = match kernel_flow_control(&mut t, from, &reference, 16) {
                Ok(Some(c)) => c,
                _ => {
                    eprintln!("plane ({i},{j}) r {r}: flow fails");
                    continue;
                }
            };
            let Some((p, _)) = checked_path(model, &c, from, opts)? else {
                eprintln!("plane ({i},{j}) r {r}: path fails or leaves limits");
                continue;
            };
            let q1 = p.end();
            let travel: f64 = p.nodes().windows(2).map(|w| dist(&w[0], &w[1])).sum();
            let d6: f64 = (0..6)
                .map(|k| (q1[k] - from[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let ex = (t.position(q1)? - &x0).norm();
            eprintln!(
                "plane ({i},{j}) r {r}: travel {travel:.3} rad, config moved {d6:.4} rad (joints 1-6), dq {:.3?}, ee back within {ex:.2e} m",
                (0..7).map(|k| q1[k] - from[k]).collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}
