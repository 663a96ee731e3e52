//! What one cycle does with its inputs, driven in-process.
#![allow(clippy::unwrap_used)]

use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_msgs::{CommandRejection, EventCode, JointCommand, OutputMode, WheelTelemetry};

fn setup() -> (DisturbanceCycle, ServiceConfig) {
    let model = edm_model::builtin::resolve("table2_three_link")
        .unwrap()
        .model;
    let config = ServiceConfig::builtin().unwrap();
    (DisturbanceCycle::new(model, &config, 0).unwrap(), config)
}

fn cmd(seq: u64) -> JointCommand {
    cmd_stamped(seq, seq * 1000)
}

/// Command `seq` stamped `stamp_ns` (the time its sample holds for, on the service's clock).
fn cmd_stamped(seq: u64, stamp_ns: u64) -> JointCommand {
    JointCommand::new(
        seq,
        stamp_ns,
        &[0.3, -0.4, 0.9],
        &[0.2, 0.1, -0.3],
        &[0.5, -1.0, 0.2],
    )
    .unwrap()
}

#[test]
fn the_report_is_the_kernels_result_for_the_newest_accepted_command() {
    let (mut cycle, _) = setup();
    cycle.offer_command(&cmd(1), 1_000_000);
    cycle.offer_command(&cmd(2), 1_000_000);
    let out = cycle.step(1_000_000);
    assert!(out.report_fresh);
    assert_eq!(out.mode, OutputMode::Feedforward);
    let r = *cycle.report();
    assert_eq!(r.command_sequence, 2);
    let c = cmd(2);
    let mut ws = Workspace::new(cycle.model());
    evaluate(
        cycle.model(),
        &mut ws,
        JointState {
            q: c.q(),
            qd: c.qd(),
            qdd: c.qdd(),
        },
    )
    .unwrap();
    for axis in 0..3 {
        for j in 0..3 {
            assert_eq!(r.z2[axis][j], ws.z2()[(axis, j)]);
        }
    }
    assert_eq!(r.singular_values(), ws.singular_values());
    assert_eq!(r.nullity as usize, ws.nullity());
    assert_eq!(r.wheel_torque_b_nm, <[f64; 3]>::from(*ws.wheel_torque_b()));
    // The wheel command carries G⁺ τ.
    let w = *cycle.wheel_command();
    assert_eq!(w.command_sequence, 2);
    let body: nalgebra::Vector3<f64> = w
        .commanded()
        .iter()
        .zip(edm_wheels_axes())
        .map(|(u, g)| g * *u)
        .sum();
    assert!((body - ws.wheel_torque_b()).norm() < 1e-12 * ws.wheel_torque_b().norm());
}

fn edm_wheels_axes() -> Vec<nalgebra::Vector3<f64>> {
    ServiceConfig::builtin()
        .unwrap()
        .wheels
        .wheels()
        .iter()
        .map(|w| w.axis_b)
        .collect()
}

#[test]
fn commands_go_stale_to_zero_feedforward_and_resume() {
    let (mut cycle, config) = setup();
    let stale = config.loop_settings.stale_timeout_ns;
    // Before any command: the safe output.
    assert_eq!(cycle.step(1_000).mode, OutputMode::SafeZero);
    cycle.offer_command(&cmd_stamped(1, 2_000), 2_000);
    assert_eq!(cycle.step(2_000).mode, OutputMode::Feedforward);
    assert!(cycle.wheel_command().applied().iter().any(|u| *u != 0.0));
    // Held between commands, within the timeout.
    assert_eq!(cycle.step(2_000 + stale / 2).mode, OutputMode::Feedforward);
    cycle.clear_events();
    let out = cycle.step(2_000 + stale + 1);
    assert_eq!(out.mode, OutputMode::SafeZero);
    assert!(cycle.wheel_command().applied().iter().all(|u| *u == 0.0));
    assert!(
        cycle
            .events()
            .iter()
            .any(|e| e.code == EventCode::CommandsStale.code())
    );
    // The same commander resumes: its sequence outlives the pause (1 again is a duplicate,
    // counted), and its next number resumes the output.
    cycle.clear_events();
    cycle.offer_command(&cmd_stamped(1, 3 * stale), 3 * stale);
    assert_eq!(cycle.step(3 * stale).mode, OutputMode::SafeZero);
    let duplicates = |c: &mut DisturbanceCycle| {
        c.health(0).rejected_by_reason[CommandRejection::DuplicateSequence.code() as usize]
    };
    assert_eq!(duplicates(&mut cycle), 1);
    cycle.offer_command(&cmd_stamped(2, 3 * stale + 1), 3 * stale + 1);
    assert_eq!(cycle.step(3 * stale + 1).mode, OutputMode::Feedforward);
    assert!(
        cycle
            .events()
            .iter()
            .any(|e| e.code == EventCode::CommandsResumed.code())
    );
    // Only a commander that leaves frees the numbering: a new one may start again at 1.
    cycle.reset_command_sequence();
    cycle.offer_command(&cmd_stamped(1, 3 * stale + 2), 3 * stale + 2);
    assert_eq!(cycle.step(3 * stale + 2).mode, OutputMode::Feedforward);
    assert_eq!(cycle.report().command_sequence, 1);
    assert_eq!(duplicates(&mut cycle), 1);
    assert_eq!(
        cycle.health(0).rejected_by_reason[CommandRejection::OutOfOrderSequence.code() as usize],
        0
    );
}

#[test]
fn a_command_stamped_longer_ago_than_the_timeout_gives_the_safe_output_however_late_it_came() {
    let (mut cycle, config) = setup();
    let stale = config.loop_settings.stale_timeout_ns;
    assert!(
        config.loop_settings.stale_from_stamp,
        "the built-in default"
    );
    let t = 10 * stale;
    // Received just now, but stamped a timeout and a nanosecond ago (a link or a queue that
    // held it): no feed-forward from it, a stale event carrying its age.
    cycle.offer_command(&cmd_stamped(1, t - stale - 1), t);
    let out = cycle.step(t);
    assert_eq!(out.mode, OutputMode::SafeZero);
    assert!(cycle.wheel_command().torque_b_nm.iter().all(|x| *x == 0.0));
    let stale_event = cycle
        .events()
        .iter()
        .find(|e| e.code == EventCode::CommandsStale.code())
        .copied()
        .expect("a commands_stale event");
    assert_eq!(stale_event.value, (stale + 1) as f64 * 1e-9);
    // The report is still computed (it says what the command would disturb).
    assert!(out.report_fresh);
    // A command stamped exactly a timeout ago is still fresh and resumes the output.
    cycle.clear_events();
    cycle.offer_command(&cmd_stamped(2, t + 5 - stale), t + 5);
    assert_eq!(cycle.step(t + 5).mode, OutputMode::Feedforward);
    assert!(
        cycle
            .events()
            .iter()
            .any(|e| e.code == EventCode::CommandsResumed.code())
    );
    // Held: it goes stale one timeout after its stamp, although it was received later.
    assert_eq!(cycle.step(t + 5).mode, OutputMode::Feedforward);
    assert_eq!(cycle.step(t + 6).mode, OutputMode::SafeZero);
}

#[test]
fn feed_forward_never_comes_from_a_command_stamped_longer_ago_than_the_timeout() {
    // Commands stamped when sent and delivered after a random delay (0 to 2 timeouts), the
    // cycle stepped at random times: every feed-forward output's command stamp is within the
    // timeout of the output's stamp; with stale_from_stamp off, the same run holds some
    // older ones (so this check can fail).
    let run = |from_stamp: bool| {
        let model = edm_model::builtin::resolve("table2_three_link")
            .unwrap()
            .model;
        let mut config = ServiceConfig::builtin().unwrap();
        config.loop_settings.stale_from_stamp = from_stamp;
        let stale = config.loop_settings.stale_timeout_ns;
        let mut cycle = DisturbanceCycle::new(model, &config, 0).unwrap();
        let mut rng = edm_testkit::random::Seeded::new(17);
        let mut below = |n: u64| rng.below(n as usize) as u64;
        let (mut now, mut worst, mut feedforward) = (stale, 0u64, 0u32);
        for seq in 1..=2000u64 {
            let sent = now;
            now += below(stale / 4);
            let delivered = sent + below(2 * stale);
            now = now.max(delivered);
            cycle.offer_command(&cmd_stamped(seq, sent), now);
            for _ in 0..3 {
                if cycle.step(now).mode == OutputMode::Feedforward {
                    let w = cycle.wheel_command();
                    worst = worst.max(w.compute_stamp_ns - w.command_stamp_ns);
                    feedforward += 1;
                }
                now += below(stale / 2);
            }
        }
        (worst, feedforward, stale)
    };
    let (worst, feedforward, stale) = run(true);
    assert!(
        feedforward > 100,
        "the run had feed-forward outputs: {feedforward}"
    );
    assert!(worst <= stale, "feed-forward from a command {worst} ns old");
    let (worst_by_receipt, _, _) = run(false);
    assert!(
        worst_by_receipt > stale,
        "by receipt only, late deliveries give older feed-forward ({worst_by_receipt} ns)"
    );
}

#[test]
fn a_command_whose_computation_overflows_is_counted_in_health() {
    let model = edm_model::builtin::resolve("table2_three_link")
        .unwrap()
        .model;
    let mut config = ServiceConfig::builtin().unwrap();
    config.limits.check_velocity = false;
    let mut cycle = DisturbanceCycle::new(model, &config, 0).unwrap();
    // Finite, within every checked limit, but its rates square to infinity in the kernel.
    let overflow =
        JointCommand::new(1, 0, &[0.3, -0.4, 0.9], &[1e308, 0.0, 0.0], &[0.0; 3]).unwrap();
    let mut failed_events = 0;
    for k in 0..5 {
        let mut c = overflow;
        c.sequence = k + 1;
        cycle.offer_command(&c, 1_000 + k);
        assert_eq!(cycle.step(1_000 + k).mode, OutputMode::SafeZero);
        failed_events += cycle
            .events()
            .iter()
            .filter(|e| e.code == EventCode::ComputeFailed.code())
            .count();
        cycle.clear_events();
    }
    let h = *cycle.health(2_000);
    assert_eq!(h.commands_accepted, 5);
    assert_eq!(h.commands_failed, 5, "every failure counted");
    assert_eq!(failed_events, 1, "while the event is rate-limited");
    // A good command afterwards computes again and is not counted as failed.
    cycle.offer_command(&cmd(6), 3_000);
    assert_eq!(cycle.step(3_000).mode, OutputMode::Feedforward);
    assert_eq!(cycle.health(3_000).commands_failed, 5);
}

#[test]
fn the_wheel_estimate_integrates_torque_and_follows_telemetry() {
    let (mut cycle, config) = setup();
    cycle.offer_command(&cmd(1), 0);
    cycle.step(0);
    let u0 = cycle.wheel_command().applied()[0];
    cycle.step(10_000_000); // 10 ms later, same torque held
    let h = cycle.wheel_command().momentum_nms[0];
    assert!(
        (h - u0 * 0.01).abs() < 1e-15 * u0.abs().max(1.0),
        "{h} vs {}",
        u0 * 0.01
    );
    let mut t = WheelTelemetry::ZERO;
    t.wheel_count = config.wheels.len() as u32;
    t.momentum_nms[0] = 2.5;
    cycle.offer_telemetry(&t);
    cycle.step(20_000_000);
    assert_eq!(
        cycle.wheel_command().momentum_nms[0],
        2.5,
        "the measurement replaces the estimate"
    );
    let j = config.wheels.wheels()[0].rotor_inertia;
    assert_eq!(cycle.wheel_command().speed_rad_s[0], 2.5 / j);
}

/// The loop publishes the report between the two halves of a cycle and reads the telemetry
/// only then; a replay offers the telemetry first and calls `step`. Both must give the same
/// outputs, bit for bit, cycle after cycle (fresh, repeated and stale commands, telemetry
/// now and then), or a recording would not replay.
#[test]
fn telemetry_read_between_the_halves_gives_what_step_gives() {
    let (mut whole, config) = setup();
    let (mut split, _) = setup();
    let mut t = WheelTelemetry::ZERO;
    t.wheel_count = config.wheels.len() as u32;
    let stale = config.loop_settings.stale_timeout_ns;
    let mut now = 1_000_000;
    let bytes = |c: &DisturbanceCycle| {
        let (mut r, w) = (*c.report(), *c.wheel_command());
        // The computation's own clock readings differ between any two runs.
        (r.compute_stamp_ns, r.compute_time_ns) = (0, 0);
        (format!("{r:?}"), format!("{w:?}"), c.warnings().len())
    };
    for k in 0..40u64 {
        // Commands for most cycles, a pause long enough to go stale in the middle.
        if !(15..20).contains(&k) {
            let c = cmd_stamped(k + 1, now);
            whole.offer_command(&c, now);
            split.offer_command(&c, now);
        }
        let telemetry = k % 7 == 3;
        if telemetry {
            t.stamp_ns = now;
            t.momentum_nms[0] = 0.1 * k as f64;
            whole.offer_telemetry(&t);
        }
        let out = whole.step(now);
        let fresh = split.step_report(now);
        if telemetry {
            split.offer_telemetry(&t);
        }
        let mode = split.step_wheels(now);
        assert_eq!((fresh, mode), (out.report_fresh, out.mode), "cycle {k}");
        assert_eq!(bytes(&split), bytes(&whole), "cycle {k}");
        assert_eq!(split.events(), whole.events(), "cycle {k}");
        now += if k == 16 { 2 * stale } else { 1_000_000 };
    }
    assert_eq!(
        format!("{:?}", split.health(now)),
        format!("{:?}", whole.health(now))
    );
}

/// Everything a cycle publishes or counts, printed (`f64`'s `Debug` is the shortest text that
/// reads back to the same bits, so equal texts are equal bits, −0.0 included), but the
/// report's two wall-clock fields, its compute stamp and time.
fn outputs(cycle: &mut DisturbanceCycle, now_ns: u64) -> String {
    let health = format!("{:?}", cycle.health(now_ns));
    let mut report = *cycle.report();
    report.compute_stamp_ns = 0;
    report.compute_time_ns = 0;
    format!(
        "{report:?} {:?} {:?} {:?} {health}",
        cycle.wheel_command(),
        cycle.warnings(),
        cycle.events(),
    )
}

/// `rehearse` between and before the steps (busy-poll's keep-warm) changes nothing that goes
/// out: the same reports, wheel commands, warnings, events and health as a cycle that never
/// rehearses, through accepted, rejected, failing and stale commands, on a 7-joint arm with
/// a null space.
#[test]
fn a_rehearsal_changes_no_output_bit_for_bit() {
    let model = edm_model::builtin::resolve("arm7_large_spacecraft")
        .unwrap()
        .model;
    let n = model.dof();
    let mut config = ServiceConfig::builtin().unwrap();
    config.limits.check_velocity = false;
    let mut plain = DisturbanceCycle::new(model.clone(), &config, 0).unwrap();
    let mut rehearsed = DisturbanceCycle::new(model, &config, 0).unwrap();
    rehearsed.rehearse(); // before any command: nothing to rehearse
    let mut commands: Vec<JointCommand> = (1..40u64)
        .map(|k| {
            let t = k as f64 * 1e-2;
            let q: Vec<f64> = (0..n).map(|j| 0.4 * (t + j as f64).sin()).collect();
            let qd: Vec<f64> = (0..n).map(|j| 0.2 * (2.0 * t + j as f64).cos()).collect();
            let qdd: Vec<f64> = (0..n).map(|j| 0.3 * (t - j as f64).sin()).collect();
            JointCommand::new(k, k * 1_000_000, &q, &qd, &qdd).unwrap()
        })
        .collect();
    // One rejected (out of order), one whose computation overflows (then nothing to rehearse
    // until the next good one).
    commands[10].sequence = 3;
    commands[20].qd[0] = 1e308;
    let mut now = 0;
    for (k, c) in commands.iter().enumerate() {
        now = c.stamp_ns + 50_000;
        for cycle in [&mut plain, &mut rehearsed] {
            cycle.offer_command(c, now);
        }
        // A rehearsal between a new command's arrival and its step re-runs the last
        // computed command, not the waiting one.
        rehearsed.rehearse();
        assert_eq!(
            outputs(&mut plain, now),
            outputs(&mut rehearsed, now),
            "rehearsed before command {k}'s step"
        );
        plain.step(now);
        rehearsed.step(now);
        for _ in 0..3 {
            rehearsed.rehearse();
        }
        assert_eq!(
            outputs(&mut plain, now),
            outputs(&mut rehearsed, now),
            "after command {k}"
        );
        plain.clear_events();
        rehearsed.clear_events();
    }
    // Commands stop: stale cycles, the safe output, rehearsals in between.
    for k in 1..=3u64 {
        let t = now + k * 60_000_000;
        rehearsed.rehearse();
        plain.step(t);
        rehearsed.step(t);
        rehearsed.rehearse();
        assert_eq!(
            outputs(&mut plain, t),
            outputs(&mut rehearsed, t),
            "stale {k}"
        );
    }
    let h = *plain.health(now);
    assert_eq!((h.commands_accepted, h.commands_failed), (38, 1), "{h:?}");
}

/// `keep_warm` rehearses only once `loop.keep_warm_us` has passed since the last step and the
/// last rehearsal, never before a successful computation or with the key at 0.
#[test]
fn keep_warm_rehearses_after_the_idle_time_and_not_before() {
    let (mut cycle, config) = setup();
    let warm = config.loop_settings.keep_warm_ns;
    assert_eq!(warm, 20_000, "the built-in 20 µs");
    assert!(!cycle.keep_warm(1_000_000), "nothing computed yet");
    let t0 = 1_000_000;
    cycle.offer_command(&cmd(1), t0);
    cycle.step(t0);
    let times = [
        (t0 + warm / 2, false),
        (t0 + warm, false),
        (t0 + warm + 1, true),
        (t0 + warm + warm / 2, false), // since the rehearsal, not the step
        (t0 + 2 * warm + 2, true),
    ];
    for (now, expected) in times {
        assert_eq!(
            cycle.keep_warm(now),
            expected,
            "{} ns after the step",
            now - t0
        );
    }
    // A step (here a cycle without a new command) counts as busy too.
    let t1 = t0 + 5 * warm;
    cycle.step(t1);
    assert!(!cycle.keep_warm(t1 + warm / 2));
    assert!(cycle.keep_warm(t1 + warm + 1));

    // Off: never.
    let mut off_config = config.clone();
    off_config.loop_settings.keep_warm_ns = 0;
    let model = cycle.model().clone();
    let mut off = DisturbanceCycle::new(model.clone(), &off_config, 0).unwrap();
    off.offer_command(&cmd(1), t0);
    off.step(t0);
    assert!(!off.keep_warm(t0 + 1_000_000_000));

    // After a failed computation there is nothing to rehearse.
    let mut failing_config = config;
    failing_config.limits.check_velocity = false;
    let mut failing = DisturbanceCycle::new(model, &failing_config, 0).unwrap();
    failing.offer_command(&cmd(1), t0);
    failing.step(t0);
    let overflow =
        JointCommand::new(2, t0, &[0.3, -0.4, 0.9], &[1e308, 0.0, 0.0], &[0.0; 3]).unwrap();
    failing.offer_command(&overflow, t0 + 1);
    assert_eq!(failing.step(t0 + 1).mode, OutputMode::SafeZero);
    assert!(!failing.keep_warm(t0 + 1_000_000));
}

/// The service publishes its report by writing only the parts in use onto a zeroed sample
/// (`DisturbanceReport::write_used_onto_zeroed`): for every built-in model, through random
/// joint states (and so rank changes where the arm has them) and a command at the zero
/// configuration, that is the whole report, bit for bit where `==` compares floats.
#[test]
fn the_used_parts_of_every_report_are_the_whole_report() {
    let mut rng = edm_testkit::random::rng(17);
    for name in edm_model::builtin::names() {
        let model = edm_model::builtin::resolve(name).unwrap().model;
        let n = model.dof();
        let mut config = ServiceConfig::builtin().unwrap();
        config.limits.check_velocity = false;
        config.limits.default_acceleration_max = None;
        let mut cycle = DisturbanceCycle::new(model.clone(), &config, 0).unwrap();
        let mut computed = 0;
        for k in 1..=12u64 {
            let q = if k == 6 {
                vec![0.0; n]
            } else {
                edm_testkit::random::random_q(&model, &mut rng)
            };
            let qd = edm_testkit::random::random_vector(n, &mut rng, 0.5);
            let qdd = edm_testkit::random::random_vector(n, &mut rng, 0.5);
            let now = k * 1_000_000;
            cycle.offer_command(&JointCommand::new(k, now, &q, &qd, &qdd).unwrap(), now);
            if !cycle.step(now).report_fresh {
                continue;
            }
            computed += 1;
            let report = cycle.report();
            let mut written = edm_msgs::DisturbanceReport::ZERO;
            report.write_used_onto_zeroed(&mut written);
            assert!(written == *report, "{name}, command {k}");
        }
        assert_eq!(computed, 12, "{name}: every command computed");
    }
}
