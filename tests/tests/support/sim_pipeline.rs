//! Shared set-up of the simulator pipeline tests (`simulator_pipeline.rs`,
//! `simulator_commands.rs`): the maneuver, the commander, lockstep runs and test-side ports.
#![allow(dead_code, unused_imports)] // each test file uses a part of the set-up and its imports

pub use std::f64::consts::PI;
pub use std::path::{Path, PathBuf};
pub use std::time::{Duration, Instant};

pub use edm_bus::Bus;
pub use edm_dynamics::{JointState, Workspace, evaluate};
pub use edm_integration_tests::{Pipeline, wait_until};
pub use edm_ipc::{StreamPublisher, StreamSubscriber};
pub use edm_msgs::{
    CommandRejection, Event, EventCode, Health, JointCommand, OutputMode, SimState, WheelCommand,
    WheelTelemetry,
};
pub use nalgebra::{Quaternion, UnitQuaternion, Vector3};
pub use serde_json::Value;

pub const MODEL: &str = "table2_three_link";
pub const SECOND: Duration = Duration::from_secs(1);
/// The simulator step and the commander's period in lockstep (s).
pub const DT: f64 = 1e-3;

/// Table 2 arm, a sizeable rest-to-rest move of all three joints (rad) with a half-sine
/// velocity profile over `DURATION` s (the simulator library's acceptance maneuver).
pub const FROM: [f64; 3] = [0.3, 0.8, -0.6];
pub const TO: [f64; 3] = [1.6, -0.6, 1.2];
pub const DURATION: f64 = 2.0;
/// Steps of the run: the maneuver and 0.5 s at rest.
pub const STEPS: u64 = 2500;

/// `(q, q̇, q̈)` of the maneuver at `t` (s).
pub fn maneuver(t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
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
pub enum Stream {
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
pub struct Commander {
    pub stream: Stream,
    pub q: [f64; 3],
    pub qd: [f64; 3],
}

impl Commander {
    pub fn new(stream: Stream) -> Commander {
        Commander {
            stream,
            q: FROM,
            qd: [0.0; 3],
        }
    }

    /// The command for step `i` (0-based, `t = i Δt`).
    pub fn command(&mut self, i: u64) -> ([f64; 3], [f64; 3], [f64; 3]) {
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
pub fn attitude_error(s: &SimState) -> f64 {
    let [w, x, y, z] = s.attitude_wxyz;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).angle()
}

pub fn stats_path(p: &Pipeline, name: &str) -> PathBuf {
    p.settings()
        .root_path()
        .join(format!("{name}-{}.json", p.prefix))
}

pub fn read_stats(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Starts `edm-sim` with `extra` arguments after the common ones; returns its index.
pub fn start_sim(p: &mut Pipeline, stats: &Path, extra: &[&str]) -> usize {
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
pub fn wait_state(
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

pub fn collect<T: edm_bus::Message>(sub: &StreamSubscriber<T>, into: &mut Vec<T>) {
    sub.take_all(|x| into.push(*x)).unwrap();
}

pub fn sigterm_and_expect_zero(p: &mut Pipeline, index: usize) {
    p.process(index).signal(libc::SIGTERM);
    let code = p.process(index).wait(30 * SECOND);
    let stderr = p.process(index).stderr();
    assert_eq!(code, Some(0), "{} stderr:\n{stderr}", p.process(index).name);
}

/// Rotor axes (body) and inertias (kg·m²) of the built-in `pyramid4` cluster, written out
/// here from `configs/wheels/pyramid4.toml` (four wheels tilted 54.7° from body z, at 90° in
/// azimuth, 0.05 kg·m² each), not read through the code under test.
pub fn pyramid4_rotors() -> Vec<(Vector3<f64>, f64)> {
    let (s, c) = ((2.0f64 / 3.0).sqrt(), (1.0f64 / 3.0).sqrt());
    [[s, 0.0, c], [0.0, s, c], [-s, 0.0, c], [0.0, -s, c]]
        .iter()
        .map(|a| (Vector3::from(*a), 0.05))
        .collect()
}

/// Total linear momentum (N·s, inertial) and angular momentum about the inertial origin
/// (N·m·s, inertial, rotors included) recomputed from a published state by the testkit's
/// naive body-by-body reference plus the rotors' `Σ J_k Ω_k g_k` — independent of the
/// simulator's own momentum bookkeeping.
pub fn momentum_of_state(
    model: &edm_model::Model,
    s: &SimState,
    rotors: &[(Vector3<f64>, f64)],
) -> (Vector3<f64>, Vector3<f64>) {
    let n = s.dof as usize;
    let w = Vector3::from(s.omega_b_rad_s);
    let motions = edm_testkit::reference::body_motions(
        model,
        &s.q[..n],
        &Vector3::from(s.velocity_b_m_s),
        &w,
        &s.qd[..n],
    );
    let (p_b, mut l_b, _) = edm_testkit::reference::momentum(&motions);
    assert_eq!(s.wheel_count as usize, rotors.len(), "rotors of the run");
    for (k, (g, j)) in rotors.iter().enumerate() {
        l_b += g * (j * s.wheel_speed_rad_s[k]);
    }
    let [qw, qx, qy, qz] = s.attitude_wxyz;
    let rot = UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz));
    let p = rot * p_b;
    (p, rot * l_b + Vector3::from(s.position_n_m).cross(&p))
}

/// What one lockstep run of the maneuver measured.
#[derive(Debug)]
pub struct Run {
    pub max_attitude_error_rad: f64,
    pub final_attitude_error_rad: f64,
    /// Largest `|L(t) − L(0)|`, `|P(t) − P(0)|` over the run (N·m·s, N·s), recomputed from
    /// each published state ([`momentum_of_state`]).
    pub angular_drift: f64,
    pub linear_drift: f64,
    /// Largest `|B q̇|` (angular, linear rows): the arm's momentum, spacecraft held.
    pub angular_scale: f64,
    pub linear_scale: f64,
    /// Largest difference between the published momenta and the recomputed ones.
    pub published_momentum_error: f64,
    pub peak_wheel_momentum: f64,
    pub final_wheel_momentum: f64,
    pub wall_s: f64,
    pub stats: Value,
    pub events: Vec<Event>,
}

/// Runs the maneuver through the pipeline in lockstep: this test publishes joint command
/// `k` and waits for the state of step `k`. With `service`, `edm-disturbance --mode
/// on-command` computes the wheel feedforward and `edm-sim` applies it (`sim_args` choose the
/// simulator's control mode).
pub fn lockstep_run(name: &str, stream: Stream, service: bool, sim_args: &[&str]) -> Run {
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
    assert!(wait_until(30 * SECOND, || commands.subscriber_count() >= subscribers));

    let model = edm_model::builtin::resolve(MODEL).unwrap().model;
    let mut ws = Workspace::new(&model);
    let start = Instant::now();
    let mut run = Run {
        max_attitude_error_rad: 0.0,
        final_attitude_error_rad: 0.0,
        angular_drift: 0.0,
        linear_drift: 0.0,
        angular_scale: 0.0,
        linear_scale: 0.0,
        published_momentum_error: 0.0,
        peak_wheel_momentum: 0.0,
        final_wheel_momentum: 0.0,
        wall_s: 0.0,
        stats: Value::Null,
        events: Vec::new(),
    };
    let mut commander = Commander::new(stream);
    let rotors = if sim_args.contains(&"pyramid4") {
        pyramid4_rotors()
    } else {
        Vec::new()
    };
    let mut momentum0 = None;
    for k in 1..=STEPS {
        let (q, qd, qdd) = commander.command(k - 1);
        let cmd = JointCommand::new(k, edm_os::now_ns(), &q, &qd, &qdd).unwrap();
        commands.publish(cmd).unwrap();
        let Some(s) = wait_state(&states, k, 30 * SECOND) else {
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
        let err = attitude_error(&s);
        run.max_attitude_error_rad = run.max_attitude_error_rad.max(err);
        run.final_attitude_error_rad = err;
        let (p_now, l_now) = momentum_of_state(&model, &s, &rotors);
        let (p0, l0) = *momentum0.get_or_insert((p_now, l_now));
        run.angular_drift = run.angular_drift.max((l_now - l0).norm());
        run.linear_drift = run.linear_drift.max((p_now - p0).norm());
        run.published_momentum_error = run
            .published_momentum_error
            .max((Vector3::from(s.angular_momentum_n) - l_now).norm())
            .max((Vector3::from(s.linear_momentum_n) - p_now).norm());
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

pub const WHEELS_FROM_SERVICE: [&str; 8] = [
    "--control",
    "wheels",
    "--feedforward",
    "external",
    "--feedback",
    "off",
    "--wheels",
    "pyramid4",
];

pub fn print_run(what: &str, r: &Run) {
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

/// Test-side ports of one pipeline.
pub struct Io<'n> {
    pub commands: StreamPublisher<JointCommand>,
    pub states: StreamSubscriber<SimState>,
    pub events: StreamSubscriber<Event>,
    pub _bus: Bus<'n>,
}

pub fn io<'n>(node: &'n edm_ipc::IpcNode, prefix: &str) -> Io<'n> {
    let bus = Bus::new(node, prefix).unwrap();
    Io {
        commands: bus.publisher().unwrap(),
        states: bus.subscriber().unwrap(),
        events: bus.subscriber().unwrap(),
        _bus: bus,
    }
}

pub fn rest(seq: u64, q: [f64; 3]) -> JointCommand {
    JointCommand::new(seq, edm_os::now_ns(), &q, &[0.0; 3], &[0.0; 3]).unwrap()
}

/// Waits until an event with `code` and `detail` (and `sequence`, if given) has arrived.
pub fn wait_event(
    events: &StreamSubscriber<Event>,
    seen: &mut Vec<Event>,
    code: EventCode,
    detail: u8,
    sequence: Option<u64>,
) -> bool {
    wait_until(30 * SECOND, || {
        collect(events, seen);
        seen.iter().any(|e| {
            e.code == code.code() && e.detail == detail && sequence.is_none_or(|s| e.sequence == s)
        })
    })
}

/// A wheel command from the test acting as the service.
pub fn wheel_command(seq: u64, applied: &[f64]) -> WheelCommand {
    let mut wc = WheelCommand::ZERO;
    wc.command_sequence = seq;
    wc.wheel_count = applied.len() as u32;
    wc.output_mode = OutputMode::Feedforward.code();
    wc.applied_nm[..applied.len()].copy_from_slice(applied);
    wc.commanded_nm[..applied.len()].copy_from_slice(applied);
    wc
}
