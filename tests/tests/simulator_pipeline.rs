//! The simulator process `edm-sim` over real shared memory, alone and in the pipeline
//! commander → `edm-disturbance` → `edm-sim` (issue 4's end-to-end acceptance). Each test
//! runs in its own iceoryx2 domain with its own topic prefix.
//!
//! `cargo test -p edm-integration-tests --test simulator_pipeline -- --nocapture` prints the
//! numbers.
#![allow(clippy::unwrap_used)]

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{
    CommandRejection, Event, EventCode, Health, JointCommand, OutputMode, SimState, WheelCommand,
    WheelTelemetry,
};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// The simulator step and the commander's period in lockstep (s).
const DT: f64 = 1e-3;

/// Table 2 arm, a sizeable rest-to-rest move of all three joints (rad) with a half-sine
/// velocity profile over `DURATION` s (the simulator library's acceptance maneuver).
const FROM: [f64; 3] = [0.3, 0.8, -0.6];
const TO: [f64; 3] = [1.6, -0.6, 1.2];
const DURATION: f64 = 2.0;
/// Steps of the run: the maneuver and 0.5 s at rest.
const STEPS: u64 = 2500;

/// `(q, q̇, q̈)` of the maneuver at `t` (s).
fn maneuver(t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let (mut q, mut qd, mut qdd) = (TO, [0.0; 3], [0.0; 3]);
    if t < DURATION {
        let (s, c) = (PI * t / DURATION).sin_cos();
        for j in 0..3 {
            let d = TO[j] - FROM[j];
            q[j] = FROM[j] + d * 0.5 * (1.0 - c);
            qd[j] = d * 0.5 * PI / DURATION * s;
            qdd[j] = d * 0.5 * PI * PI / (DURATION * DURATION) * c;
        }
    }
    (q, qd, qdd)
}

/// How the test's commander turns the maneuver into joint commands one step apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stream {
    /// `(q, q̇, q̈)` of the maneuver sampled at `t_k`, as `edm command` and a planner do.
    Sampled,
    /// A C¹ piecewise-constant-acceleration discretisation: `q̈_k` is the maneuver's at the
    /// step's middle and `q_k, q̇_k` are exactly where the previous command's
    /// constant-acceleration motion ends. The simulator's prescribed arm then never snaps
    /// (with `Sampled` each command changes q̇ by O(q⃛ Δt²) at once: an impulsive internal
    /// motion the spacecraft answers, momentum-conserving, which adds up to an attitude error
    /// O(Δt) no finite wheel torque can cancel).
    Consistent,
}

/// Joint commands for `stream`, one per step.
struct Commander {
    stream: Stream,
    q: [f64; 3],
    qd: [f64; 3],
}

impl Commander {
    fn new(stream: Stream) -> Commander {
        Commander {
            stream,
            q: FROM,
            qd: [0.0; 3],
        }
    }

    /// The command for step `i` (0-based, `t = i Δt`).
    fn command(&mut self, i: u64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let t = i as f64 * DT;
        match self.stream {
            Stream::Sampled => maneuver(t),
            Stream::Consistent => {
                let (_, _, qdd) = maneuver(t + 0.5 * DT);
                let out = (self.q, self.qd, qdd);
                for j in 0..3 {
                    self.q[j] += self.qd[j] * DT + 0.5 * qdd[j] * DT * DT;
                    self.qd[j] += qdd[j] * DT;
                }
                out
            }
        }
    }
}

/// Attitude error from the initial (identity) attitude (rad).
fn attitude_error(s: &SimState) -> f64 {
    let [w, x, y, z] = s.attitude_wxyz;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).angle()
}

fn stats_path(p: &Pipeline, name: &str) -> PathBuf {
    p.settings()
        .root_path()
        .join(format!("{name}-{}.json", p.prefix))
}

fn read_stats(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Starts `edm-sim` with `extra` arguments after the common ones; returns its index.
fn start_sim(p: &mut Pipeline, stats: &Path, extra: &[&str]) -> usize {
    let prefix = p.prefix.clone();
    let mut args = vec![
        "--model",
        MODEL,
        "--prefix",
        &prefix,
        "--stats-json",
        stats.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    p.spawn("edm-sim", &args)
}

/// Waits for a state with `step ≥ at_least` and returns the newest.
fn wait_state(
    states: &StreamSubscriber<SimState>,
    at_least: u64,
    timeout: Duration,
) -> Option<SimState> {
    let start = Instant::now();
    let mut last: Option<SimState> = None;
    loop {
        if let Some(s) = states.poll_latest().unwrap() {
            last = Some(s);
        }
        if last.is_some_and(|s| s.step >= at_least) {
            return last;
        }
        if start.elapsed() > timeout {
            return None;
        }
        std::thread::sleep(Duration::from_micros(30));
    }
}

fn collect<T: edm_bus::Message>(sub: &StreamSubscriber<T>, into: &mut Vec<T>) {
    sub.take_all(|x| into.push(*x)).unwrap();
}

fn sigterm_and_expect_zero(p: &mut Pipeline, index: usize) {
    p.process(index).signal(libc::SIGTERM);
    let code = p.process(index).wait(10 * SECOND);
    let stderr = p.process(index).stderr();
    assert_eq!(code, Some(0), "{} stderr:\n{stderr}", p.process(index).name);
}

/// What one lockstep run of the maneuver measured.
#[derive(Debug)]
struct Run {
    max_attitude_error_rad: f64,
    final_attitude_error_rad: f64,
    /// Largest `|L(t) − L(0)|`, `|P(t) − P(0)|` over the run (N·m·s, N·s).
    angular_drift: f64,
    linear_drift: f64,
    /// Largest `|B q̇|` (angular, linear rows): the arm's momentum, spacecraft held.
    angular_scale: f64,
    linear_scale: f64,
    peak_wheel_momentum: f64,
    final_wheel_momentum: f64,
    wall_s: f64,
    stats: Value,
    events: Vec<Event>,
}

/// Runs the maneuver through the pipeline in lockstep: this test publishes joint command
/// `k` and waits for the state of step `k`. With `service`, `edm-disturbance --mode
/// on-command` computes the wheel feedforward and `edm-sim` applies it (`sim_args` choose the
/// simulator's control mode).
fn lockstep_run(name: &str, stream: Stream, service: bool, sim_args: &[&str]) -> Run {
    let mut p = Pipeline::new(name);
    let stats = stats_path(&p, "sim");
    let node = p.node("commander");
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let events: StreamSubscriber<Event> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
    let svc = service.then(|| {
        p.spawn(
            "edm-disturbance",
            &[
                "--model",
                MODEL,
                "--prefix",
                &prefix,
                "--mode",
                "on-command",
            ],
        )
    });
    let mut args = vec!["--mode", "lockstep"];
    args.extend_from_slice(sim_args);
    let sim = start_sim(&mut p, &stats, &args);

    // Ready: the simulator's initial state, the service's health, both command subscribers.
    let initial = wait_state(&states, 0, 20 * SECOND);
    assert!(
        initial.is_some(),
        "edm-sim never published its initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    if let Some(svc) = svc {
        assert!(
            wait_until(20 * SECOND, || health.take_latest().unwrap().is_some()),
            "the service never published health; stderr:\n{}",
            p.process(svc).stderr()
        );
    }
    let subscribers = 1 + usize::from(service);
    assert!(wait_until(10 * SECOND, || commands.subscriber_count() >= subscribers));

    let model = edm_model::builtin::resolve(MODEL).unwrap().model;
    let mut ws = Workspace::new(&model);
    let start = Instant::now();
    let mut first: Option<SimState> = None;
    let mut run = Run {
        max_attitude_error_rad: 0.0,
        final_attitude_error_rad: 0.0,
        angular_drift: 0.0,
        linear_drift: 0.0,
        angular_scale: 0.0,
        linear_scale: 0.0,
        peak_wheel_momentum: 0.0,
        final_wheel_momentum: 0.0,
        wall_s: 0.0,
        stats: Value::Null,
        events: Vec::new(),
    };
    let mut commander = Commander::new(stream);
    for k in 1..=STEPS {
        let (q, qd, qdd) = commander.command(k - 1);
        let cmd = JointCommand::new(k, edm_os::now_ns(), &q, &qd, &qdd).unwrap();
        commands.publish(cmd).unwrap();
        let Some(s) = wait_state(&states, k, 10 * SECOND) else {
            collect(&events, &mut run.events);
            panic!(
                "no state for command {k}; events {:?}\nsim stderr:\n{}",
                run.events,
                p.process(sim).stderr()
            );
        };
        assert_eq!(s.step, k, "lockstep: one step per command");
        assert_eq!(
            (s.commands_accepted, s.command_sequence),
            (k, k),
            "the state names the command it is the result of"
        );
        assert!((s.sim_time_s - k as f64 * DT).abs() < 1e-9);
        assert_eq!(s.lag_ns, 0);
        let s0 = *first.get_or_insert(s);
        let err = attitude_error(&s);
        run.max_attitude_error_rad = run.max_attitude_error_rad.max(err);
        run.final_attitude_error_rad = err;
        let l = Vector3::from(s.angular_momentum_n) - Vector3::from(s0.angular_momentum_n);
        let pl = Vector3::from(s.linear_momentum_n) - Vector3::from(s0.linear_momentum_n);
        run.angular_drift = run.angular_drift.max(l.norm());
        run.linear_drift = run.linear_drift.max(pl.norm());
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: s.q(),
                qd: &s.qd[..3],
                qdd: &[0.0; 3],
            },
        )
        .unwrap();
        let bq = ws.b() * nalgebra::DVector::from_column_slice(&s.qd[..3]);
        run.linear_scale = run.linear_scale.max(bq.rows(0, 3).norm());
        run.angular_scale = run.angular_scale.max(bq.rows(3, 3).norm());
        let h: f64 = s.wheel_momentum_nms[..s.wheel_count as usize]
            .iter()
            .map(|h| h.abs())
            .sum();
        run.peak_wheel_momentum = run.peak_wheel_momentum.max(h);
        run.final_wheel_momentum = h;
    }
    run.wall_s = start.elapsed().as_secs_f64();
    collect(&events, &mut run.events);

    // Shut down: the commander's ports first, then the simulator, then the service — the
    // last process of the domain removes iceoryx2's node counter too.
    drop((commands, states, events, health, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    if let Some(svc) = svc {
        sigterm_and_expect_zero(&mut p, svc);
    }
    let left = p.leftovers();
    assert!(left.is_empty(), "{name}: files left: {left:?}");
    let all = p.all_files();
    assert!(
        all.is_empty(),
        "{name}: node counter or files left: {all:?}"
    );
    run.stats = read_stats(&stats);
    run
}

const WHEELS_FROM_SERVICE: [&str; 8] = [
    "--control",
    "wheels",
    "--feedforward",
    "external",
    "--feedback",
    "off",
    "--wheels",
    "pyramid4",
];

fn print_run(what: &str, r: &Run) {
    println!(
        "{MODEL}, 2 s half-sine {FROM:?} -> {TO:?}, lockstep over shared memory, {what}: max \
         attitude error {:.3e} rad ({:.3} deg), final {:.3e} rad; momentum drift angular \
         {:.2e} N·m·s (arm momentum scale {:.3}, relative {:.2e}), linear {:.2e} N·s (scale \
         {:.3}, relative {:.2e}); peak rotor momentum {:.3} N·m·s, final {:.2e}; {STEPS} steps \
         in {:.2} s wall ({:.0} steps/s); command→state p50 {} ns p99 {} ns",
        r.max_attitude_error_rad,
        r.max_attitude_error_rad.to_degrees(),
        r.final_attitude_error_rad,
        r.angular_drift,
        r.angular_scale,
        r.angular_drift / r.angular_scale,
        r.linear_drift,
        r.linear_scale,
        r.linear_drift / r.linear_scale,
        r.peak_wheel_momentum,
        r.final_wheel_momentum,
        r.wall_s,
        STEPS as f64 / r.wall_s,
        r.stats["command_to_state_ns"]["p50"],
        r.stats["command_to_state_ns"]["p99"],
    );
}

#[test]
fn the_pipeline_holds_the_attitude_with_the_service_feedforward_where_free_floating_drifts() {
    let held = lockstep_run("simwheels", Stream::Consistent, true, &WHEELS_FROM_SERVICE);
    let free = lockstep_run("simfree", Stream::Consistent, true, &["--control", "free"]);
    // The same with the maneuver sampled at each step (what `edm command` sends).
    let sampled = lockstep_run("simsampled", Stream::Sampled, true, &WHEELS_FROM_SERVICE);
    print_run("wheels (service feedforward)", &held);
    print_run("free floating", &free);
    print_run("wheels, sampled commands", &sampled);
    for r in [&held, &sampled] {
        let c = &r.stats["counters"];
        println!("wheels run counters: {c}");
        // Every step used the service's wheel command for its own joint command.
        assert_eq!(c["steps"], STEPS);
        assert_eq!(c["commands_accepted"], STEPS);
        assert_eq!(c["wheel_exact"], STEPS, "{c}");
        assert_eq!(c["wheel_missing"], 0, "{c}");
        assert_eq!(c["clip_episodes"], 0, "{c}");
        // The rotors took the arm's momentum and gave it back (to the O(Δt) impulse error of
        // a torque computed at the step's start and held over it).
        assert!(r.peak_wheel_momentum > 0.1 * r.angular_scale);
        assert!(r.final_wheel_momentum < 5e-3 * r.peak_wheel_momentum);
    }
    // The contrast: free floating drifts by tens of degrees, the wheels hold the attitude.
    assert!(
        free.max_attitude_error_rad > 10f64.to_radians(),
        "free floating drifted only {:e} rad",
        free.max_attitude_error_rad
    );
    assert!(
        held.max_attitude_error_rad < 1e-4,
        "the wheels let the attitude drift by {:e} rad",
        held.max_attitude_error_rad
    );
    assert!(held.max_attitude_error_rad * 1e3 < free.max_attitude_error_rad);
    // Sampled commands are not C¹ along the arm's actual motion: each new command changes
    // q̇ by O(Δt²·q⃛) at once, an impulsive internal motion that the spacecraft and the rotors
    // answer (momentum-conserving) and that no finite wheel torque can cancel. Summed over the
    // maneuver that is O(Δt) — about 1e-3 rad here; still far below free floating.
    assert!(
        sampled.max_attitude_error_rad < 1e-2,
        "sampled commands: {:e} rad",
        sampled.max_attitude_error_rad
    );
    assert!(sampled.max_attitude_error_rad * 100.0 < free.max_attitude_error_rad);
    // The rate jumps conserve momentum; what remains is the sub-tolerance position snaps.
    assert!(
        sampled.angular_drift <= 1e-5 * sampled.angular_scale,
        "sampled: angular drift {:e}",
        sampled.angular_drift
    );
    // Internal torques only: total momentum is conserved to the simulator's level (≤ 1e-9
    // of the arm's momentum) when the prescribed arm does not snap.
    for (what, r) in [("wheels", &held), ("free", &free)] {
        assert!(
            r.angular_drift <= 1e-9 * r.angular_scale,
            "{what}: angular momentum drift {:e} of {:e}",
            r.angular_drift,
            r.angular_scale
        );
        assert!(
            r.linear_drift <= 1e-9 * r.linear_scale,
            "{what}: linear momentum drift {:e} of {:e}",
            r.linear_drift,
            r.linear_scale
        );
    }
    // Sampled commands: each snap of the joint rates is an unbalanced impulse (see
    // `Stream::Consistent`); bounded, first order in the step.
    assert!(sampled.angular_drift < 1e-2 * sampled.angular_scale);
    for r in [&held, &free, &sampled] {
        assert!(
            !r.events
                .iter()
                .any(|e| e.code == EventCode::CommandRejected.code()),
            "{:?}",
            r.events
        );
    }
}

/// Test-side ports of one pipeline.
struct Io<'n> {
    commands: StreamPublisher<JointCommand>,
    states: StreamSubscriber<SimState>,
    events: StreamSubscriber<Event>,
    _bus: Bus<'n>,
}

fn io<'n>(node: &'n edm_ipc::IpcNode, prefix: &str) -> Io<'n> {
    let bus = Bus::new(node, prefix).unwrap();
    Io {
        commands: bus.publisher().unwrap(),
        states: bus.subscriber().unwrap(),
        events: bus.subscriber().unwrap(),
        _bus: bus,
    }
}

fn rest(seq: u64, q: [f64; 3]) -> JointCommand {
    JointCommand::new(seq, edm_os::now_ns(), &q, &[0.0; 3], &[0.0; 3]).unwrap()
}

/// Waits until an event with `code` and `detail` (and `sequence`, if given) has arrived.
fn wait_event(
    events: &StreamSubscriber<Event>,
    seen: &mut Vec<Event>,
    code: EventCode,
    detail: u8,
    sequence: Option<u64>,
) -> bool {
    wait_until(5 * SECOND, || {
        collect(events, seen);
        seen.iter().any(|e| {
            e.code == code.code() && e.detail == detail && sequence.is_none_or(|s| e.sequence == s)
        })
    })
}

#[test]
fn bad_joint_commands_are_rejected_counted_and_reported_without_a_step() {
    let mut p = Pipeline::new("simbad");
    let stats = stats_path(&p, "sim");
    let sim = start_sim(&mut p, &stats, &["--mode", "lockstep", "--control", "free"]);
    let node = p.node("test");
    let io = io(&node, &p.prefix);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "no initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    assert!(wait_until(5 * SECOND, || io.commands.subscriber_count() >= 1));
    io.commands.publish(rest(1, FROM)).unwrap();
    assert_eq!(wait_state(&io.states, 1, 5 * SECOND).unwrap().step, 1);

    let mut nan = rest(2, FROM);
    nan.qd[1] = f64::NAN;
    let wrong_dof = JointCommand::new(3, 0, &[0.1, 0.2], &[0.0; 2], &[0.0; 2]).unwrap();
    let mut jump = FROM;
    jump[2] += 0.1;
    let bad = [
        (nan, CommandRejection::NonFinite.code()),
        (wrong_dof, CommandRejection::WrongDof.code()),
        (rest(1, FROM), CommandRejection::DuplicateSequence.code()),
        (rest(0, FROM), CommandRejection::OutOfOrderSequence.code()),
        (rest(4, jump), 7), // a prescribed arm cannot jump by 0.1 rad
    ];
    let mut seen = Vec::new();
    for (cmd, detail) in bad {
        io.commands.publish(cmd).unwrap();
        assert!(
            wait_event(
                &io.events,
                &mut seen,
                EventCode::CommandRejected,
                detail,
                Some(cmd.sequence)
            ),
            "no rejection {detail} for {cmd:?}: {seen:?}"
        );
    }
    assert!(p.process(sim).running());
    // None of them stepped; the next good command does.
    assert!(wait_state(&io.states, 2, Duration::from_millis(100)).is_none());
    io.commands.publish(rest(5, FROM)).unwrap();
    let s = wait_state(&io.states, 2, 5 * SECOND).unwrap();
    assert_eq!((s.step, s.q()), (2, &FROM[..]));

    drop(io);
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    let c = &read_stats(&stats)["counters"];
    assert_eq!(c["steps"], 2);
    assert_eq!(c["commands_received"], 7);
    assert_eq!(
        c["rejected_by_reason"],
        serde_json::json!([1, 1, 0, 0, 0, 1, 1, 1])
    );
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

/// A wheel command from the test acting as the service.
fn wheel_command(seq: u64, applied: &[f64]) -> WheelCommand {
    let mut wc = WheelCommand::ZERO;
    wc.command_sequence = seq;
    wc.wheel_count = applied.len() as u32;
    wc.output_mode = OutputMode::Feedforward.code();
    wc.applied_nm[..applied.len()].copy_from_slice(applied);
    wc.commanded_nm[..applied.len()].copy_from_slice(applied);
    wc
}

#[test]
fn lockstep_applies_the_matching_wheel_command_and_times_out_on_a_missing_one() {
    let mut p = Pipeline::new("simwait");
    let stats = stats_path(&p, "sim");
    let node = p.node("fake-service");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let wheels: StreamPublisher<WheelCommand> = bus.publisher().unwrap();
    let telemetry: StreamSubscriber<WheelTelemetry> = bus.subscriber().unwrap();
    let mut args = vec!["--mode", "lockstep", "--wheel-timeout-ms", "150"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "no initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    assert!(wait_until(5 * SECOND, || io.commands.subscriber_count()
        >= 1
        && wheels.subscriber_count() >= 1));
    // pyramid4: rotor inertia 0.05 kg·m²; 0.5 N·m on wheel 0 for one 1 ms step (the
    // spacecraft's reaction adds a few per cent to the relative speed).
    let spin = 0.5 * DT / 0.05;

    // 1: answered at once; the rotor spins up by u Δt / J.
    io.commands.publish(rest(1, FROM)).unwrap();
    std::thread::sleep(Duration::from_millis(20));
    assert!(wait_state(&io.states, 1, Duration::from_millis(1)).is_none());
    wheels
        .publish(wheel_command(1, &[0.5, 0.0, 0.0, 0.0]))
        .unwrap();
    let s1 = wait_state(&io.states, 1, 5 * SECOND).unwrap();
    let w1 = s1.wheel_speed_rad_s[0];
    assert!((w1 - spin).abs() < 5e-2 * spin, "{w1} vs {spin}");
    let mut t = None;
    assert!(wait_until(SECOND, || {
        t = telemetry.take_latest().unwrap().or(t);
        t.is_some_and(|t| t.speed_rad_s[0] == w1)
    }));
    assert_eq!(t.unwrap().momentum_nms[0], s1.wheel_momentum_nms[0]);

    // 2: no answer: after the timeout it steps with zero torque and says so.
    let start = Instant::now();
    io.commands.publish(rest(2, FROM)).unwrap();
    let s2 = wait_state(&io.states, 2, 5 * SECOND).unwrap();
    let waited = start.elapsed();
    assert!(waited >= Duration::from_millis(140), "{waited:?}");
    assert!((s2.wheel_speed_rad_s[0] - w1).abs() < 1e-3 * spin);
    let mut seen = Vec::new();
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::CommandsStale,
        1,
        Some(2)
    ));

    // 3: an answer for three wheels is unusable: zero torque, reported, no waiting.
    io.commands.publish(rest(3, FROM)).unwrap();
    wheels.publish(wheel_command(3, &[0.5, 0.0, 0.0])).unwrap();
    let s3 = wait_state(&io.states, 3, 5 * SECOND).unwrap();
    assert!((s3.wheel_speed_rad_s[0] - w1).abs() < 1e-3 * spin);
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::ComputeFailed,
        2,
        Some(3)
    ));

    // 4: the service answered a later command only (it skipped 4): that one is used.
    io.commands.publish(rest(4, FROM)).unwrap();
    wheels
        .publish(wheel_command(6, &[-0.5, 0.0, 0.0, 0.0]))
        .unwrap();
    let s4 = wait_state(&io.states, 4, 5 * SECOND).unwrap();
    assert!(s4.wheel_speed_rad_s[0].abs() < 1e-2 * spin);

    drop((io, wheels, telemetry, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    let c = &read_stats(&stats)["counters"];
    println!("counters: {c}");
    assert_eq!(c["steps"], 4);
    assert_eq!(c["wheel_exact"], 1);
    assert_eq!(c["wheel_newer"], 1);
    assert_eq!(c["wheel_missing"], 2);
    assert_eq!(c["wheel_unusable"], 1);
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

#[test]
fn a_burst_of_commands_steps_each_once_without_waiting_for_skipped_wheel_commands() {
    let mut p = Pipeline::new("simburst");
    let stats = stats_path(&p, "sim");
    let node = p.node("commander");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--mode",
            "on-command",
        ],
    );
    let mut args = vec!["--mode", "lockstep", "--wheel-timeout-ms", "2000"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(wait_state(&io.states, 0, 20 * SECOND).is_some());
    assert!(
        wait_until(20 * SECOND, || health.take_latest().unwrap().is_some()),
        "{}",
        p.process(svc).stderr()
    );
    assert!(wait_until(5 * SECOND, || io.commands.subscriber_count() >= 2));
    // 20 commands at once, one step apart, as a streaming commander would send them.
    let mut commander = Commander::new(Stream::Consistent);
    let start = Instant::now();
    for k in 1..=20 {
        let (q, qd, qdd) = commander.command(k - 1);
        io.commands
            .publish(JointCommand::new(k, edm_os::now_ns(), &q, &qd, &qdd).unwrap())
            .unwrap();
    }
    let s = wait_state(&io.states, 20, 10 * SECOND);
    let took = start.elapsed();
    assert_eq!(s.map(|s| s.step), Some(20), "{}", p.process(sim).stderr());
    assert!(
        took < Duration::from_millis(1500),
        "{took:?}: it waited for a timeout"
    );
    drop((io, health, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    sigterm_and_expect_zero(&mut p, svc);
    let c = &read_stats(&stats)["counters"];
    println!("burst of 20 in {took:?}: {c}");
    assert_eq!(c["steps"], 20);
    assert_eq!(c["wheel_missing"], 0, "{c}");
    assert_eq!(
        c["wheel_exact"].as_u64().unwrap() + c["wheel_newer"].as_u64().unwrap(),
        20
    );
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

#[test]
fn realtime_without_a_commander_waits_or_runs_free_and_exits_cleanly() {
    let mut p = Pipeline::new("simidle");
    let (waiting_stats, running_stats) = (stats_path(&p, "wait"), stats_path(&p, "run"));
    let node = p.node("monitor");
    let io = io(&node, &p.prefix);
    // Waits for the first command: publishes only its initial state.
    let waiting = start_sim(&mut p, &waiting_stats, &["--mode", "realtime"]);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "{}",
        p.process(waiting).stderr()
    );
    std::thread::sleep(Duration::from_millis(200));
    assert!(wait_state(&io.states, 1, Duration::from_millis(1)).is_none());
    sigterm_and_expect_zero(&mut p, waiting);
    assert_eq!(read_stats(&waiting_stats)["counters"]["steps"], 0);

    // --start now: jets hold a spacecraft that starts tumbling, paced by the wall clock.
    let config = p.settings().root_path().join("tumble.toml");
    std::fs::write(
        &config,
        "[initial]\nangular_velocity_b_rad_s = [0.0, 0.0, 0.05]\n",
    )
    .unwrap();
    let running = start_sim(
        &mut p,
        &running_stats,
        &[
            "--mode",
            "realtime",
            "--start",
            "now",
            "--control",
            "jets",
            "--config",
            config.to_str().unwrap(),
        ],
    );
    let s = wait_state(&io.states, 300, 20 * SECOND).unwrap();
    assert!(s.step >= 300 && s.fuel_rotational_kg > 0.0, "{s:?}");
    drop(io);
    drop(node);
    sigterm_and_expect_zero(&mut p, running);
    let summary = read_stats(&running_stats);
    println!(
        "realtime, jets, no commander: {} steps, real-time factor {}, lag p50 {} ns p99 {} ns, \
         overruns {}",
        summary["counters"]["steps"],
        summary["real_time_factor"],
        summary["lag_ns"]["p50"],
        summary["lag_ns"]["p99"],
        summary["overruns"]
    );
    let rtf = summary["real_time_factor"].as_f64().unwrap();
    assert!(rtf > 0.8 && rtf < 1.01, "real-time factor {rtf}");
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

#[test]
fn realtime_follows_edm_command_through_the_service_and_holds_the_arm_when_it_stops() {
    let mut p = Pipeline::new("simrt");
    let stats = stats_path(&p, "sim");
    let node = p.node("monitor");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
    let svc = p.spawn("edm-disturbance", &["--model", MODEL, "--prefix", &prefix]);
    let mut args = vec!["--mode", "realtime"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(wait_state(&io.states, 0, 20 * SECOND).is_some());
    assert!(wait_until(20 * SECOND, || health
        .take_latest()
        .unwrap()
        .is_some()));
    let cmd = p.spawn(
        "edm",
        &[
            "command",
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--demo",
            "sine",
            "--rate",
            "1000",
            "--duration",
            "1.5",
        ],
    );
    let mut states = Vec::new();
    let finished = wait_until(30 * SECOND, || {
        collect(&io.states, &mut states);
        !p.process(cmd).running()
    });
    assert!(finished && p.process(cmd).wait(SECOND) == Some(0));
    // The arm is held once commands stop (100 ms).
    std::thread::sleep(Duration::from_millis(300));
    collect(&io.states, &mut states);
    let mut seen = Vec::new();
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::CommandsStale,
        0,
        None
    ));
    drop((io, health, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    sigterm_and_expect_zero(&mut p, svc);
    let summary = read_stats(&stats);
    let c = &summary["counters"];
    // While the arm follows the commands. Once they stop the simulator holds the arm at
    // once — an impulsive stop: the spacecraft takes the arm's momentum while the rotors keep
    // theirs and the service, without commands, sends zero torque — so the attitude then
    // drifts, as physics says it must without feedback.
    let moving_states: Vec<&SimState> = states
        .iter()
        .filter(|s| s.qd[..3].iter().any(|v| v.abs() > 1e-9))
        .collect();
    let max_err = moving_states
        .iter()
        .map(|s| attitude_error(s))
        .fold(0.0, f64::max);
    let moving = moving_states.len();
    println!(
        "realtime, edm command --demo sine at 1 kHz through edm-disturbance: {} steps, \
         real-time factor {:.4}, lag p50 {} ns p99 {} ns max {} ns, overruns {}, step p50 {} \
         ns; max attitude error {max_err:.3e} rad; counters {c}",
        c["steps"],
        summary["real_time_factor"].as_f64().unwrap(),
        summary["lag_ns"]["p50"],
        summary["lag_ns"]["p99"],
        summary["lag_ns"]["max"],
        summary["overruns"],
        summary["step_ns"]["p50"],
    );
    let received = c["commands_received"].as_u64().unwrap();
    let accepted = c["commands_accepted"].as_u64().unwrap();
    assert!(received > 1000, "{c}");
    assert!(accepted * 10 >= received * 9, "{c}");
    assert!(c["arm_holds"].as_u64().unwrap() >= 1);
    assert!(moving > 500);
    assert!(max_err < 1e-2, "attitude error {max_err} rad");
    let rtf = summary["real_time_factor"].as_f64().unwrap();
    assert!(rtf > 0.8 && rtf < 1.01, "real-time factor {rtf}");
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}
