#![allow(clippy::unwrap_used)]
//! The planner's acceptance checks, each measured independently of the planner's own sums:
//! disturbances are re-integrated from the returned samples with the kernel (a chord rule
//! that uses only the positions, and Simpson on |Z2 q̇| with the returned rates), end-effector
//! positions are recomputed from the final configuration.

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_plan::ee::{BaseMode, EeTask};
use edm_plan::hotspot::{HotSpotChoice, HotSpotOptions, hot_spot_path};
use edm_plan::path::StraightPath;
use edm_plan::relocate::relocate_path;
use edm_plan::zero::ee_goal_path;
use edm_plan::{Profile, SpacecraftPose, Timing, Trajectory, compute_metrics, time_parameterize};
use edm_testkit::shipped_model;
use nalgebra::Vector3;

fn names(m: &Model) -> Vec<String> {
    m.joint_names().map(str::to_owned).collect()
}

/// Σ |Z2(q̄) Δq| over consecutive samples (q̄ the chord midpoint): positions only.
fn chord_disturbance(m: &Model, traj: &Trajectory) -> f64 {
    let mut ws = Workspace::new(m);
    let n = m.dof();
    let mut total = 0.0;
    for k in 0..traj.len() - 1 {
        let (a, b) = (&traj.q[k], &traj.q[k + 1]);
        let mid: Vec<f64> = (0..n).map(|i| 0.5 * (a[i] + b[i])).collect();
        disturbance_matrix(m, &mut ws, &mid).unwrap();
        let z2 = ws.z2();
        let mut w = 0.0;
        for r in 0..3 {
            let v: f64 = (0..n).map(|j| z2[(r, j)] * (b[j] - a[j])).sum();
            w += v * v;
        }
        total += w.sqrt();
    }
    total
}

/// Simpson on |Z2(q) q̇| with the returned rates.
fn rate_disturbance(m: &Model, traj: &Trajectory) -> f64 {
    let mut ws = Workspace::new(m);
    let f: Vec<f64> = (0..traj.len())
        .map(|k| {
            let z = vec![0.0; m.dof()];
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
            ws.omega_b().norm()
        })
        .collect();
    edm_plan::metrics::simpson(&traj.t, &f)
}

fn ee_n(m: &Model, q: &[f64], pose: &SpacecraftPose) -> Vector3<f64> {
    let mut ws = Workspace::new(m);
    disturbance_matrix(m, &mut ws, q).unwrap();
    pose.to_inertial(&frame_placement_b(m, &ws, m.end_effector()).unwrap().pos)
}

fn timing(t: f64, profile: Profile) -> Timing {
    Timing {
        duration_s: t,
        profile,
        sample_period_s: 1e-3,
    }
}

#[test]
fn zero_disturbance_ee_paths_on_table2_stay_in_ker_z2_and_reach_the_goal() {
    let m = shipped_model("table2_three_link");
    let pose = SpacecraftPose::default();
    let cases = [
        // (Goals whose straight end-effector line meets a singularity of A·N — the task
        // Jacobian restricted to Ker(Z2) — are refused by the planner: see the report.)
        ([0.3, 1.0, 0.8], [0.5, -0.3]),
        ([-0.5, 1.2, 0.9], [-0.3, -0.3]),
        ([0.2, -1.1, -0.7], [-0.4, 0.5]),
        ([0.0, 0.8, 1.0], [0.5, -0.3]),
    ];
    for (q0, delta) in cases {
        let x0 = ee_n(&m, &q0, &pose);
        let goal = x0 + Vector3::new(delta[0], delta[1], 0.0);
        for mode in [BaseMode::Held, BaseMode::FreeFloating] {
            let task = EeTask {
                frame: m.end_effector(),
                pose,
                dims: 2,
                mode,
            };
            let (mut path, report) = ee_goal_path(&m, &q0, task, goal).unwrap();
            let traj =
                time_parameterize(&mut path, timing(2.0, Profile::HalfSine), names(&m)).unwrap();
            let chord = chord_disturbance(&m, &traj);
            let rate = rate_disturbance(&m, &traj);
            let end = traj.q.last().unwrap();
            // The spacecraft pose at the end: held, or (free floating) translated by the
            // integral of Z1 q̇ — not the planner's centre-of-mass formula.
            let pose_end = match mode {
                BaseMode::Held => pose,
                BaseMode::FreeFloating => {
                    let mut ws = Workspace::new(&m);
                    let z = vec![0.0; 3];
                    let v: Vec<Vector3<f64>> =
                        (0..traj.len())
                            .map(|k| {
                                evaluate(
                                    &m,
                                    &mut ws,
                                    JointState {
                                        q: &traj.q[k],
                                        qd: &traj.qd[k],
                                        qdd: &z,
                                    },
                                )
                                .unwrap();
                                let z1 = ws.z1();
                                Vector3::from_iterator((0..3).map(|r| {
                                    (0..3).map(|j| z1[(r, j)] * traj.qd[k][j]).sum::<f64>()
                                }))
                            })
                            .collect();
                    let mut shift = Vector3::zeros();
                    for c in 0..3 {
                        let f: Vec<f64> = v.iter().map(|x| x[c]).collect();
                        shift[c] = edm_plan::metrics::simpson(&traj.t, &f);
                    }
                    SpacecraftPose {
                        position_n: pose.position_n + pose.attitude * shift,
                        attitude: pose.attitude,
                    }
                }
            };
            let err = (ee_n(&m, end, &pose_end) - goal).xy().norm();
            println!(
                "q0 {q0:?} {mode:?}: chord ∫|Z2 dq| = {chord:.2e} rad, Simpson ∫|Z2 q̇|dt = {rate:.2e} rad, \
                 EE error {err:.2e} m (planner {:.1e}), RK4 vs DOPRI {:.1e} rad",
                report.ee_error_m, report.flow_check_rad
            );
            assert!(chord <= 1e-6, "{chord}");
            assert!(rate <= 1e-6, "{rate}");
            let tol = if mode == BaseMode::Held { 1e-6 } else { 1e-5 };
            assert!(err <= tol, "{err}");
            assert!(report.ee_error_m <= 1e-6);
            // and it is not a trivial path: an arbitrary (straight) one disturbs a lot
            let metrics = compute_metrics(&m, &traj, Some(err)).unwrap();
            assert!(metrics.path_length_rad > 0.2);
        }
    }
}

#[test]
fn relocation_puts_the_goal_on_the_start_line_table1() {
    let m = shipped_model("table1_two_link");
    let pose = SpacecraftPose::default();
    let from = [0.4, 1.2];
    let to = [1.1, 0.5];
    let goal = ee_n(&m, &to, &pose);
    let (mut path, report, pose1) =
        relocate_path(&m, &from, goal, pose, m.end_effector(), Some(&to)).unwrap();
    println!(
        "relocation: θ = {:.6} rad, residual {:.2e} rad, arc {:.4} rad, F' = {:?}, {} candidates",
        report.theta_rad,
        report.residual_rad,
        report.line_arc_rad,
        report.goal_q,
        report.candidates.len()
    );
    assert!(report.residual_rad <= 1e-6);
    // Independent check: F' is on the zero-disturbance line through I — fixed-step RK4 on
    // the kernel's null vector (sign kept continuous), closest approach to F'.
    let mut ws = Workspace::new(&m);
    let z = [0.0; 2];
    let mut null = |q: [f64; 2], r: [f64; 2]| {
        evaluate(
            &m,
            &mut ws,
            JointState {
                q: &q,
                qd: &z,
                qdd: &z,
            },
        )
        .unwrap();
        let nb = ws.null_basis();
        let d = [nb[(0, 0)], nb[(1, 0)]];
        if d[0] * r[0] + d[1] * r[1] < 0.0 {
            [-d[0], -d[1]]
        } else {
            d
        }
    };
    let f = [report.goal_q[0], report.goal_q[1]];
    let h = 1e-3;
    let steps = (report.line_arc_rad.abs() / h).ceil() as usize + 200;
    let mut closest = f64::INFINITY;
    let seg = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let u = (((f[0] - a[0]) * dx + (f[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (f[0] - a[0] - u * dx).hypot(f[1] - a[1] - u * dy)
    };
    let d0 = null(from, [1.0, 0.0]);
    for sign in [1.0, -1.0] {
        let mut q = from;
        let mut t = [sign * d0[0], sign * d0[1]];
        for _ in 0..steps {
            let k1 = null(q, t);
            let k2 = null([q[0] + 0.5 * h * k1[0], q[1] + 0.5 * h * k1[1]], k1);
            let k3 = null([q[0] + 0.5 * h * k2[0], q[1] + 0.5 * h * k2[1]], k1);
            let k4 = null([q[0] + h * k3[0], q[1] + h * k3[1]], k1);
            let prev = q;
            for i in 0..2 {
                q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t = k4;
            closest = closest.min(seg(prev, q));
        }
    }
    println!(
        "independent RK4 (step 1e-3 rad): distance from F' to the line through I {closest:.2e} rad"
    );
    assert!(closest <= 1e-6, "{closest}");
    let traj = time_parameterize(
        &mut path,
        timing(1.0, Profile::ConstantAcceleration),
        names(&m),
    )
    .unwrap();
    let chord = chord_disturbance(&m, &traj);
    let err = (ee_n(&m, traj.q.last().unwrap(), &pose1) - goal).norm();
    println!(
        "relocated path: chord ∫|Z2 dq| = {chord:.2e} rad, EE error {err:.2e} m, new pose {:?}",
        report.pose_after
    );
    assert!(chord <= 1e-6, "{chord}");
    assert!(err <= 1e-6, "{err}");
    // The start is unchanged by the rotation about the start end-effector point.
    assert!((ee_n(&m, &from, &pose1) - ee_n(&m, &from, &pose)).norm() < 1e-9);
}

fn disturbance_of(m: &Model, path: &mut dyn edm_plan::path::JointPath) -> f64 {
    let traj =
        time_parameterize(path, timing(1.0, Profile::ConstantAcceleration), names(m)).unwrap();
    // Every sample within the joints' position limits (the search box of the hot-spot method).
    for (k, q) in traj.q.iter().enumerate() {
        for (joint, &x) in m.joints().iter().zip(q) {
            let (lo, hi) = joint.limits.position.unwrap();
            assert!(
                (lo..=hi).contains(&x),
                "{} = {x} at t = {} s is outside [{lo}, {hi}]",
                joint.name,
                traj.t[k]
            );
        }
    }
    rate_disturbance(m, &traj)
}

#[test]
fn hot_spot_returns_what_its_cost_chose_and_wins_in_the_paper_case() {
    let m = shipped_model("table1_two_link");
    let deg = std::f64::consts::PI / 180.0;
    // The paper's case (Fig. 8): I in a hot spot (σmax ≈ 1.17, near the stretched arm at
    // joint1 ≈ ±180°), F across the lines; then some others.
    let cases = [
        ([-150.0 * deg, 20.0 * deg], [-60.0 * deg, 120.0 * deg], true),
        ([0.0, 0.0], [0.3, 0.2], false),
        ([-1.0, 2.0], [1.0, -0.5], false),
        ([2.0, -1.0], [-2.0, 1.5], false),
    ];
    let opts = HotSpotOptions {
        resolution: 81,
        sweeps: 6,
        ..HotSpotOptions::default()
    };
    for (from, to, paper) in cases {
        let (mut hot, report) = hot_spot_path(&m, &from, &to, &opts).unwrap();
        let d_hot = disturbance_of(&m, &mut hot);
        let d_straight = disturbance_of(
            &m,
            &mut StraightPath {
                from: from.to_vec(),
                to: to.to_vec(),
            },
        );
        println!(
            "{from:?} → {to:?}: straight {d_straight:.4} rad, hot-spot {d_hot:.4} rad ({:?}, λ = {:.4})",
            report.chosen, report.length_weight
        );
        // The search's own quadrature of ∫|Z2 dq| (64 chords of the line) agrees with this
        // test's (Simpson over the timed trajectory's |ω|): 1e-3 relative is well above the
        // two quadratures' difference and far below a wrong path or a wrong rate.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-3 * b.abs().max(1e-6);
        assert!(
            close(report.straight_disturbance_rad, d_straight),
            "reported straight {} vs measured {d_straight}",
            report.straight_disturbance_rad
        );
        match report.chosen {
            // The search wins on its cost J = ∫|Z2 dq| + λ·length, and the path returned is
            // the one it measured.
            HotSpotChoice::Searched => {
                assert!(report.searched_within_box);
                assert!(report.searched_cost < report.straight_cost, "{report:?}");
                // The search integrates its spline with its own, coarser quadrature (0.4 %
                // apart in the paper case): 1 % here, still far below the straight line's
                // three times larger value that a wrong path would show.
                assert!(
                    (report.searched_disturbance_rad - d_hot).abs() <= 1e-2 * d_hot,
                    "reported searched {} vs measured {d_hot}",
                    report.searched_disturbance_rad
                );
            }
            // Otherwise the straight line itself comes back, unchanged.
            HotSpotChoice::Straight => {
                assert!(
                    !report.searched_within_box
                        || report.searched_cost >= report.straight_cost * (1.0 - 1e-4),
                    "{report:?}"
                );
                assert_eq!(d_hot, d_straight);
            }
        }
        if paper {
            assert_eq!(report.chosen, HotSpotChoice::Searched);
            assert!(d_hot < 0.9 * d_straight, "{d_hot} vs {d_straight}");
        }
    }
}
