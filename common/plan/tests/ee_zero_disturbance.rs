#![allow(clippy::unwrap_used)]
//! The end-effector zero-disturbance planner on the Table 2 arm, checked independently of
//! the planner: every returned trajectory is re-integrated from its samples with the kernel
//! (a chord rule on the positions alone, and Simpson on |Z2 q̇| with the returned rates), and
//! the end-effector position is recomputed by forward kinematics — for a free-floating
//! spacecraft at the pose reached by integrating `Z1 q̇` (not the planner's centre-of-mass
//! formula).

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_plan::ee::{BaseMode, EeTask, planar_task_determinant};
use edm_plan::error::PlanError;
use edm_plan::zero::{EeSteerOptions, ee_goal_path, ee_goal_path_with};
use edm_plan::{Profile, SpacecraftPose, Timing, Trajectory, time_parameterize};
use edm_testkit::shipped_model;
use nalgebra::Vector3;

fn timing() -> Timing {
    Timing {
        duration_s: 2.0,
        profile: Profile::HalfSine,
        sample_period_s: 1e-3,
    }
}

/// Σ over pairs of sample intervals of |∫ Z2(q) dq| along the parabola through the three
/// samples (3-point Gauss–Legendre): positions only, no rates, fourth order — a chord
/// midpoint rule's O(|Δq|³) error would swamp 1e-6 rad on the longest, fastest paths.
fn chord_disturbance(m: &Model, traj: &Trajectory) -> f64 {
    let mut ws = Workspace::new(m);
    let n = m.dof();
    let gauss = [
        (-(0.6f64).sqrt(), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        ((0.6f64).sqrt(), 5.0 / 9.0),
    ];
    let mut total = 0.0;
    let mut k = 0;
    while k + 2 < traj.len() {
        let (a, b, c) = (&traj.q[k], &traj.q[k + 1], &traj.q[k + 2]);
        // q(u) = b + u (c − a)/2 + u² (a − 2b + c)/2, u ∈ [−1, 1].
        let mut integral = Vector3::<f64>::zeros();
        for (u, w) in gauss {
            let q: Vec<f64> = (0..n)
                .map(|i| b[i] + 0.5 * u * (c[i] - a[i]) + 0.5 * u * u * (a[i] - 2.0 * b[i] + c[i]))
                .collect();
            let dq: Vec<f64> = (0..n)
                .map(|i| 0.5 * (c[i] - a[i]) + u * (a[i] - 2.0 * b[i] + c[i]))
                .collect();
            disturbance_matrix(m, &mut ws, &q).unwrap();
            let z2 = ws.z2();
            for r in 0..3 {
                integral[r] += w * (0..n).map(|j| z2[(r, j)] * dq[j]).sum::<f64>();
            }
        }
        total += integral.norm();
        k += 2;
    }
    total
}

/// Composite Simpson over evenly spaced samples.
fn simpson(t: &[f64], f: &[f64]) -> f64 {
    let n = t.len();
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    let mut s = 0.0;
    for p in 0..(n - 1) / 2 {
        let i = 2 * p;
        s += h / 3.0 * (f[i] + 4.0 * f[i + 1] + f[i + 2]);
    }
    if (n - 1) % 2 == 1 {
        s += 0.5 * h * (f[n - 2] + f[n - 1]);
    }
    s
}

/// (Simpson ∫|Z2 q̇| dt, spacecraft shift ∫Z1 q̇ dt in body axes).
fn rate_integrals(m: &Model, traj: &Trajectory) -> (f64, Vector3<f64>) {
    let mut ws = Workspace::new(m);
    let n = m.dof();
    let z = vec![0.0; n];
    let mut omega = Vec::with_capacity(traj.len());
    let mut v = [Vec::new(), Vec::new(), Vec::new()];
    for k in 0..traj.len() {
        evaluate(
            m,
            &mut ws,
            JointState {
                q: &traj.q[k],
                qd: &traj.qd[k],
                qdd: &z,
            },
        )
        .unwrap();
        omega.push(ws.omega_b().norm());
        let z1 = ws.z1();
        for (c, vc) in v.iter_mut().enumerate() {
            vc.push((0..n).map(|j| z1[(c, j)] * traj.qd[k][j]).sum::<f64>());
        }
    }
    let shift = Vector3::new(
        simpson(&traj.t, &v[0]),
        simpson(&traj.t, &v[1]),
        simpson(&traj.t, &v[2]),
    );
    (simpson(&traj.t, &omega), shift)
}

fn ee_n(m: &Model, q: &[f64], pose: &SpacecraftPose) -> Vector3<f64> {
    let mut ws = Workspace::new(m);
    disturbance_matrix(m, &mut ws, q).unwrap();
    pose.to_inertial(&frame_placement_b(m, &ws, m.end_effector()).unwrap().pos)
}

/// det [J_xy; Z2_z]: zero on the surface where the old straight-line method (end-effector
/// velocity prescribed inside Ker(Z2)) is singular.
fn task_det(m: &Model, q: &[f64]) -> f64 {
    planar_task_determinant(m, &mut Workspace::new(m), q).unwrap()
}

struct Outcome {
    ok: bool,
    crossed: bool,
    segments: usize,
}

/// Plans, checks independently, and returns what happened. A failure must be the typed
/// "not found" error, never a path.
fn plan_and_check(m: &Model, q0: [f64; 3], goal: Vector3<f64>, mode: BaseMode) -> Outcome {
    let pose = SpacecraftPose::default();
    let task = EeTask {
        frame: m.end_effector(),
        pose,
        dims: 2,
        mode,
    };
    let names: Vec<String> = m.joint_names().map(str::to_owned).collect();
    let (mut path, report) = match ee_goal_path(m, &q0, task, goal) {
        Ok(v) => v,
        Err(PlanError::ZeroDisturbanceNotFound { .. }) => {
            return Outcome {
                ok: false,
                crossed: false,
                segments: 0,
            };
        }
        Err(e) => panic!("{q0:?} → {goal:?} {mode:?}: unexpected error {e}"),
    };
    let traj = time_parameterize(&mut path, timing(), names).unwrap();
    let chord = chord_disturbance(m, &traj);
    let (rate, shift) = rate_integrals(m, &traj);
    let end = traj.q.last().unwrap();
    let pose_end = match mode {
        BaseMode::Held => pose,
        BaseMode::FreeFloating => SpacecraftPose {
            position_n: pose.position_n + pose.attitude * shift,
            attitude: pose.attitude,
        },
    };
    let err = (ee_n(m, end, &pose_end) - goal).xy().norm();
    let start_gap: f64 = (0..3).map(|j| (traj.q[0][j] - q0[j]).abs()).sum();
    let rest = traj.qd[0]
        .iter()
        .chain(traj.qd.last().unwrap())
        .map(|v| v.abs())
        .sum::<f64>();
    println!(
        "{q0:?} → ({:.3}, {:.3}) {mode:?}: {} segment(s), {:.2} rad of joint travel; chord \
         ∫|Z2 dq| {chord:.1e} rad, Simpson ∫|Z2 q̇|dt {rate:.1e} rad, EE error {err:.1e} m",
        goal.x, goal.y, report.segments, report.path_length_rad
    );
    assert!(chord <= 1e-6, "{chord}");
    assert!(rate <= 1e-6, "{rate}");
    assert!(err <= 1e-6, "{err}");
    assert!(start_gap < 1e-12 && rest < 1e-9, "{start_gap} {rest}");
    Outcome {
        ok: true,
        crossed: task_det(m, &q0).signum() != task_det(m, end).signum(),
        segments: report.segments,
    }
}

/// A grid of start configurations (one with the arm stretched: a kinematic singularity at
/// the start) and end-effector moves of up to 0.75 m in eight directions, held and free
/// floating. Every problem must be solved; many end across the singular surface of the old
/// straight-line method.
#[test]
fn every_problem_of_the_grid_is_solved_with_zero_disturbance() {
    let m = shipped_model("table2_three_link");
    let starts = [
        [0.3, 1.0, 0.8],
        [0.2, -1.1, -0.7],
        [1.0, -0.5, 1.5],
        [-0.5, 1.2, 0.9],
        [0.6, -1.6, 2.0],
        [0.05, 0.05, 0.05],
    ];
    let moves: Vec<[f64; 2]> = (0..8)
        .map(|k| {
            let a = k as f64 * std::f64::consts::FRAC_PI_4 + 0.3;
            let r = if k % 2 == 0 { 0.45 } else { 0.75 };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let results: Vec<(BaseMode, Vec<Outcome>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = [BaseMode::Held, BaseMode::FreeFloating]
            .into_iter()
            .map(|mode| {
                let (m, moves) = (&m, &moves);
                scope.spawn(move || {
                    let mut out = Vec::new();
                    for q0 in starts {
                        let x0 = ee_n(m, &q0, &SpacecraftPose::default());
                        for d in moves {
                            let goal = x0 + Vector3::new(d[0], d[1], 0.0);
                            // Within reach (3 m from the shoulder at (0.5, 0)), outside the
                            // spacecraft cube (|x|, |y| ≤ 0.5 m).
                            let r = (goal.x - 0.5).hypot(goal.y);
                            if r > 2.9 || (goal.x.abs() < 0.6 && goal.y.abs() < 0.6) {
                                continue;
                            }
                            out.push(plan_and_check(m, q0, goal, mode));
                        }
                    }
                    (mode, out)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (mode, out) in &results {
        let solved = out.iter().filter(|o| o.ok).count();
        let crossed = out.iter().filter(|o| o.crossed).count();
        let chained = out.iter().filter(|o| o.segments > 1).count();
        println!(
            "{mode:?}: {solved}/{} solved; {crossed} end across the det[J; Z2] = 0 surface; \
             {chained} needed a chain",
            out.len()
        );
        assert!(out.len() >= 36, "{}", out.len());
        assert_eq!(solved, out.len(), "{mode:?}");
        assert!(
            crossed >= 3,
            "{mode:?}: the grid should contain hard problems"
        );
    }
}

/// A large swing about the shoulder (≈130°, free floating) needs a chain of horizontal
/// paths with a stop between them; the chain still has zero disturbance and reaches the goal.
#[test]
fn a_large_swing_is_solved_by_a_chain() {
    let m = shipped_model("table2_three_link");
    let a = 50f64.to_radians();
    let goal = Vector3::new(0.5 + a.cos(), a.sin(), 0.0);
    let o = plan_and_check(&m, [-1.2, 0.4, -1.3], goal, BaseMode::FreeFloating);
    assert!(o.ok && o.segments >= 2);
}

#[test]
fn impossible_requests_are_typed_errors() {
    let m = shipped_model("table2_three_link");
    let pose = SpacecraftPose::default();
    let q0 = [0.3, 1.0, 0.8];
    let held = EeTask {
        frame: m.end_effector(),
        pose,
        dims: 2,
        mode: BaseMode::Held,
    };
    match ee_goal_path(&m, &q0, held, Vector3::new(4.0, 0.0, 0.0)) {
        Err(PlanError::OutOfReach { reach_m, .. }) => assert!((reach_m - 3.0).abs() < 1e-12),
        other => panic!("{:?}", other.map(|r| r.1)),
    }
    let here = ee_n(&m, &q0, &pose);
    assert!(matches!(
        ee_goal_path(&m, &q0, held, here),
        Err(PlanError::AlreadyAtGoal { .. })
    ));
    // A budget too small to converge: the planner says so instead of returning a path.
    let tiny = EeSteerOptions {
        max_iterations: 1,
        max_segments: 1,
        rich_basis: 0,
        ..EeSteerOptions::default()
    };
    let goal = here + Vector3::new(-0.6, -0.5, 0.0);
    match ee_goal_path_with(&m, &q0, held, goal, &tiny) {
        Err(PlanError::ZeroDisturbanceNotFound { best_error_m, .. }) => {
            assert!(best_error_m > 1e-9)
        }
        other => panic!("{:?}", other.map(|r| r.1)),
    }
}

/// The 7-DOF arm of the survey (`ee_survey7`) and its first regular start.
fn arm7() -> edm_model::Model {
    edm_model::builtin::resolve("arm7_large_spacecraft")
        .unwrap()
        .model
}
const ARM7_START: [f64; 7] = [0.0, 0.6, 0.0, -1.0, 0.0, 0.9, 0.0];

/// A 3-D end-effector task of `m`'s end effector, spacecraft at the default pose.
fn task_3d(m: &edm_model::Model, mode: BaseMode) -> EeTask {
    EeTask {
        frame: m.end_effector(),
        pose: SpacecraftPose::default(),
        dims: 3,
        mode,
    }
}

/// The 7-DOF arm (Ker(Z2) of dimension 4, a 3-D goal): the kernel flow along the straight
/// end-effector line is the first initial control and Newton only polishes it. Checked
/// independently of the planner: the end point by forward kinematics (free floating: the
/// spacecraft moved by ∫Z1 q̇ dt), the disturbance by a position-only rule and from the
/// returned rates.
#[test]
fn the_kernel_flow_solves_a_7_dof_goal_held_and_free_floating() {
    use edm_plan::steer::{AttemptOutcome, InitialGuess};
    let m = arm7();
    let q0 = ARM7_START;
    let pose = SpacecraftPose::default();
    let names: Vec<String> = m.joint_names().map(str::to_owned).collect();
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        let task = task_3d(&m, mode);
        let goal = ee_n(&m, &q0, &pose) + Vector3::new(0.0, 0.0, 0.15);
        let (mut path, report) = ee_goal_path(&m, &q0, task, goal).unwrap();
        assert_eq!(report.segments, 1);
        let first = &report.attempts[0];
        assert_eq!(
            first.guess,
            InitialGuess::KernelFlow,
            "{:?}",
            report.attempts
        );
        assert_eq!(first.outcome, AttemptOutcome::Accepted);
        assert!(first.iterations <= 3, "{first:?}");
        let traj = time_parameterize(&mut path, timing(), names.clone()).unwrap();
        let chord = chord_disturbance(&m, &traj);
        let (rate, shift) = rate_integrals(&m, &traj);
        let pose_end = match mode {
            BaseMode::Held => pose,
            BaseMode::FreeFloating => SpacecraftPose {
                position_n: pose.position_n + pose.attitude * shift,
                attitude: pose.attitude,
            },
        };
        let err = (ee_n(&m, traj.q.last().unwrap(), &pose_end) - goal).norm();
        println!("{mode:?}: chord {chord:.1e} rad, rates {rate:.1e} rad, EE error {err:.1e} m");
        assert!(chord <= 1e-6, "{chord}");
        assert!(rate <= 1e-12, "{rate}");
        // Free floating, the end point depends on the quadrature of ∫Z1 q̇ dt (1 ms samples).
        assert!(err <= 1e-6, "{err}");
    }
}

/// A 7-DOF goal the straight zero-disturbance motion cannot reach (held start 0 of the
/// survey, 0.3 m along +y): the refusal says where that motion stops and which direction it
/// lost. Checked independently of the planner at the reported configuration: `Ker(Z2)` from
/// an eigen decomposition of the kernel's `Z2ᵀ Z2`, the end-effector Jacobian by central
/// differences of forward kinematics.
#[test]
fn a_refused_7_dof_goal_names_where_and_why_the_straight_motion_stops() {
    let m = arm7();
    let q0 = ARM7_START;
    let pose = SpacecraftPose::default();
    let task = task_3d(&m, BaseMode::Held);
    let goal = ee_n(&m, &q0, &pose) + Vector3::new(0.0, 0.3, 0.0);
    // Only the kernel flow and one short Newton attempt: the refusal is what is tested.
    let quick = EeSteerOptions {
        max_iterations: 2,
        max_segments: 1,
        rich_basis: 0,
        ik_seeds: 0,
        locus_candidates: 0,
        continuation_stages: 1,
        ..EeSteerOptions::default()
    };
    let err = match ee_goal_path_with(&m, &q0, task, goal, &quick) {
        Err(e) => e,
        Ok((_, report)) => panic!("solved: {report:?}"),
    };
    let text = err.to_string();
    let PlanError::ZeroDisturbanceNotFound {
        stall: Some(stall), ..
    } = err
    else {
        panic!("no stall reported: {err:?}");
    };
    assert!(text.contains("stops") && text.contains("short"), "{text}");
    // Where: the reported distance is the end effector's, by forward kinematics.
    let x = ee_n(&m, &stall.q, &pose);
    assert!(((x - goal).norm() - stall.distance_m).abs() < 1e-9);
    assert!(stall.distance_m > 1e-3, "{stall:?}");
    // Why: A N at that configuration, from an independent null basis and Jacobian.
    let n = m.dof();
    let mut ws = Workspace::new(&m);
    disturbance_matrix(&m, &mut ws, &stall.q).unwrap();
    let z2 = nalgebra::DMatrix::from_fn(3, n, |r, c| ws.z2()[(r, c)]);
    // Ker(Z2): the eigenvectors of Zᵀ Z (7 × 7, symmetric) with the n − 3 smallest
    // eigenvalues (Z2 has full row rank here).
    let eig = (z2.transpose() * &z2).symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    assert!(eig.eigenvalues[order[n - 3]] > 1e6 * eig.eigenvalues[order[n - 4]].abs());
    let kernel = nalgebra::DMatrix::from_fn(n, n - 3, |r, c| eig.eigenvectors[(r, order[c])]);
    assert!((&z2 * &kernel).norm() < 1e-12 * z2.norm());
    let h = 1e-6;
    let a = nalgebra::DMatrix::from_fn(3, n, |r, c| {
        let mut up = stall.q.clone();
        let mut down = stall.q.clone();
        up[c] += h;
        down[c] -= h;
        (ee_n(&m, &up, &pose)[r] - ee_n(&m, &down, &pose)[r]) / (2.0 * h)
    });
    let an = &a * &kernel;
    let sv = an.clone().svd(false, false).singular_values;
    let mut sorted: Vec<f64> = sv.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let u = nalgebra::DVector::from_column_slice(&stall.lost_direction_n);
    assert!((u.norm() - 1.0).abs() < 1e-12);
    assert!(
        (sorted[0] - stall.sigma_min_m_per_rad).abs() < 1e-6,
        "{sorted:?} vs {stall:?}"
    );
    // The lost direction: motions inside Ker(Z2) barely move the end effector along it,
    // while they move it along the others at least ten times as much.
    assert!((an.transpose() * &u).norm() <= 1.01 * sorted[0] + 1e-6);
    assert!(sorted[1] > 10.0 * sorted[0], "{sorted:?}");
}
