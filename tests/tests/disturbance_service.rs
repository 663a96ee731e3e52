//! The real `edm-disturbance` binary over real shared memory (issue 3's acceptance): each
//! test runs in its own iceoryx2 domain with its own topic prefix.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{IpcNode, StreamSubscriber, list_nodes};
use edm_msgs::{
    CommandRejection, DisturbanceReport, Event, EventCode, Health, JointCommand, LimitKind,
    OutputMode, SaturationWarning, Severity, WheelCommand,
};
use edm_wheels::WheelCluster;
use edm_wheels::limits::limit_wheel;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);

/// Service settings for tests: 500 Hz, 150 ms stale timeout, fast housekeeping and cleanup,
/// and the given wheel cluster (inline `[[wheels.wheel]]` tables).
fn config(wheels: &str) -> String {
    format!(
        "[loop]\nmode = \"timer\"\nrate_hz = 500.0\nstale_timeout_ms = 150.0\nhealth_rate_hz = 50.0\n\
         event_min_interval_ms = 50.0\nhousekeeping_interval_ms = 5.0\ndead_node_cleanup_interval_ms = 50.0\n\
         [limits]\ndefault_acceleration_max = 50.0\n{wheels}"
    )
}

fn wheel(name: &str, axis: [f64; 3], inertia: f64, torque_max: f64, speed_max: f64) -> String {
    format!(
        "[[wheels.wheel]]\nname = \"{name}\"\naxis_b = {axis:?}\nrotor_inertia_kg_m2 = {inertia:?}\n\
         torque_max_nm = {torque_max:?}\npower_max_w = 1e6\nspeed_max_rad_s = {speed_max:?}\n"
    )
}

/// Three orthogonal wheels.
fn orthogonal(inertia: f64, torque_max: f64, speed_max: f64) -> String {
    [
        ("x", [1.0, 0.0, 0.0]),
        ("y", [0.0, 1.0, 0.0]),
        ("z", [0.0, 0.0, 1.0]),
    ]
    .iter()
    .map(|(n, a)| wheel(n, *a, inertia, torque_max, speed_max))
    .collect()
}

fn big_wheels() -> String {
    orthogonal(0.05, 50.0, 5000.0)
}

/// Starts the service with a config; returns its process index.
fn start_service(p: &mut Pipeline, config_text: &str) -> usize {
    let path = p
        .settings()
        .root_path()
        .join(format!("service-{}.toml", p.prefix));
    std::fs::write(&path, config_text).unwrap();
    let prefix = p.prefix.clone();
    p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--config",
            path.to_str().unwrap(),
            "--prefix",
            &prefix,
        ],
    )
}

/// Waits until the service publishes health, i.e. it runs and its streams exist.
fn wait_ready(health: &StreamSubscriber<Health>) -> Health {
    let mut last = None;
    assert!(
        wait_until(30 * SECOND, || {
            last = health.take_latest().unwrap().or(last);
            last.is_some()
        }),
        "the service never published health"
    );
    last.unwrap()
}

fn command(seq: u64, q: [f64; 3], qd: [f64; 3], qdd: [f64; 3]) -> JointCommand {
    JointCommand::new(seq, edm_os::now_ns(), &q, &qd, &qdd).unwrap()
}

/// A smooth, valid command for sequence `k`.
fn smooth(k: u64) -> JointCommand {
    let t = k as f64 * 0.01;
    command(
        k,
        [
            0.4 * t.sin(),
            0.8 - 0.3 * t.cos(),
            -0.5 + 0.2 * (2.0 * t).sin(),
        ],
        [0.4 * t.cos(), 0.3 * t.sin(), 0.4 * (2.0 * t).cos()],
        [-0.4 * t.sin(), 0.3 * t.cos(), -0.8 * (2.0 * t).sin()],
    )
}

fn collect<T: edm_bus::Message>(sub: &StreamSubscriber<T>, into: &mut Vec<T>) {
    sub.take_all(|x| into.push(*x)).unwrap();
}

struct Ports<'n> {
    commands: edm_ipc::StreamPublisher<JointCommand>,
    reports: StreamSubscriber<DisturbanceReport>,
    wheels: StreamSubscriber<WheelCommand>,
    warnings: StreamSubscriber<SaturationWarning>,
    events: StreamSubscriber<Event>,
    health: StreamSubscriber<Health>,
    _bus: Bus<'n>,
}

fn ports<'n>(node: &'n IpcNode, prefix: &str) -> Ports<'n> {
    let bus = Bus::new(node, prefix).unwrap();
    Ports {
        commands: bus.publisher().unwrap(),
        reports: bus.subscriber().unwrap(),
        wheels: bus.subscriber().unwrap(),
        warnings: bus.subscriber().unwrap(),
        events: bus.subscriber().unwrap(),
        health: bus.subscriber().unwrap(),
        _bus: bus,
    }
}

fn no_nan_report(r: &DisturbanceReport) -> bool {
    r.z2.iter()
        .flatten()
        .chain(&r.singular_values)
        .chain(r.null_basis.iter().flatten())
        .chain(&r.omega_b_rad_s)
        .chain(&r.wheel_momentum_b_nms)
        .chain(&r.wheel_torque_b_nm)
        .all(|x| x.is_finite())
}

fn no_nan_wheels(w: &WheelCommand) -> bool {
    w.torque_b_nm
        .iter()
        .chain(&w.commanded_nm)
        .chain(&w.applied_nm)
        .chain(&w.momentum_nms)
        .chain(&w.speed_rad_s)
        .all(|x| x.is_finite())
}

#[test]
fn published_results_equal_the_librarys() {
    let mut p = Pipeline::new("exact");
    let svc = start_service(&mut p, &config(&big_wheels()));
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    wait_ready(&io.health);
    // Reports and wheel commands are latest-value streams (a short queue): read while sending.
    let (mut reports, mut wheels) = (Vec::new(), Vec::new());
    for k in 1..=60 {
        io.commands.publish(smooth(k)).unwrap();
        for _ in 0..4 {
            std::thread::sleep(Duration::from_millis(1));
            collect(&io.reports, &mut reports);
            collect(&io.wheels, &mut wheels);
        }
    }
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.reports, &mut reports);
            collect(&io.wheels, &mut wheels);
            reports.last().is_some_and(|r| r.command_sequence == 60)
        }),
        "the last report never came; service stderr:\n{}",
        p.process(svc).stderr()
    );

    let model = edm_model::builtin::resolve(MODEL).unwrap().model;
    let cluster: WheelCluster =
        edm_disturbance::ServiceConfig::parse(&config(&big_wheels()), "t", None)
            .unwrap()
            .wheels;
    let mut ws = Workspace::new(&model);
    let mut checked = 0;
    let mut bit_exact = 0;
    for r in &reports {
        assert!(no_nan_report(r));
        let c = smooth(r.command_sequence);
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: c.q(),
                qd: c.qd(),
                qdd: c.qdd(),
            },
        )
        .unwrap();
        let scale = ws.z2().amax();
        for axis in 0..3 {
            for j in 0..3 {
                let (got, want) = (r.z2[axis][j], ws.z2()[(axis, j)]);
                assert!((got - want).abs() <= 1e-12 * scale, "Z2 {got} vs {want}");
                bit_exact += usize::from(got == want);
            }
        }
        for (got, want) in r.singular_values().iter().zip(ws.singular_values()) {
            assert!((got - want).abs() <= 1e-12 * scale);
        }
        assert_eq!(r.nullity as usize, ws.nullity());
        assert_eq!(r.rank as usize, ws.rank());
        let tau = ws.wheel_torque_b();
        for a in 0..3 {
            assert!((r.wheel_torque_b_nm[a] - tau[a]).abs() <= 1e-12 * tau.amax());
        }
        // Every wheel command computed from this command: G⁺τ, then the limits at the
        // published speeds.
        let mut expected = [0.0; 3];
        cluster.distribute(tau, &mut expected);
        for w in wheels.iter().filter(|w| {
            w.command_sequence == r.command_sequence
                && w.output_mode == OutputMode::Feedforward.code()
        }) {
            assert!(no_nan_wheels(w));
            for k in 0..3 {
                assert!((w.commanded_nm[k] - expected[k]).abs() <= 1e-12 * tau.amax().max(1e-300));
                let (u, flags) =
                    limit_wheel(&cluster.wheels()[k], w.commanded_nm[k], w.speed_rad_s[k]);
                assert_eq!(w.applied_nm[k], u);
                assert_eq!(w.limit_flags[k], flags.0);
            }
            checked += 1;
        }
    }
    assert!(reports.len() >= 50, "only {} reports", reports.len());
    assert!(
        checked >= 50,
        "only {checked} wheel commands matched a report"
    );
    eprintln!(
        "{} reports, {checked} wheel commands checked; {bit_exact}/{} Z2 entries bit-identical",
        reports.len(),
        9 * reports.len()
    );
}

#[test]
fn bad_inputs_are_rejected_counted_and_never_published() {
    let mut p = Pipeline::new("bad");
    start_service(&mut p, &config(&big_wheels()));
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    let first = wait_ready(&io.health);
    let z = [0.0; 3];
    let mut nan = smooth(2);
    nan.qd[1] = f64::NAN;
    let mut inf = smooth(3);
    inf.qdd[0] = f64::INFINITY;
    let bad: Vec<(JointCommand, CommandRejection)> = vec![
        (nan, CommandRejection::NonFinite),
        (inf, CommandRejection::NonFinite),
        (
            JointCommand::new(4, 0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap(),
            CommandRejection::WrongDof,
        ),
        (
            command(5, [4.0, 0.0, 0.0], z, z),
            CommandRejection::PositionLimit,
        ),
        (
            command(6, z, [0.0, 9.0, 0.0], z),
            CommandRejection::VelocityLimit,
        ),
        (
            command(7, z, z, [0.0, 0.0, 99.0]),
            CommandRejection::AccelerationLimit,
        ),
        (smooth(1), CommandRejection::DuplicateSequence),
        (smooth(0), CommandRejection::OutOfOrderSequence),
    ];
    io.commands.publish(smooth(1)).unwrap();
    std::thread::sleep(Duration::from_millis(20));
    for (cmd, _) in &bad {
        io.commands.publish(*cmd).unwrap();
        std::thread::sleep(Duration::from_millis(3));
    }
    io.commands.publish(smooth(10)).unwrap();
    let (mut reports, mut wheels, mut events) = (Vec::new(), Vec::new(), Vec::new());
    let mut health = first;
    let expected_rejections =
        |reason: CommandRejection| bad.iter().filter(|(_, r)| *r == reason).count() as u64;
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.reports, &mut reports);
            collect(&io.wheels, &mut wheels);
            collect(&io.events, &mut events);
            health = io.health.take_latest().unwrap().unwrap_or(health);
            health.rejected() == bad.len() as u64 && health.commands_accepted == 2
        }),
        "rejections counted: {:?}",
        health.rejected_by_reason
    );
    for reason in CommandRejection::ALL {
        assert_eq!(
            health.rejected_by_reason[reason.code() as usize],
            expected_rejections(*reason),
            "{}",
            reason.name()
        );
    }
    // Keep collecting for a while: the service runs on at its rate, never publishing a NaN.
    std::thread::sleep(Duration::from_millis(400));
    collect(&io.reports, &mut reports);
    collect(&io.wheels, &mut wheels);
    collect(&io.events, &mut events);
    let later = io.health.take_latest().unwrap().unwrap_or(health);
    assert!(reports.iter().all(no_nan_report) && wheels.iter().all(no_nan_wheels));
    assert_eq!(
        reports
            .iter()
            .map(|r| r.command_sequence)
            .collect::<Vec<_>>(),
        vec![1, 10],
        "only the good commands were computed"
    );
    // Rejections were reported as events with their reasons.
    let rejected_reasons: std::collections::BTreeSet<u8> = events
        .iter()
        .filter(|e| e.code == EventCode::CommandRejected.code())
        .map(|e| e.detail)
        .collect();
    let sent_reasons: std::collections::BTreeSet<u8> = bad.iter().map(|(_, r)| r.code()).collect();
    assert_eq!(rejected_reasons, sent_reasons, "{events:?}");
    // It ran on at its configured period (how closely it kept the rate on this machine is a
    // measurement: `edm bench` and the 10 kHz test count every period from the timer).
    assert!(later.cycles > first.cycles, "{first:?} → {later:?}");
    assert!(later.stamp_ns > first.stamp_ns);
    assert_eq!(later.period_ns, 2_000_000);
}

#[test]
fn a_killed_commander_is_reported_and_a_new_one_resumes() {
    killed_commander_reported_and_replaced("commander", &config(&big_wheels()));
}

/// The same in on-command mode, where the loop itself drains the command listener after each
/// cycle (the commander's death notification must still reach the housekeeping).
#[test]
fn on_command_a_killed_commander_is_reported_and_a_new_one_resumes() {
    let text = config(&big_wheels()).replace("mode = \"timer\"", "mode = \"on-command\"");
    assert!(text.contains("on-command"));
    killed_commander_reported_and_replaced("oncmd", &text);
}

fn killed_commander_reported_and_replaced(name: &str, config_text: &str) {
    let mut p = Pipeline::new(name);
    let svc = start_service(&mut p, config_text);
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    wait_ready(&io.health);
    let prefix = p.prefix.clone();
    let args = [
        "command", "--prefix", &prefix, "--model", MODEL, "--demo", "sine", "--rate", "200",
    ];
    let commander = p.spawn("edm", &args);
    let mut reports = Vec::new();
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.reports, &mut reports);
            reports.len() >= 20
        }),
        "no reports from the commander; stderr:\n{}",
        p.process(commander).stderr()
    );
    p.process(commander).signal(libc::SIGKILL);
    p.process(commander).wait(30 * SECOND);
    let mut events = Vec::new();
    let has = |events: &[Event], code: EventCode| events.iter().any(|e| e.code == code.code());
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.events, &mut events);
            has(&events, EventCode::PeerDied) && has(&events, EventCode::CommandsStale)
        }),
        "dead commander not reported: {events:?}"
    );
    assert!(p.process(svc).running(), "the service must keep running");
    let mut health = None;
    assert!(wait_until(30 * SECOND, || {
        health = io.health.take_latest().unwrap().or(health);
        health.is_some_and(|h| h.output_mode == OutputMode::SafeZero.code() && h.stale_cycles > 0)
    }));
    // A new commander (starting again at sequence 1) is accepted.
    let before = reports.len();
    let again = p.spawn("edm", &args);
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.reports, &mut reports);
            collect(&io.events, &mut events);
            reports.len() >= before + 20 && has(&events, EventCode::CommandsResumed)
        }),
        "no resumption; stderr:\n{}",
        p.process(again).stderr()
    );
    let h = io.health.take_latest().unwrap().or(health).unwrap();
    assert_eq!(
        h.rejected_by_reason[CommandRejection::OutOfOrderSequence.code() as usize],
        0
    );
    assert!(h.peers_seen >= 2, "{h:?}");
}

#[test]
fn a_new_service_takes_over_after_the_old_one_was_killed() {
    let mut p = Pipeline::new("restart");
    let cfg = config(&big_wheels());
    let old = start_service(&mut p, &cfg);
    {
        let node = p.node("probe");
        let io = ports(&node, &p.prefix);
        wait_ready(&io.health);
    }
    p.process(old).signal(libc::SIGKILL);
    p.process(old).wait(30 * SECOND);
    let fresh = start_service(&mut p, &cfg);
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    wait_ready(&io.health);
    let mut reports = Vec::new();
    let mut events = Vec::new();
    assert!(
        wait_until(30 * SECOND, || {
            io.commands
                .publish(smooth(reports.len() as u64 + 1))
                .unwrap();
            std::thread::sleep(Duration::from_millis(5));
            collect(&io.reports, &mut reports);
            collect(&io.events, &mut events);
            reports.len() >= 5
        }),
        "the new service does not work; stderr:\n{}",
        p.process(fresh).stderr()
    );
    // It removed what the killed one left behind.
    assert!(
        events
            .iter()
            .any(|e| e.code == EventCode::DeadNodeCleaned.code())
            || p.process(fresh).stderr().contains("dead iceoryx2 node"),
        "no dead-node cleanup reported: {events:?}"
    );
    assert!(
        list_nodes(p.settings())
            .unwrap()
            .iter()
            .all(|n| n.is_alive())
    );
}

#[test]
fn sigterm_exits_zero_and_leaves_no_shared_memory() {
    let mut p = Pipeline::new("sigterm");
    let svc = start_service(&mut p, &config(&big_wheels()));
    assert!(
        wait_until(30 * SECOND, || {
            list_nodes(p.settings())
                .unwrap()
                .iter()
                .any(|n| n.name == "edm-disturbance" && n.is_alive())
        }),
        "service did not start; stderr:\n{}",
        p.process(svc).stderr()
    );
    std::thread::sleep(Duration::from_millis(200));
    assert!(
        !p.all_files().shm.is_empty(),
        "the running service has shared memory"
    );
    p.process(svc).signal(libc::SIGTERM);
    let code = p.process(svc).wait(30 * SECOND);
    assert_eq!(code, Some(0), "stderr:\n{}", p.process(svc).stderr());
    let left = p.all_files();
    assert!(left.shm.is_empty(), "shared memory left: {:?}", left.shm);
    assert!(left.root.is_empty(), "files left: {:?}", left.root);
}

#[test]
fn wheel_limits_clip_name_the_limit_and_warn_before_saturation() {
    // Torque-limited wheels: a large acceleration needs more than they have.
    let mut p = Pipeline::new("torque");
    start_service(&mut p, &config(&orthogonal(0.05, 0.2, 5000.0)));
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    wait_ready(&io.health);
    io.commands
        .publish(command(1, [0.2, 0.9, -0.4], [0.0; 3], [20.0, -30.0, 25.0]))
        .unwrap();
    let (mut wheels, mut warnings) = (Vec::new(), Vec::new());
    assert!(wait_until(30 * SECOND, || {
        collect(&io.wheels, &mut wheels);
        collect(&io.warnings, &mut warnings);
        wheels.iter().any(|w| w.command_sequence == 1) && !warnings.is_empty()
    }));
    let w = wheels.iter().find(|w| w.command_sequence == 1).unwrap();
    let clipped: Vec<usize> = (0..3).filter(|&k| w.commanded_nm[k].abs() > 0.2).collect();
    assert!(
        !clipped.is_empty(),
        "the test command must exceed the torque limit: {:?}",
        w.commanded()
    );
    for &k in &clipped {
        assert_eq!(w.applied_nm[k].abs(), 0.2, "applied at the limit");
        assert!(
            edm_wheels::LimitFlags(w.limit_flags[k]).contains(edm_wheels::LimitFlags::TORQUE),
            "the limit is named"
        );
        assert!(warnings.iter().any(|s| s.wheel as usize == k
            && s.kind == LimitKind::Torque.code()
            && s.severity == Severity::Saturated.code()));
    }

    // Small momentum capacity (0.01 kg·m² × 20 rad/s = 0.2 N·m·s): holding a torque fills it;
    // caution and warning come before saturation, for the same wheel, in that order.
    let mut p = Pipeline::new("momentum");
    start_service(&mut p, &config(&orthogonal(0.01, 50.0, 20.0)));
    let node = p.node("test");
    let io = ports(&node, &p.prefix);
    wait_ready(&io.health);
    let mut warnings = Vec::new();
    for k in 1..=200u64 {
        io.commands
            .publish(command(k, [0.2, 0.9, -0.4], [0.0; 3], [2.0, -3.0, 2.5]))
            .unwrap();
        std::thread::sleep(Duration::from_millis(5));
        collect(&io.warnings, &mut warnings);
        if warnings.iter().any(|s| {
            s.kind == LimitKind::Momentum.code() && s.severity == Severity::Saturated.code()
        }) {
            break;
        }
    }
    let saturated = warnings
        .iter()
        .find(|s| s.kind == LimitKind::Momentum.code() && s.severity == Severity::Saturated.code())
        .unwrap_or_else(|| panic!("no momentum saturation: {warnings:?}"));
    let wheel = saturated.wheel;
    let sequence: Vec<u8> = warnings
        .iter()
        .filter(|s| s.wheel == wheel && s.kind == LimitKind::Momentum.code())
        .map(|s| s.severity)
        .collect();
    assert_eq!(
        sequence,
        vec![
            Severity::Caution.code(),
            Severity::Warning.code(),
            Severity::Saturated.code()
        ],
        "caution, then warning, then saturated"
    );
    let caution = warnings
        .iter()
        .find(|s| s.wheel == wheel && s.kind == LimitKind::Momentum.code())
        .unwrap();
    assert!(
        caution.time_to_saturation_s.is_finite() && caution.time_to_saturation_s > 0.0,
        "a prediction comes with the caution"
    );
    assert!(caution.margin > 0.0 && caution.margin <= 0.3 + 1e-9);
}

#[test]
fn a_real_time_loop_runs_at_sched_fifo_with_locked_memory_or_says_why_not() {
    let mut p = Pipeline::new("rt");
    let text = config(&big_wheels()).replace("[limits]", "realtime_priority = 10\n[limits]");
    let svc = start_service(&mut p, &text);
    let node = p.node("rt-test");
    let health: StreamSubscriber<Health> =
        Bus::new(&node, &p.prefix).unwrap().subscriber().unwrap();
    let mut ready = false;
    assert!(
        wait_until(30 * SECOND, || {
            ready = ready || health.take_latest().unwrap().is_some();
            ready || !p.process(svc).running()
        }),
        "neither running nor stopped"
    );
    // What the service inherits from this process: CAP_SYS_NICE (bit 23 of CapEff) or an
    // RLIMIT_RTPRIO of at least 10. Without either it must refuse; with it, it runs at
    // SCHED_FIFO — unless a container gives its cgroup no real-time budget, which the
    // privileges cannot show (then the refusal must still say what is missing).
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let cap_eff = status
        .lines()
        .find_map(|l| l.strip_prefix("CapEff:"))
        .map(|v| u64::from_str_radix(v.trim(), 16).unwrap())
        .unwrap();
    let mut rtprio = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes one rlimit.
    assert_eq!(
        unsafe { libc::getrlimit(libc::RLIMIT_RTPRIO, &mut rtprio) },
        0
    );
    let privileged = cap_eff & (1 << 23) != 0 || rtprio.rlim_cur >= 10;
    assert!(
        privileged || !ready,
        "the loop ran at a real-time priority without CAP_SYS_NICE or RLIMIT_RTPRIO"
    );
    if ready {
        let pid = p.process(svc).pid();
        // SAFETY: a plain query of another process's scheduling class.
        let policy = unsafe { libc::sched_getscheduler(pid) };
        assert_eq!(policy, libc::SCHED_FIFO, "the loop thread's class");
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
        let locked_kib: u64 = status
            .lines()
            .find_map(|l| l.strip_prefix("VmLck:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap();
        assert!(locked_kib > 0, "memory locked: {status}");
        p.process(svc).signal(libc::SIGTERM);
        assert_eq!(p.process(svc).wait(30 * SECOND), Some(0));
        println!("SCHED_FIFO 10, {locked_kib} kB locked");
    } else {
        let code = p.process(svc).wait(SECOND);
        let err = p.process(svc).stderr();
        assert_ne!(code, Some(0));
        assert!(
            err.contains("CAP_SYS_NICE") || err.contains("CAP_IPC_LOCK"),
            "the refusal says what is missing: {err}"
        );
        println!("refused here (privileged: {privileged}): {err}");
    }

    // Busy polling at a real-time priority is refused before anything runs.
    let cfg = p.settings().root_path().join("busy.toml");
    std::fs::write(&cfg, config(&big_wheels())).unwrap();
    let prefix = format!("{}b", p.prefix);
    let busy = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--config",
            cfg.to_str().unwrap(),
            "--prefix",
            &prefix,
            "--mode",
            "busy-poll",
            "--rt-priority",
            "5",
        ],
    );
    let code = p.process(busy).wait(30 * SECOND);
    assert_eq!(code, Some(1), "{}", p.process(busy).stderr());
    assert!(p.process(busy).stderr().contains("starve"));
}
