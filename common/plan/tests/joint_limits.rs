//! The metrics report where a trajectory exceeds the model's joint limits — checked against
//! the closed form of a straight line with a constant-acceleration profile (peak joint speed
//! `2Δq/T`, acceleration `4Δq/T²`) on the Table 1 arm (limits 3 rad/s, 20 rad/s², ±π to 6 digits).
#![allow(clippy::unwrap_used)]

use edm_plan::metrics::{LimitKind, limit_excesses};
use edm_plan::path::StraightPath;
use edm_plan::{Profile, Timing, compute_metrics, time_parameterize};
use edm_testkit::shipped_model;

fn straight(from: [f64; 2], to: [f64; 2], duration_s: f64) -> edm_plan::Trajectory {
    let m = shipped_model("table1_two_link");
    let mut path = StraightPath {
        from: from.to_vec(),
        to: to.to_vec(),
    };
    let timing = Timing {
        duration_s,
        profile: Profile::ConstantAcceleration,
        sample_period_s: 1e-3,
    };
    time_parameterize(
        &mut path,
        timing,
        m.joint_names().map(str::to_owned).collect(),
    )
    .unwrap()
}

#[test]
fn a_slow_move_stays_within_the_limits_and_its_peaks_match_the_closed_form() {
    let m = shipped_model("table1_two_link");
    let traj = straight([0.0, 0.0], [1.0, -1.0], 10.0);
    let metrics = compute_metrics(&m, &traj, None).unwrap();
    assert!((metrics.peak_joint_speed - 0.2).abs() < 1e-3, "{metrics:?}");
    assert!((metrics.peak_joint_acceleration - 0.04).abs() < 1e-3);
    assert!(
        metrics.limit_excesses.is_empty(),
        "{:?}",
        metrics.limit_excesses
    );
}

#[test]
fn a_fast_move_reports_each_exceeded_rate_limit_with_its_worst_value() {
    let m = shipped_model("table1_two_link");
    // 1 rad in 0.4 s: peak speed 5 rad/s (> 3), acceleration 25 rad/s² (> 20), both joints.
    let traj = straight([0.0, 0.0], [1.0, -1.0], 0.4);
    let excesses = limit_excesses(&m, &traj);
    for e in &excesses {
        println!("{e}");
    }
    assert_eq!(excesses.len(), 4, "{excesses:?}");
    for joint in ["joint1", "joint2"] {
        let of = |kind| {
            excesses
                .iter()
                .find(|e| e.joint == joint && e.kind == kind)
                .unwrap()
        };
        let v = of(LimitKind::Velocity);
        assert!((v.value - 5.0).abs() < 1e-2 && v.limit == 3.0, "{v:?}");
        assert!((v.t_s - 0.2).abs() < 2e-3, "the speed peaks mid-way: {v:?}");
        let a = of(LimitKind::Acceleration);
        assert!((a.value - 25.0).abs() < 0.1 && a.limit == 20.0, "{a:?}");
    }
}

#[test]
fn a_move_past_a_position_limit_names_the_joint_and_the_bound() {
    let m = shipped_model("table1_two_link");
    let traj = straight([3.0, 0.0], [3.3, 0.0], 5.0);
    let excesses = limit_excesses(&m, &traj);
    assert_eq!(excesses.len(), 1, "{excesses:?}");
    let e = &excesses[0];
    assert_eq!((e.joint.as_str(), e.kind), ("joint1", LimitKind::Position));
    let upper = m.joints()[0].limits.position.unwrap().1;
    assert!((e.value - 3.3).abs() < 1e-9 && e.limit == upper, "{e:?}");
    assert!((e.t_s - 5.0).abs() < 1e-9, "worst at the end: {e:?}");
}
