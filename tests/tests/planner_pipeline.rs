//! The planner's stream feeding the real pipeline: `edm-planner` streams a zero-disturbance
//! path as joint commands, `edm-disturbance` (fixed rate) and `edm-sim` (real time, free
//! floating — no wheels, no jets) take them. Checked independently of the planner: the
//! simulator ends where the plan ends, the service accepted the streamed commands in order
//! and never more than were streamed, and the free-floating spacecraft barely turns — far less
//! than the same joints moved along the straight line turn it (the planner's own number for
//! the straight line is only the contrast; the attitude is the simulator's).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{RpcClient, StreamSubscriber};
use edm_msgs::{
    Health, PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest, PlanResponse, PlanStatus,
    SimState,
};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
const Q0: [f64; 3] = [0.3, 1.0, 0.8];

#[test]
fn a_streamed_zero_disturbance_plan_drives_the_service_and_the_simulator() {
    let m = edm_testkit::shipped_model(MODEL);
    let mut p = Pipeline::new("planpipe");
    let prefix = p.prefix.clone();
    let planner = p.spawn("edm-planner", &["--model", MODEL, "--prefix", &prefix]);
    let svc = p.spawn("edm-disturbance", &["--model", MODEL, "--prefix", &prefix]);
    let sim = p.spawn(
        "edm-sim",
        &[
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--mode",
            "realtime",
            "--control",
            "free",
        ],
    );
    let node = p.node("test");
    let bus = Bus::new(&node, &prefix).unwrap();
    let client: RpcClient<PlanRequest, PlanResponse> = bus.plan_client().unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    assert!(
        wait_until(30 * SECOND, || client.server_count() > 0),
        "{}",
        p.process(planner).stderr()
    );
    assert!(wait_until(30 * SECOND, || health
        .take_latest()
        .unwrap()
        .is_some()));
    assert!(wait_until(30 * SECOND, || states
        .take_latest()
        .unwrap()
        .is_some()));

    let mut ws = Workspace::new(&m);
    disturbance_matrix(&m, &mut ws, &Q0).unwrap();
    let goal =
        frame_placement_b(&m, &ws, m.end_effector()).unwrap().pos + Vector3::new(0.4, -0.3, 0.0);
    let mut r = PlanRequest::ZERO;
    r.request_id = 1;
    r.dof = 3;
    r.from[..3].copy_from_slice(&Q0);
    r.method = PlanMethod::ZeroDisturbance.code();
    r.profile = PlanProfile::HalfSine.code();
    r.base = PlanBase::Held.code();
    r.goal_kind = PlanGoal::EndEffector.code();
    r.ee_dims = 2;
    r.goal_ee_n_m = [goal.x, goal.y, 0.0];
    r.duration_s = 2.0;
    r.stream_rate_hz = 500.0;
    r.stream = 1;
    let answer = client.call(r, Duration::from_secs(60)).unwrap();
    assert_eq!(
        answer.status(),
        Some(PlanStatus::Planned),
        "{}",
        answer.note()
    );
    let (first, count) = (answer.stream_first_sequence, u64::from(answer.sample_count));
    let last = first + count - 1;
    let final_q = answer.final_q().to_vec();

    // The straight line between the same configurations, for the contrast (not streamed).
    let mut straight = PlanRequest::ZERO;
    straight.request_id = 2;
    straight.dof = 3;
    straight.from[..3].copy_from_slice(&Q0);
    straight.to[..3].copy_from_slice(&final_q);
    straight.method = PlanMethod::Straight.code();
    straight.goal_kind = PlanGoal::Joints.code();
    straight.duration_s = 2.0;

    // Follow the simulator until it took the stream's last command and the arm rests.
    let mut seen: Vec<SimState> = Vec::new();
    assert!(
        wait_until(60 * SECOND, || {
            states.take_all(|s| seen.push(*s)).unwrap();
            seen.last().is_some_and(|s| s.command_sequence == last)
        }),
        "the simulator never took command {last}; sim stderr:\n{}",
        p.process(sim).stderr()
    );
    let contrast = client.call(straight, Duration::from_secs(60)).unwrap();
    assert_eq!(
        contrast.status(),
        Some(PlanStatus::Planned),
        "{}",
        contrast.note()
    );
    let mut h = None;
    assert!(wait_until(30 * SECOND, || {
        h = health.take_latest().unwrap().or(h);
        h.is_some_and(|h| h.commands_accepted >= 1)
    }));
    let h = h.unwrap();
    let end = *seen.last().unwrap();
    let attitude = |s: &SimState| {
        let [w, x, y, z] = s.attitude_wxyz;
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).angle()
    };
    let turned = seen.iter().map(attitude).fold(0.0, f64::max);
    println!(
        "streamed {count} commands; sim took {} (last {}), service accepted {}; free-floating \
         attitude change {turned:.3e} rad, straight line would disturb {:.3e} rad",
        end.commands_accepted,
        end.command_sequence,
        h.commands_accepted,
        contrast.rotational_disturbance_rad
    );
    // Never more accepted than streamed; in order; nothing rejected.
    assert!(end.commands_accepted >= 1 && end.commands_accepted <= count);
    assert!(h.commands_accepted <= count && h.rejected() == 0, "{h:?}");
    assert!(
        seen.windows(2)
            .all(|w| w[1].command_sequence >= w[0].command_sequence)
    );
    assert!(
        seen.iter()
            .all(|s| s.commands_accepted == 0 || (first..=last).contains(&s.command_sequence))
    );
    // The simulator's arm ends on the plan's final configuration: the last command, at rest,
    // extrapolated over the few milliseconds until the arm is held (2e-6 rad seen; a wrong
    // end is tenths of a radian off).
    for (a, b) in end.q().iter().zip(&final_q) {
        assert!(
            (a - b).abs() < 1e-4,
            "sim q {:?} vs plan {final_q:?}",
            end.q()
        );
    }
    // Zero disturbance: the spacecraft, free floating, turns by less than a tenth of what
    // the straight line would turn it (what is left: the simulator's extrapolation between
    // 500 Hz commands, O(Δt) as in the simulator tests).
    assert!(contrast.rotational_disturbance_rad > 0.01);
    assert!(
        turned < 0.1 * contrast.rotational_disturbance_rad,
        "turned {turned} rad on a zero-disturbance path"
    );

    drop((client, states, health, bus));
    drop(node);
    for index in [planner, sim, svc] {
        p.process(index).signal(libc::SIGTERM);
        let code = p.process(index).wait(20 * SECOND);
        assert_eq!(code, Some(0), "{}", p.process(index).stderr());
    }
    let left = p.all_files();
    assert!(left.is_empty(), "left: {left:?}");
}
