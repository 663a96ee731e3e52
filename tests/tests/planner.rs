//! The real `edm-planner` binary over real shared memory: plan requests answered over
//! request-response, trajectories streamed as joint commands, bad requests answered with a
//! status, a new request stopping a running stream, SIGTERM. Every number is checked
//! independently of the planner: end-effector positions by the kernel's forward kinematics,
//! the disturbance of a streamed trajectory re-integrated from the received commands.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{RpcClient, StreamSubscriber};
use edm_model::Model;
use edm_msgs::{
    JointCommand, PLAN_WAYPOINTS, PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest,
    PlanResponse, PlanStatus,
};
use nalgebra::Vector3;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// Planning a zero-disturbance path takes well under a second; leave room for a loaded
/// machine and the dev profile.
const PLAN_TIMEOUT: Duration = Duration::from_secs(60);
const Q0: [f64; 3] = [0.3, 1.0, 0.8];

fn model() -> Model {
    edm_testkit::shipped_model(MODEL)
}

/// Inertial end-effector position with the spacecraft at the origin (held), m.
fn ee(m: &Model, q: &[f64]) -> Vector3<f64> {
    let mut ws = Workspace::new(m);
    disturbance_matrix(m, &mut ws, q).unwrap();
    frame_placement_b(m, &ws, m.end_effector()).unwrap().pos
}

fn zero_disturbance_request(id: u64, goal: Vector3<f64>, stream: bool) -> PlanRequest {
    let mut r = PlanRequest::ZERO;
    r.request_id = id;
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
    r.stream = u8::from(stream);
    r
}

struct Io<'n> {
    client: RpcClient<PlanRequest, PlanResponse>,
    commands: StreamSubscriber<JointCommand>,
    _bus: Bus<'n>,
}

fn start(p: &mut Pipeline) -> usize {
    let prefix = p.prefix.clone();
    p.spawn("edm-planner", &["--model", MODEL, "--prefix", &prefix])
}

fn connect<'n>(p: &mut Pipeline, node: &'n edm_ipc::IpcNode, planner: usize) -> Io<'n> {
    let bus = Bus::new(node, &p.prefix).unwrap();
    let io = Io {
        client: bus.plan_client().unwrap(),
        commands: bus.subscriber().unwrap(),
        _bus: bus,
    };
    assert!(
        wait_until(30 * SECOND, || io.client.server_count() > 0),
        "the planner never served; stderr:\n{}",
        p.process(planner).stderr()
    );
    io
}

/// Position-only chord rule Σ |Z2(q̄) Δq| over consecutive commands.
fn chord_disturbance(m: &Model, cmds: &[JointCommand]) -> f64 {
    let mut ws = Workspace::new(m);
    let mut total = 0.0;
    for w in cmds.windows(2) {
        let (a, b) = (w[0].q(), w[1].q());
        let mid: Vec<f64> = a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect();
        disturbance_matrix(m, &mut ws, &mid).unwrap();
        let z2 = ws.z2();
        let v: f64 = (0..3)
            .map(|r| {
                (0..3)
                    .map(|j| z2[(r, j)] * (b[j] - a[j]))
                    .sum::<f64>()
                    .powi(2)
            })
            .sum();
        total += v.sqrt();
    }
    total
}

/// Largest |Z2 q̇| (rad/s) over the commands, from their own rates.
fn peak_rate(m: &Model, cmds: &[JointCommand]) -> f64 {
    let mut ws = Workspace::new(m);
    cmds.iter()
        .map(|c| {
            evaluate(
                m,
                &mut ws,
                JointState {
                    q: c.q(),
                    qd: c.qd(),
                    qdd: c.qdd(),
                },
            )
            .unwrap();
            ws.omega_b().norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn requests_are_answered_streamed_refused_and_preempted_over_shared_memory() {
    let m = model();
    let mut p = Pipeline::new("planner");
    let planner = start(&mut p);
    let node = p.node("test");
    let io = connect(&mut p, &node, planner);
    let x0 = ee(&m, &Q0);
    let goal = x0 + Vector3::new(0.4, -0.3, 0.0);

    // 1. Answer only: a zero-disturbance path to an end-effector goal.
    let r = io
        .client
        .call(zero_disturbance_request(11, goal, false), PLAN_TIMEOUT)
        .unwrap();
    assert_eq!(r.request_id, 11);
    assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
    assert_eq!(r.streaming, 0);
    assert_eq!(r.sample_count, 1001);
    assert_eq!(r.sample_period_ns, 2_000_000);
    assert_eq!(r.waypoint_count as usize, PLAN_WAYPOINTS);
    assert_eq!(r.waypoint(0), Q0.as_slice());
    assert_eq!(r.waypoint(PLAN_WAYPOINTS - 1), r.final_q());
    let reached = (ee(&m, r.final_q()) - goal).xy().norm();
    assert!(reached < 1e-6, "{reached}");
    assert!(r.rotational_disturbance_rad < 1e-6 && r.ee_error_m < 1e-6);
    assert!(r.path_length_rad > 0.1);
    // The waypoints alone show it moves inside Ker(Z2) to first order.
    let mut ws = Workspace::new(&m);
    for k in 1..r.waypoint_count as usize {
        let (a, b) = (r.waypoint(k - 1), r.waypoint(k));
        let mid: Vec<f64> = a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect();
        disturbance_matrix(&m, &mut ws, &mid).unwrap();
        let z2 = ws.z2();
        let step: f64 = (0..3).map(|j| (b[j] - a[j]).powi(2)).sum::<f64>().sqrt();
        let rot: f64 = (0..3)
            .map(|j| z2[(2, j)] * (b[j] - a[j]))
            .sum::<f64>()
            .abs();
        assert!(
            rot <= 0.05 * step + 1e-9,
            "waypoint {k}: {rot} for a step of {step}"
        );
    }

    // 2. Answer and stream at 500 Hz: every received command re-checked.
    let r = io
        .client
        .call(zero_disturbance_request(12, goal, true), PLAN_TIMEOUT)
        .unwrap();
    assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
    assert_eq!(r.streaming, 1);
    let first = r.stream_first_sequence;
    let last = first + u64::from(r.sample_count) - 1;
    let mut got: Vec<JointCommand> = Vec::new();
    assert!(
        wait_until(30 * SECOND, || {
            io.commands.take_all(|c| got.push(*c)).unwrap();
            got.last().is_some_and(|c| c.sequence == last)
        }),
        "the stream did not end; got {} commands; stderr:\n{}",
        got.len(),
        p.process(planner).stderr()
    );
    assert!(got.windows(2).all(|w| w[1].sequence > w[0].sequence));
    assert!(got.windows(2).all(|w| w[1].stamp_ns >= w[0].stamp_ns));
    assert!(got.iter().all(|c| (first..=last).contains(&c.sequence)));
    // The subscriber keeps 32 commands between two polls: on a loaded machine some may be
    // overwritten, never reordered (how many arrive is a rate, not a promise; the slow
    // stream below checks the count and the start).
    let end = got.last().unwrap();
    assert_eq!(end.q(), r.final_q());
    assert!(end.qd().iter().all(|v| v.abs() < 1e-9));
    let chord = chord_disturbance(&m, &got);
    let peak = peak_rate(&m, &got);
    println!(
        "streamed {} of {} commands; chord ∫|Z2 dq| {chord:.2e} rad, peak |Z2 q̇| {peak:.2e} rad/s",
        got.len(),
        r.sample_count
    );
    assert!(chord <= 1e-6, "{chord}");
    assert!(peak <= 1e-9, "{peak}");
    assert!((ee(&m, end.q()) - goal).xy().norm() < 1e-6);

    // 2b. The same plan streamed at 20 Hz: 41 samples, fewer than the subscriber's 32-deep
    // queue takes in 1.6 s, so every one arrives: exactly the sequence numbers the answer
    // announced, starting at Q0 at rest and ending at rest on the final configuration.
    let mut slow = zero_disturbance_request(18, goal, true);
    slow.stream_rate_hz = 20.0;
    let r = io.client.call(slow, PLAN_TIMEOUT).unwrap();
    assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
    assert_eq!(r.sample_count, 41);
    let first = r.stream_first_sequence;
    let last = first + u64::from(r.sample_count) - 1;
    let mut got: Vec<JointCommand> = Vec::new();
    assert!(
        wait_until(30 * SECOND, || {
            io.commands.take_all(|c| got.push(*c)).unwrap();
            got.last().is_some_and(|c| c.sequence == last)
        }),
        "the slow stream did not end; got {} commands",
        got.len()
    );
    let sequences: Vec<u64> = got.iter().map(|c| c.sequence).collect();
    assert_eq!(sequences, (first..=last).collect::<Vec<u64>>());
    assert_eq!(got[0].q(), Q0.as_slice());
    assert!(got[0].qd().iter().all(|v| v.abs() < 1e-12));
    assert_eq!(got[40].q(), r.final_q());
    assert!(got[40].qd().iter().all(|v| v.abs() < 1e-9));

    // 3. Refusals: a wrong joint count, an unreachable goal, an unknown method.
    let mut bad = zero_disturbance_request(13, goal, true);
    bad.dof = 2;
    let r = io.client.call(bad, PLAN_TIMEOUT).unwrap();
    assert_eq!(r.status(), Some(PlanStatus::InvalidRequest));
    assert!(r.note().contains("joints"), "{}", r.note());
    let r = io
        .client
        .call(
            zero_disturbance_request(14, Vector3::new(5.0, 0.0, 0.0), true),
            PLAN_TIMEOUT,
        )
        .unwrap();
    assert_eq!(r.status(), Some(PlanStatus::OutOfReach), "{}", r.note());
    assert_eq!(r.streaming, 0);
    let mut bad = zero_disturbance_request(15, goal, false);
    bad.method = 42;
    let r = io.client.call(bad, PLAN_TIMEOUT).unwrap();
    assert_eq!(r.status(), Some(PlanStatus::InvalidRequest));

    // 4. A new request stops a running stream: nothing of it comes after the answer.
    let mut slow = zero_disturbance_request(16, goal, true);
    slow.duration_s = 20.0;
    slow.stream_rate_hz = 100.0;
    let r = io.client.call(slow, PLAN_TIMEOUT).unwrap();
    assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
    let (first, count) = (r.stream_first_sequence, u64::from(r.sample_count));
    let mut old: Vec<JointCommand> = Vec::new();
    assert!(wait_until(30 * SECOND, || {
        io.commands.take_all(|c| old.push(*c)).unwrap();
        old.len() >= 5
    }));
    let mut straight = PlanRequest::ZERO;
    straight.request_id = 17;
    straight.dof = 3;
    straight.from[..3].copy_from_slice(&Q0);
    straight.to[..3].copy_from_slice(&[0.0, 0.5, 0.5]);
    straight.method = PlanMethod::Straight.code();
    straight.goal_kind = PlanGoal::Joints.code();
    straight.duration_s = 1.0;
    let r = io.client.call(straight, PLAN_TIMEOUT).unwrap();
    assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
    assert_eq!(r.streaming, 0);
    assert_eq!(r.final_q(), &[0.0, 0.5, 0.5]);
    // The straight line disturbs: the planner's own number, and it is not zero.
    assert!(r.rotational_disturbance_rad > 0.01);
    io.commands.take_all(|c| old.push(*c)).unwrap();
    let before = old.len();
    std::thread::sleep(Duration::from_millis(300)); // 30 periods of the old stream
    io.commands.take_all(|c| old.push(*c)).unwrap();
    assert_eq!(
        old.len(),
        before,
        "the old stream went on after the new answer"
    );
    assert!((old.len() as u64) < count);
    assert!(
        old.iter()
            .all(|c| c.sequence >= first && c.sequence < first + count)
    );
}

#[test]
fn sigterm_and_sigint_exit_zero_and_leave_no_shared_memory() {
    for (name, signal) in [
        ("planner-term", libc::SIGTERM),
        ("planner-int", libc::SIGINT),
    ] {
        let mut p = Pipeline::new(name);
        let planner = start(&mut p);
        {
            let node = p.node("probe");
            let io = connect(&mut p, &node, planner);
            drop(io);
        }
        assert!(
            !p.all_files().shm.is_empty(),
            "the running planner has shared memory"
        );
        p.process(planner).signal(signal);
        let code = p.process(planner).wait(30 * SECOND);
        assert_eq!(
            code,
            Some(0),
            "signal {signal}; stderr:\n{}",
            p.process(planner).stderr()
        );
        let left = p.all_files();
        assert!(left.shm.is_empty(), "shared memory left: {:?}", left.shm);
        assert!(left.root.is_empty(), "files left: {:?}", left.root);
    }
}
