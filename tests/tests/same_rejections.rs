//! One definition of a valid joint command (issue 9, item 2): the same bad commands, sent
//! once over real shared memory to `edm-disturbance` and `edm-sim` listening on the same
//! `joint_command` stream, are rejected for the same reasons by both — counted per reason
//! (the service's `Health`, the simulator's run summary) and reported per command (each
//! process's `CommandRejected` event with the reason and the command's sequence). The
//! simulator's own rule after the common checks (a prescribed arm cannot jump) is the one
//! expected difference. One isolated domain and prefix for the test.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{CommandRejection, Event, EventCode, Health, JointCommand, SimState, Source};
use serde_json::Value;

/// Table 2 arm: |q| ≤ 3.14159 rad, |q̇| ≤ 5 rad/s, |q̈| ≤ 50 rad/s² on every joint
/// (configs/models/table2_three_link.toml).
const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// Where the arm rests (rad): every good command holds it here.
const REST: [f64; 3] = [0.3, 0.8, -0.6];
/// Longer than either process's event rate limit (the simulator's is 200 ms), so every
/// rejection's event is published, not folded into a count.
const SPACING: Duration = Duration::from_millis(260);

/// The service with the default `[limits]` (the model's limits, as the simulator's
/// default); a stale timeout longer than the test so the sequence is never reset.
fn service_config() -> String {
    let mut text = String::from(
        "[loop]\nmode = \"timer\"\nrate_hz = 500.0\nstale_timeout_ms = 60000.0\n\
         health_rate_hz = 50.0\nevent_min_interval_ms = 50.0\n",
    );
    for (name, axis) in [("x", [1, 0, 0]), ("y", [0, 1, 0]), ("z", [0, 0, 1])] {
        text += &format!(
            "[[wheels.wheel]]\nname = \"{name}\"\naxis_b = [{}.0, {}.0, {}.0]\n\
             rotor_inertia_kg_m2 = 0.05\ntorque_max_nm = 50.0\npower_max_w = 1e6\n\
             speed_max_rad_s = 5000.0\n",
            axis[0], axis[1], axis[2]
        );
    }
    text
}

fn command(seq: u64, q: [f64; 3], qd: [f64; 3], qdd: [f64; 3]) -> JointCommand {
    JointCommand::new(seq, edm_os::now_ns(), &q, &qd, &qdd).unwrap()
}

fn rest(seq: u64) -> JointCommand {
    command(seq, REST, [0.0; 3], [0.0; 3])
}

/// The bad commands after `rest(1)` was accepted, each with the reason both processes must
/// give. Several break more than one rule: the first check in the one order names it.
fn bad_commands() -> Vec<(JointCommand, CommandRejection)> {
    let z = [0.0; 3];
    let mut far = REST;
    far[0] = 4.0;
    let mut nan = rest(2);
    nan.qd[1] = f64::NAN;
    let mut inf = rest(3);
    inf.qdd[0] = f64::INFINITY;
    let short_nan = JointCommand::new(4, 0, &[f64::NAN, 0.0], &[0.0; 2], &[0.0; 2]).unwrap();
    vec![
        (nan, CommandRejection::NonFinite),
        (inf, CommandRejection::NonFinite),
        (short_nan, CommandRejection::WrongDof),
        (command(5, far, z, z), CommandRejection::PositionLimit),
        (
            command(6, REST, [0.0, 9.0, 0.0], z),
            CommandRejection::VelocityLimit,
        ),
        (
            command(7, REST, z, [0.0, 0.0, 99.0]),
            CommandRejection::AccelerationLimit,
        ),
        (rest(1), CommandRejection::DuplicateSequence),
        (rest(0), CommandRejection::OutOfOrderSequence),
        // Out of order too, but the limits come first.
        (
            command(0, REST, [9.0, 0.0, 0.0], z),
            CommandRejection::VelocityLimit,
        ),
        (
            command(1, far, [9.0; 3], [99.0; 3]),
            CommandRejection::PositionLimit,
        ),
    ]
}

fn collect<T: edm_bus::Message>(sub: &StreamSubscriber<T>, into: &mut Vec<T>) {
    sub.take_all(|x| into.push(*x)).unwrap();
}

fn rejected(events: &[Event], source: Source, reason: CommandRejection, sequence: u64) -> bool {
    events.iter().any(|e| {
        e.source == source.code()
            && e.code == EventCode::CommandRejected.code()
            && e.detail == reason.code()
            && e.sequence == sequence
    })
}

fn stats_path(p: &Pipeline) -> PathBuf {
    p.settings()
        .root_path()
        .join(format!("sim-{}.json", p.prefix))
}

/// Sends the commands to both processes and checks each one's rejection events; returns the
/// service's counts by reason and the bad commands sent.
fn talk(
    p: &mut Pipeline,
    service: usize,
    sim: usize,
) -> (
    [u64; edm_msgs::codes::REJECTION_REASONS],
    Vec<(JointCommand, CommandRejection)>,
) {
    let prefix = p.prefix.clone();
    let node = p.node("test");
    let bus = Bus::new(&node, &prefix).unwrap();
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let events: StreamSubscriber<Event> = bus.subscriber().unwrap();
    let mut last_health = None;
    let mut last_state = None;
    let poll = |h: &mut Option<Health>, s: &mut Option<SimState>| {
        *h = health.take_latest().unwrap().or(*h);
        *s = states.poll_latest().unwrap().or(*s);
    };
    assert!(
        wait_until(20 * SECOND, || {
            poll(&mut last_health, &mut last_state);
            last_health.is_some() && last_state.is_some() && commands.subscriber_count() >= 2
        }),
        "both processes must be up; service:\n{}\nsimulator:\n{}",
        p.process(service).stderr(),
        p.process(sim).stderr()
    );

    // A good command both take (the simulator places its arm and steps once).
    commands.publish(rest(1)).unwrap();
    assert!(wait_until(30 * SECOND, || {
        poll(&mut last_health, &mut last_state);
        last_health.is_some_and(|h| h.commands_accepted == 1)
            && last_state.is_some_and(|s| s.step == 1)
    }));

    let bad = bad_commands();
    let mut seen = Vec::new();
    for (cmd, reason) in &bad {
        commands.publish(*cmd).unwrap();
        for source in [Source::Disturbance, Source::Simulator] {
            assert!(
                wait_until(30 * SECOND, || {
                    collect(&events, &mut seen);
                    rejected(&seen, source, *reason, cmd.sequence)
                }),
                "{} did not reject sequence {} as {}: {seen:?}",
                source.name(),
                cmd.sequence,
                reason.name()
            );
        }
        std::thread::sleep(SPACING);
    }
    // The simulator's own rule, after the common checks: its prescribed arm cannot jump
    // 0.1 rad at once; the service has no such rule and takes the command.
    let mut jump = REST;
    jump[2] += 0.1;
    let jump = command(8, jump, [0.0; 3], [0.0; 3]);
    commands.publish(jump).unwrap();
    assert!(wait_until(30 * SECOND, || {
        collect(&events, &mut seen);
        rejected(&seen, Source::Simulator, CommandRejection::Discontinuous, 8)
    }));
    // And a good one both take again.
    commands.publish(rest(9)).unwrap();
    assert!(wait_until(30 * SECOND, || {
        poll(&mut last_health, &mut last_state);
        last_health.is_some_and(|h| h.commands_accepted == 3)
            && last_state.is_some_and(|s| s.step == 2)
    }));
    let service_counts = last_health.unwrap().rejected_by_reason;
    assert!(
        !seen.iter().any(|e| e.source == Source::Disturbance.code()
            && e.code == EventCode::CommandRejected.code()
            && e.sequence >= 8),
        "the service took 8 and 9: {seen:?}"
    );

    (service_counts, bad)
}

#[test]
fn the_service_and_the_simulator_reject_the_same_commands_for_the_same_reasons() {
    let mut p = Pipeline::new("samerej");
    let config = p
        .settings()
        .root_path()
        .join(format!("service-{}.toml", p.prefix));
    std::fs::write(&config, service_config()).unwrap();
    let stats = stats_path(&p);
    let prefix = p.prefix.clone();
    let service = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--config",
            config.to_str().unwrap(),
            "--prefix",
            &prefix,
        ],
    );
    let sim = p.spawn(
        "edm-sim",
        &[
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--stats-json",
            stats.to_str().unwrap(),
            "--mode",
            "lockstep",
            "--control",
            "free",
        ],
    );
    let (service_counts, bad) = talk(&mut p, service, sim);
    for index in [sim, service] {
        p.process(index).signal(libc::SIGTERM);
        let code = p.process(index).wait(30 * SECOND);
        let name = p.process(index).name.clone();
        assert_eq!(code, Some(0), "{name}:\n{}", p.process(index).stderr());
    }
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let c = &summary["counters"];
    let sim_counts: Vec<u64> = c["rejected_by_reason"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();

    // Expected, counted from the list, and the same in both for every common reason.
    for reason in CommandRejection::ALL {
        let i = usize::from(reason.code());
        let expected = bad.iter().filter(|(_, r)| r == reason).count() as u64;
        match reason {
            CommandRejection::Discontinuous => {
                assert_eq!((service_counts[i], sim_counts[i]), (0, 1));
            }
            _ => assert_eq!(
                (service_counts[i], sim_counts[i]),
                (expected, expected),
                "{} (service, simulator)",
                reason.name()
            ),
        }
    }
    assert_eq!(c["commands_received"], bad.len() as u64 + 3);
    assert_eq!(c["commands_accepted"], 2);
    assert_eq!(c["steps"], 2);
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}
