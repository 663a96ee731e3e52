//! The minimum-peak wheel-torque timing on the Table 1 arm, each result checked
//! independently: the affine form `τ = a s̈ + b ṡ²` against the kernel at other rates; a
//! straight line against its closed form (under the constant-acceleration profile's
//! joint-acceleration peaks, `|q̈_j| ≤ 4|Δq_j|/T²`, the only rest-to-rest timing of duration
//! `T` is that profile itself); on a curved path the duration, the rest ends, the peak by
//! finite differences of the wheel momentum, the rate bounds, and the `1/T²` scaling that
//! `--duration auto` relies on.
#![allow(clippy::unwrap_used)]

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_plan::metrics::wheel_history;
use edm_plan::path::{JointPath, SplinePath, StraightPath};
use edm_plan::peak_timing::{MinPeakOptions, min_peak_torque_trajectory, torque_grid};
use edm_plan::{PlanError, Profile, Timing, Trajectory, compute_metrics, time_parameterize};
use edm_testkit::shipped_model;

fn names(m: &Model) -> Vec<String> {
    m.joint_names().map(str::to_owned).collect()
}

fn timing(duration_s: f64) -> Timing {
    Timing {
        duration_s,
        profile: Profile::ConstantAcceleration,
        sample_period_s: 1e-3,
    }
}

fn curved() -> SplinePath {
    SplinePath::new(&[
        vec![-2.6, 0.35],
        vec![-1.2, 2.6],
        vec![0.3, 1.9],
        vec![-1.05, 2.1],
    ])
    .unwrap()
}

/// Largest `|d h_w,b/dt|` by central differences of the wheel momentum (N·m).
fn fd_peak(m: &Model, traj: &Trajectory) -> f64 {
    let h = wheel_history(m, traj).unwrap();
    (1..h.len() - 1)
        .map(|k| {
            let dt = traj.t[k + 1] - traj.t[k - 1];
            (0..3)
                .map(|i| {
                    ((h[k + 1].wheel_momentum_b[i] - h[k - 1].wheel_momentum_b[i]) / dt).powi(2)
                })
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

fn peak(rows: &[Vec<f64>], j: usize) -> f64 {
    rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max)
}

#[test]
fn the_wheel_torque_is_affine_in_path_acceleration_and_squared_rate() {
    let m = shipped_model("table1_two_link");
    let mut path = curved();
    let grid = torque_grid(&m, &mut path, 20).unwrap();
    let s: Vec<f64> = (0..=20).map(|i| path.length() * i as f64 / 20.0).collect();
    let points = path.sample(&s).unwrap();
    let mut ws = Workspace::new(&m);
    for (i, p) in points.iter().enumerate() {
        for (sd, sdd) in [(0.7, -3.0), (2.5, 11.0), (-1.3, 0.4)] {
            let qd: Vec<f64> = p.dq.iter().map(|d| d * sd).collect();
            let qdd: Vec<f64> = (0..2).map(|j| p.ddq[j] * sd * sd + p.dq[j] * sdd).collect();
            evaluate(
                &m,
                &mut ws,
                JointState {
                    q: &p.q,
                    qd: &qd,
                    qdd: &qdd,
                },
            )
            .unwrap();
            let tau = ws.wheel_torque_b();
            let g = &grid.points[i];
            for k in 0..3 {
                let affine = g.a[k] * sdd + g.b[k] * sd * sd;
                assert!(
                    (tau[k] - affine).abs() <= 1e-9 * (1.0 + tau.norm()),
                    "{i} {k}: {} vs {affine}",
                    tau[k]
                );
            }
        }
    }
}

#[test]
fn a_straight_line_gets_the_constant_acceleration_profile_back() {
    let m = shipped_model("table1_two_link");
    let (from, to) = ([-2.618, 0.349], [-1.047, 2.094]);
    let big_t = 1.0;
    let mut path = StraightPath {
        from: from.to_vec(),
        to: to.to_vec(),
    };
    let (traj, report) = min_peak_torque_trajectory(
        &m,
        &mut path,
        timing(big_t),
        names(&m),
        MinPeakOptions::default(),
    )
    .unwrap();
    assert!((traj.duration() - big_t).abs() < 1e-12);
    // Closed form: q = from + Δq·2τ² (τ < ½), q̇ peaks at 2Δq/T in the middle.
    let mut worst_q = 0.0_f64;
    for k in 0..traj.len() {
        let tau = traj.t[k] / big_t;
        let u = if tau < 0.5 {
            2.0 * tau * tau
        } else {
            1.0 - 2.0 * (1.0 - tau).powi(2)
        };
        for j in 0..2 {
            worst_q = worst_q.max((traj.q[k][j] - (from[j] + (to[j] - from[j]) * u)).abs());
        }
    }
    // The grid resolves the switch to ds = L/4000: O(ds²) in q.
    assert!(worst_q < 1e-5, "{worst_q}");
    let mid = traj.len() / 2;
    for j in 0..2 {
        let closed = 2.0 * (to[j] - from[j]) / big_t;
        assert!(
            (traj.qd[mid][j] - closed).abs() < 2e-3 * closed.abs(),
            "{j}"
        );
    }
    // And the same peak torque as the profile, to the grid's resolution.
    assert!(
        (report.peak_torque_nm - report.reference_peak_torque_nm).abs()
            < 0.01 * report.reference_peak_torque_nm,
        "{report:?}"
    );
}

#[test]
fn a_curved_path_keeps_its_duration_ends_and_bounds_and_lowers_the_peak() {
    let m = shipped_model("table1_two_link");
    let mut path = curved();
    let big_t = 1.0;
    let (traj, report) = min_peak_torque_trajectory(
        &m,
        &mut path,
        timing(big_t),
        names(&m),
        MinPeakOptions::default(),
    )
    .unwrap();
    let reference = time_parameterize(&mut path, timing(big_t), names(&m)).unwrap();
    assert_eq!(traj.len(), reference.len());
    assert!((traj.duration() - big_t).abs() < 1e-12);
    let end = traj.len() - 1;
    for j in 0..2 {
        assert!(traj.qd[0][j].abs() < 1e-12 && traj.qd[end][j].abs() < 1e-12);
        assert!((traj.q[end][j] - path.sample(&[path.length()]).unwrap()[0].q[j]).abs() < 1e-12);
        // Within the profile's rate peaks (the grid's O(ds) between its points).
        assert!(
            peak(&traj.qd, j) <= peak(&reference.qd, j) * (1.0 + 1e-3),
            "{j} speed"
        );
        assert!(
            peak(&traj.qdd, j) <= peak(&reference.qdd, j) * (1.0 + 1e-2),
            "{j} accel"
        );
    }
    let metrics = compute_metrics(&m, &traj, None).unwrap();
    let fd = fd_peak(&m, &traj);
    assert!(
        (metrics.peak_wheel_torque_nm - fd).abs() < 0.02 * fd,
        "{metrics:?} vs {fd}"
    );
    assert_eq!(metrics.peak_wheel_torque_nm, report.peak_torque_nm);
    assert!(
        report.peak_torque_nm <= report.torque_bound_nm * 1.01,
        "{report:?}"
    );
    assert!(
        report.peak_torque_nm < 0.9 * report.reference_peak_torque_nm,
        "{report:?}"
    );
    // The same path and the same disturbance: θ does not depend on the timing.
    let theta_ref = compute_metrics(&m, &reference, None)
        .unwrap()
        .rotational_disturbance_rad;
    assert!((metrics.rotational_disturbance_rad - theta_ref).abs() < 1e-3 * theta_ref);
    // Twice the duration: every torque and acceleration bound scales by 1/4, so the optimum
    // is this timing slowed down, with a quarter of the peak (to 1e-3: the rate bounds are
    // the reference's peaks over its samples, which fall elsewhere along the path at 2 s).
    let (_, slow) = min_peak_torque_trajectory(
        &m,
        &mut path,
        timing(2.0 * big_t),
        names(&m),
        MinPeakOptions::default(),
    )
    .unwrap();
    assert!(
        (slow.torque_bound_nm - report.torque_bound_nm / 4.0).abs() < 1e-3 * slow.torque_bound_nm,
        "{report:?} vs {slow:?}"
    );
}

#[test]
fn bad_timings_are_typed_errors() {
    let m = shipped_model("table1_two_link");
    let mut path = curved();
    for d in [0.0, -1.0, f64::NAN] {
        let e = min_peak_torque_trajectory(
            &m,
            &mut path,
            timing(d),
            names(&m),
            MinPeakOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, PlanError::NotPositive(_)), "{e}");
    }
    // Accelerations ∝ 1/T² underflow long before the duration overflows: named, not
    // reported as a rate bound no timing meets.
    let long = Timing {
        duration_s: 1e300,
        profile: Profile::ConstantAcceleration,
        sample_period_s: 1e298,
    };
    let e = min_peak_torque_trajectory(&m, &mut path, long, names(&m), MinPeakOptions::default())
        .unwrap_err();
    assert!(matches!(e, PlanError::DurationUnderflows { .. }), "{e}");
    assert!(e.to_string().contains("underflow"), "{e}");
    let few = MinPeakOptions {
        intervals: 1,
        ..MinPeakOptions::default()
    };
    assert!(min_peak_torque_trajectory(&m, &mut path, timing(1.0), names(&m), few).is_err());
    let mut point = StraightPath {
        from: vec![0.1, 0.2],
        to: vec![0.1, 0.2],
    };
    assert!(
        min_peak_torque_trajectory(
            &m,
            &mut point,
            timing(1.0),
            names(&m),
            MinPeakOptions::default()
        )
        .is_err()
    );
}

/// The joint-rate bounds come from the profile at the grid points (and its samples), so a
/// long sample period — three samples — neither fails nor changes the timing.
#[test]
fn a_long_sample_period_gives_the_same_timing() {
    let m = shipped_model("table1_two_link");
    let mut path = curved();
    let mut bound = |period: f64| {
        let t = Timing {
            sample_period_s: period,
            ..timing(1.0)
        };
        let (traj, r) =
            min_peak_torque_trajectory(&m, &mut path, t, names(&m), MinPeakOptions::default())
                .unwrap();
        (traj.len(), r.torque_bound_nm)
    };
    let (n_fine, fine) = bound(1e-3);
    let (n_coarse, coarse) = bound(0.5);
    assert_eq!((n_fine, n_coarse), (1001, 3));
    assert!((fine - coarse).abs() <= 1e-9 * fine, "{fine} vs {coarse}");
}
