//! The planner as a product, over real shared memory: `edm plan` and a running
//! `edm-planner` return the same trajectory for the same request (every streamed sample's q,
//! q̇, q̈ equal to the command's own JSON, `auto` durations included), `edm plan
//! --via-planner` prints what `edm plan` prints, `--fly` flies a zero-disturbance path
//! through edm-disturbance and edm-sim, and the planner answers busy / cancel requests and
//! SIGTERM while it plans.
#![allow(clippy::unwrap_used)]

use std::process::Command;
use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, binary, wait_until};
use edm_ipc::{RpcClient, StreamSubscriber};
use edm_msgs::{
    JointCommand, PLAN_ACTION_CANCEL, PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanRequest,
    PlanResponse, PlanStatus, SimState,
};
use nalgebra::{Quaternion, UnitQuaternion};
use serde_json::Value;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
const PLAN_TIMEOUT: Duration = Duration::from_secs(120);
const FROM: &str = "0.3,1.0,0.8";
const Q0: [f64; 3] = [0.3, 1.0, 0.8];

/// `edm plan` with `args` in `p`'s domain; returns (exit code, stdout, stderr).
fn edm_plan(p: &Pipeline, args: &[&str]) -> (Option<i32>, String, String) {
    let s = p.settings();
    let out = Command::new(binary("edm"))
        .arg("plan")
        .args(args)
        .args(["--prefix", &p.prefix, "--ipc-prefix", s.prefix()])
        .arg("--ipc-root")
        .arg(s.root_path())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// The rows of `"key": [[…], …]` in the `"trajectory"` object of a document's text, parsed
/// by Rust's correctly rounded `str::parse` (serde_json's default float parsing may be off
/// by an ulp, and the test compares bit for bit).
fn exact_rows(text: &str, key: &str) -> Vec<Vec<f64>> {
    let from = text.find("\"trajectory\": {").unwrap();
    let open = format!("\"{key}\": [");
    let start = from + text[from..].find(&open).unwrap() + open.len() - 1;
    let (mut rows, mut row, mut token) = (Vec::new(), Vec::new(), String::new());
    let mut depth = 0;
    for c in text[start..].chars() {
        match c {
            '[' => depth += 1,
            ']' | ',' => {
                if !token.is_empty() {
                    row.push(token.parse::<f64>().unwrap());
                    token.clear();
                }
                if c == ']' {
                    depth -= 1;
                    if depth == 1 {
                        rows.push(std::mem::take(&mut row));
                    }
                    if depth == 0 {
                        break;
                    }
                }
            }
            c if c.is_whitespace() => {}
            c => token.push(c),
        }
    }
    rows
}

/// The number `"key": x` in the `object` of a document's text, parsed exactly.
fn exact_number(text: &str, object: &str, key: &str) -> f64 {
    let from = text.find(&format!("\"{object}\": {{")).unwrap();
    let open = format!("\"{key}\": ");
    let start = from + text[from..].find(&open).unwrap() + open.len();
    let end = start + text[start..].find([',', '\n', '}']).unwrap();
    text[start..end].trim().parse().unwrap()
}

struct Io<'n> {
    client: RpcClient<PlanRequest, PlanResponse>,
    commands: StreamSubscriber<JointCommand>,
    _bus: Bus<'n>,
}

fn start_planner<'n>(p: &mut Pipeline, node: &'n edm_ipc::IpcNode) -> (usize, Io<'n>) {
    start_planner_for(p, node, MODEL)
}

fn start_planner_for<'n>(
    p: &mut Pipeline,
    node: &'n edm_ipc::IpcNode,
    model: &str,
) -> (usize, Io<'n>) {
    let prefix = p.prefix.clone();
    let planner = p.spawn("edm-planner", &["--model", model, "--prefix", &prefix]);
    let bus = Bus::new(node, &p.prefix).unwrap();
    let io = Io {
        client: bus.plan_client().unwrap(),
        commands: bus.subscriber().unwrap(),
        _bus: bus,
    };
    assert!(
        wait_until(20 * SECOND, || io.client.server_count() > 0),
        "the planner never served; stderr:\n{}",
        p.process(planner).stderr()
    );
    (planner, io)
}

/// The request `edm plan` sends for a zero-disturbance end-effector goal or a straight joint
/// goal (`goal` 2 values: end effector; 3: joints), sampled every 2 ms.
fn request(id: u64, method: PlanMethod, goal: &[f64], duration_s: Option<f64>) -> PlanRequest {
    let mut r = PlanRequest::ZERO;
    r.request_id = id;
    r.dof = 3;
    r.from[..3].copy_from_slice(&Q0);
    r.method = method.code();
    r.profile = PlanProfile::MinimumJerk.code();
    r.base = PlanBase::Held.code();
    if goal.len() == 3 {
        r.goal_kind = PlanGoal::Joints.code();
        r.to[..3].copy_from_slice(goal);
    } else {
        r.goal_kind = PlanGoal::EndEffector.code();
        r.ee_dims = goal.len() as u8;
        r.goal_ee_n_m[..goal.len()].copy_from_slice(goal);
    }
    match duration_s {
        Some(d) => r.duration_s = d,
        None => r.duration_auto = 1,
    }
    r.stream_rate_hz = 1.0 / 0.002;
    r.stream = 1;
    r
}

/// The commands of the stream of response `r`, by sample index (`None`: not received — a
/// loaded machine may fall behind the subscriber's buffer); waits for the last sample, which
/// the planner never skips.
fn receive(io: &Io, r: &PlanResponse) -> Vec<Option<JointCommand>> {
    let count = r.sample_count as usize;
    let first = r.stream_first_sequence;
    let mut got = vec![None; count];
    let start = Instant::now();
    while got[count - 1].is_none() {
        assert!(start.elapsed() < 60 * SECOND, "the stream never ended");
        io.commands
            .take_all(|c| {
                let k = c.sequence.wrapping_sub(first) as usize;
                if k < count {
                    got[k] = Some(*c);
                }
            })
            .unwrap();
        std::thread::sleep(Duration::from_micros(200));
    }
    got
}

#[test]
fn the_cli_and_the_planner_return_the_same_trajectory_auto_durations_included() {
    let mut p = Pipeline::new("planequal");
    let node = p.node("test");
    let (planner, io) = start_planner(&mut p, &node);
    let cases: [(&str, PlanMethod, Vec<f64>, Option<f64>); 3] = [
        (
            "zero-disturbance",
            PlanMethod::ZeroDisturbance,
            vec![1.5, 1.8],
            Some(2.0),
        ),
        (
            "zero-disturbance",
            PlanMethod::ZeroDisturbance,
            vec![1.5, 1.8],
            None,
        ),
        ("straight", PlanMethod::Straight, vec![1.2, -0.4, 0.9], None),
    ];
    for (k, (method, code, goal, duration)) in cases.iter().enumerate() {
        let goal_text = goal
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(",");
        let goal_opt = if goal.len() == 3 { "--to" } else { "--to-ee" };
        let duration_text = duration.map_or_else(|| "auto".to_owned(), |d| d.to_string());
        let args = [
            "--model",
            MODEL,
            "--method",
            method,
            &format!("--from={FROM}"),
            &format!("{goal_opt}={goal_text}"),
            "--duration",
            &duration_text,
            "--profile",
            "minimum-jerk",
            "--sample-period",
            "0.002",
        ];
        let (code_local, out, err) = edm_plan(&p, &[&args[..], &["--format", "json"]].concat());
        assert_eq!(code_local, Some(0), "{err}");
        let doc = json(&out);
        let r = io
            .client
            .call(request(k as u64 + 1, *code, goal, *duration), PLAN_TIMEOUT)
            .unwrap();
        assert_eq!(r.status(), Some(PlanStatus::Planned), "{}", r.note());
        let commands = receive(&io, &r);
        // Every sample received equal, bit for bit (the JSON's numbers round-trip exactly).
        let traj = &doc["trajectory"];
        let (t, q, qd, qdd) = (
            traj["t"].as_array().unwrap().len(),
            exact_rows(&out, "q"),
            exact_rows(&out, "qd"),
            exact_rows(&out, "qdd"),
        );
        assert_eq!(t, commands.len(), "{method} {duration_text}");
        assert_eq!((q.len(), qd.len(), qdd.len()), (t, t, t));
        let mut compared = 0;
        for (i, c) in commands.iter().enumerate() {
            let Some(c) = c else { continue };
            assert_eq!(c.q(), q[i].as_slice(), "{method} sample {i}");
            assert_eq!(c.qd(), qd[i].as_slice(), "{method} sample {i}");
            assert_eq!(c.qdd(), qdd[i].as_slice(), "{method} sample {i}");
            compared += 1;
        }
        assert!(compared * 2 > t, "only {compared} of {t} samples received");
        // The response's waypoints are samples of the same trajectory.
        let count = r.waypoint_count as usize;
        for k in 0..count {
            let i = (k * (t - 1) + (count - 1) / 2) / (count - 1);
            assert_eq!(r.waypoint(k), q[i].as_slice(), "waypoint {k}");
        }
        assert_eq!(r.final_q(), q[t - 1].as_slice());
        let f = |key: &str| exact_number(&out, "metrics", key);
        assert_eq!(r.duration_s, exact_number(&out, "settings", "duration_s"));
        assert_eq!(
            r.rotational_disturbance_rad,
            f("rotational_disturbance_rad")
        );
        assert_eq!(r.peak_wheel_torque_nm, f("peak_wheel_torque_nm"));
        assert_eq!(r.path_length_rad, f("path_length_rad"));
        assert_eq!(r.ee_error_m, f("ee_error_m"));
        assert_eq!(r.duration_auto == 1, duration.is_none());
        if duration.is_none() {
            // `auto` sized the motion by the limits (5 rad/s, 50 rad/s²): not the 1 s guess.
            assert!(
                r.duration_s != 1.0 && r.duration_s > 0.0,
                "{}",
                r.duration_s
            );
        }
        // And `edm plan --via-planner` prints what `edm plan` prints.
        let (c1, text_local, e1) = edm_plan(&p, &args);
        let (c2, text_remote, e2) = edm_plan(&p, &[&args[..], &["--via-planner"]].concat());
        assert_eq!((c1, c2), (Some(0), Some(0)), "{e1}\n{e2}");
        assert_eq!(text_local, text_remote);
    }
    drop(io);
    drop(node);
    p.process(planner).signal(libc::SIGTERM);
    assert_eq!(p.process(planner).wait(10 * SECOND), Some(0));
    assert!(p.leftovers().is_empty(), "left: {:?}", p.leftovers());
}

fn attitude_error(s: &SimState) -> f64 {
    let [w, x, y, z] = s.attitude_wxyz;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).angle()
}

/// Flies `args` (`edm plan … --via-planner --fly`) through a fresh edm-disturbance +
/// free-floating edm-sim and returns the largest and the final spacecraft rotation (rad) and
/// the CLI's JSON document.
fn fly(name: &str, args: &[&str]) -> (f64, f64, Value) {
    let mut p = Pipeline::new(name);
    let node = p.node("test");
    let (planner, io) = start_planner(&mut p, &node);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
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
    std::thread::sleep(SECOND);
    let (code, out, err) = edm_plan(
        &p,
        &[args, &["--via-planner", "--fly", "--format", "json"]].concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    let doc = json(&out);
    // The CLI returns with the response; the stream (2 s) and the simulator's states are
    // watched while they come, until the last command and 0.5 s after it.
    let count = doc["waypoints"]["of_samples"].as_u64().unwrap();
    let last_sequence = doc["stream_first_sequence"].as_u64().unwrap() + count - 1;
    let mut worst = 0.0_f64;
    let mut last: Option<SimState> = None;
    let mut seen = 0usize;
    let mut ended: Option<Instant> = None;
    let start = Instant::now();
    while ended.is_none_or(|t| t.elapsed() < SECOND / 2) {
        assert!(start.elapsed() < 60 * SECOND, "the stream never ended");
        io.commands
            .take_all(|c| {
                if c.sequence == last_sequence {
                    ended = Some(Instant::now());
                }
            })
            .unwrap();
        states
            .take_all(|s| {
                worst = worst.max(attitude_error(s));
                last = Some(*s);
                seen += 1;
            })
            .unwrap();
        std::thread::sleep(Duration::from_micros(200));
    }
    assert!(
        seen as u64 > count / 2,
        "{seen} states seen during {count} commands"
    );
    let last = last.unwrap_or_else(|| panic!("no simulator state; {}", p.process(sim).stderr()));
    // The simulator flew the whole path: its arm ends where the plan ends.
    let end = rows(&doc["waypoints"]["q"]).last().unwrap().clone();
    println!(
        "{name}: {} commands accepted, arm at {:?} (plan ends at {end:?}), largest attitude \
         change {worst:.3e} rad",
        last.commands_accepted,
        &last.q[..3]
    );
    for j in 0..3 {
        assert!(
            (last.q[j] - end[j]).abs() < 1e-6,
            "joint {j}: {} vs {}; sim stderr:\n{}",
            last.q[j],
            end[j],
            p.process(sim).stderr()
        );
    }
    drop((io, states, bus));
    drop(node);
    for i in [planner, svc, sim] {
        p.process(i).signal(libc::SIGTERM);
        let stderr = p.process(i).stderr();
        assert_eq!(p.process(i).wait(10 * SECOND), Some(0), "{stderr}");
    }
    assert!(p.leftovers().is_empty(), "left: {:?}", p.leftovers());
    (worst, attitude_error(&last), doc)
}

#[test]
fn fly_streams_a_zero_disturbance_path_that_turns_the_free_floating_spacecraft_100x_less() {
    let base = [
        "--model",
        MODEL,
        "--from=0.3,1.0,0.8",
        "--duration",
        "2",
        "--profile",
        "minimum-jerk",
    ];
    let (zero, _, doc) = fly(
        "flyzero",
        &[
            &base[..],
            &["--method", "zero-disturbance", "--to-ee=1.5,1.8"],
        ]
        .concat(),
    );
    let end = rows(&doc["waypoints"]["q"]).last().unwrap().clone();
    let to = format!("--to={},{},{}", end[0], end[1], end[2]);
    let (straight, straight_final, _) = fly(
        "flystraight",
        &[&base[..], &["--method", "straight", &to]].concat(),
    );
    // Independently: the attitude the straight line gives a free-floating spacecraft, the
    // chord rule φ = Σ Z2_z(q̄) Δq along q(t) = q0 + (q1 − q0)·s(t/T) (planar: a rotation
    // about z), its largest |φ| matching what the simulator flew.
    let m = edm_testkit::shipped_model(MODEL);
    let mut ws = edm_dynamics::Workspace::new(&m);
    let at = |tau: f64| -> Vec<f64> {
        let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        (0..3).map(|j| Q0[j] + (end[j] - Q0[j]) * s).collect()
    };
    let (mut phi, mut expected) = (0.0_f64, 0.0_f64);
    let steps = 20_000;
    for k in 0..steps {
        let (a, b) = (
            at(k as f64 / steps as f64),
            at((k + 1) as f64 / steps as f64),
        );
        let mid: Vec<f64> = a.iter().zip(&b).map(|(x, y)| 0.5 * (x + y)).collect();
        edm_dynamics::disturbance::disturbance_matrix(&m, &mut ws, &mid).unwrap();
        phi += (0..3).map(|j| ws.z2()[(2, j)] * (b[j] - a[j])).sum::<f64>();
        expected = expected.max(phi.abs());
    }
    println!(
        "free floating: zero-disturbance path {zero:.3e} rad, straight {straight:.3e} rad \
         (chord rule {expected:.3e} rad)"
    );
    assert!(
        (straight - expected).abs() < 0.05 * expected,
        "{straight} vs {expected}"
    );
    assert!(
        (straight_final - phi.abs()).abs() < 0.05 * expected,
        "final {straight_final} vs {}",
        phi.abs()
    );
    assert!(zero * 100.0 <= straight, "{zero} vs {straight}");
}

/// A refusal over IPC carries the whole reason `edm plan` gives locally: the response's note
/// held 256 bytes and cut a 7-DOF refusal mid-sentence, before the direction the straight
/// zero-disturbance motion lost.
#[test]
fn a_refusal_through_the_planner_gives_the_whole_reason_the_cli_gives() {
    let mut p = Pipeline::new("planwhy");
    let node = p.node("test");
    let (_planner, _io) = start_planner_for(&mut p, &node, "arm7_large_spacecraft");
    let args = [
        "--model",
        "arm7_large_spacecraft",
        "--method",
        "zero-disturbance",
        "--from=0.0,0.6,0.0,-1.0,0.0,0.9,0.0",
        "--to-ee=1.2,0.3,0.0",
        "--base",
        "held",
        "--duration",
        "2",
    ];
    let (local_code, _, local) = edm_plan(&p, &args);
    let (remote_code, _, remote) = edm_plan(&p, &[&args[..], &["--via-planner"]].concat());
    assert_eq!(local_code, Some(1), "{local}");
    assert_eq!(remote_code, Some(1), "{remote}");
    let reason = local
        .trim_end()
        .strip_prefix("edm: error: ")
        .unwrap_or_else(|| panic!("{local}"));
    assert!(
        reason.contains("can no longer move it along (") && reason.ends_with("m/rad)"),
        "{reason}"
    );
    assert!(
        remote.contains(&format!("edm-planner: {reason} (not_found)")),
        "the planner's reason differs from the CLI's:\n{remote}\nvs\n{reason}"
    );
}

#[test]
fn the_planner_answers_busy_and_cancel_while_planning_and_stops_at_sigterm() {
    let mut p = Pipeline::new("planbusy");
    let node = p.node("test");
    let (planner, io) = start_planner(&mut p, &node);
    // A hot-spot plan on the three-joint arm searches a 3-D grid: long enough to be asked
    // things while it runs (a debug build takes seconds).
    let long = || {
        let mut r = request(1, PlanMethod::HotSpot, &[1.2, -0.4, 0.9], Some(2.0));
        r.stream = 0;
        r
    };
    let first = io.client.send(long()).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    let mut second = long();
    second.request_id = 2;
    let busy = io.client.call(second, 10 * SECOND).unwrap();
    let done_early = first.try_receive().unwrap();
    if done_early.is_none() {
        assert_eq!(busy.status(), Some(PlanStatus::Busy), "{}", busy.note());
        let mut cancel = PlanRequest::ZERO;
        cancel.request_id = 3;
        cancel.action = PLAN_ACTION_CANCEL;
        let c = io.client.call(cancel, 10 * SECOND).unwrap();
        assert_eq!(c.status(), Some(PlanStatus::Cancelled), "{}", c.note());
        assert!(c.note().contains("request 1"), "{}", c.note());
        let mut answer = None;
        assert!(wait_until(10 * SECOND, || {
            answer = first.try_receive().unwrap();
            answer.is_some()
        }));
        let a = answer.unwrap();
        assert_eq!(a.status(), Some(PlanStatus::Cancelled), "{}", a.note());
    } else {
        println!("the plan finished before the second request: busy not exercised");
    }
    // SIGTERM while a plan runs: the process exits 0 without waiting for the plan, and the
    // plan is answered `cancelled`.
    let mut third = long();
    third.request_id = 4;
    // Wait until the worker has finished the cancelled plan, so that this one is taken.
    let mut pending = None;
    assert!(wait_until(60 * SECOND, || {
        let call = io.client.send(third).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        match call.try_receive().unwrap() {
            Some(r) if r.status() == Some(PlanStatus::Busy) => false,
            Some(r) => panic!("answered before it could be planned: {}", r.note()),
            None => {
                pending = Some(call);
                true
            }
        }
    }));
    let sent = Instant::now();
    p.process(planner).signal(libc::SIGTERM);
    let code = p.process(planner).wait(10 * SECOND);
    let exit_ms = sent.elapsed().as_secs_f64() * 1e3;
    let stderr = p.process(planner).stderr();
    assert_eq!(code, Some(0), "{stderr}");
    println!("edm-planner exited {exit_ms:.1} ms after SIGTERM while planning");
    let r = pending.unwrap().try_receive().unwrap();
    let r = r.unwrap_or_else(|| panic!("not answered at shutdown; {stderr}"));
    assert_eq!(r.status(), Some(PlanStatus::Cancelled), "{}", r.note());
    assert!(stderr.contains("shutdown cancels the plan"), "{stderr}");
    drop(first);
    drop(io);
    drop(node);
    assert!(p.leftovers().is_empty(), "left: {:?}", p.leftovers());
}
