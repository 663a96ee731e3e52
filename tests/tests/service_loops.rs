//! The real `edm-disturbance` binary's other loops: the fixed-rate loop at 10 kHz waiting on
//! its timerfd directly (`wait = "timerfd"`), and busy polling (without a real-time priority,
//! the only way it is allowed) — each validates and answers every command, counts its periods
//! against its own timer, and exits cleanly on SIGTERM / SIGINT. Nothing here depends on how
//! fast the machine is: the checks are counts and the service's own clock, not durations.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{DisturbanceReport, Health, JointCommand};
use serde_json::Value;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// Commands sent, 5 ms apart: the service's 32-command queue then holds 160 ms of them, so
/// it validates every one even when the machine stalls it for a while.
const COMMANDS: u64 = 100;

fn command(k: u64) -> JointCommand {
    let t = k as f64 * 0.005;
    JointCommand::new(
        k,
        edm_os::now_ns(),
        &[0.3 + 0.1 * t, 0.8, -0.4],
        &[0.1, 0.0, 0.0],
        &[0.0; 3],
    )
    .unwrap()
}

/// Starts the service with `[loop]` settings `loop_toml` and `extra` arguments; sends
/// [`COMMANDS`] commands and checks each was validated, accepted and answered; stops it with
/// `signal`; returns its `--stats-json` summary and the last health.
fn run_service(name: &str, loop_toml: &str, extra: &[&str], signal: i32) -> (Value, Health) {
    let mut p = Pipeline::new(name);
    let root = p.settings().root_path().to_path_buf();
    let config = root.join("service.toml");
    // Three orthogonal wheels, far from every limit.
    let mut text =
        format!("[loop]\n{loop_toml}\nstale_timeout_ms = 150.0\nhealth_rate_hz = 50.0\n");
    for (name, axis) in [
        ("x", "[1.0, 0.0, 0.0]"),
        ("y", "[0.0, 1.0, 0.0]"),
        ("z", "[0.0, 0.0, 1.0]"),
    ] {
        text.push_str(&format!(
            "[[wheels.wheel]]\nname = \"{name}\"\naxis_b = {axis}\nrotor_inertia_kg_m2 = 0.05\n\
             torque_max_nm = 50.0\npower_max_w = 1e6\nspeed_max_rad_s = 5000.0\n"
        ));
    }
    std::fs::write(&config, text).unwrap();
    let stats = root.join("stats.json");
    let prefix = p.prefix.clone();
    let mut args = vec![
        "--model",
        MODEL,
        "--config",
        config.to_str().unwrap(),
        "--prefix",
        &prefix,
        "--stats-json",
        stats.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let svc = p.spawn("edm-disturbance", &args);
    let node = p.node("test");
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let reports: StreamSubscriber<DisturbanceReport> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let mut last: Option<Health> = None;
    assert!(
        wait_until(20 * SECOND, || {
            last = health.take_latest().unwrap().or(last);
            last.is_some()
        }),
        "no health; stderr:\n{}",
        p.process(svc).stderr()
    );
    assert!(wait_until(30 * SECOND, || commands.subscriber_count() >= 1));
    let mut seen: Vec<u64> = Vec::new();
    for k in 1..=COMMANDS {
        commands.publish(command(k)).unwrap();
        std::thread::sleep(Duration::from_millis(5));
        reports.take_all(|r| seen.push(r.command_sequence)).unwrap();
    }
    // Every command validated and accepted (the health counts them), the last one answered.
    assert!(
        wait_until(30 * SECOND, || {
            reports.take_all(|r| seen.push(r.command_sequence)).unwrap();
            last = health.take_latest().unwrap().or(last);
            last.is_some_and(|h| h.commands_accepted == COMMANDS) && seen.last() == Some(&COMMANDS)
        }),
        "accepted {:?} of {COMMANDS}, reports up to {:?}",
        last.map(|h| h.commands_accepted),
        seen.last()
    );
    let h = last.unwrap();
    assert_eq!(h.rejected(), 0, "{h:?}");
    // Reports come in command order, each for a command that was sent.
    assert!(seen.windows(2).all(|w| w[1] >= w[0]));
    assert!(seen.iter().all(|s| (1..=COMMANDS).contains(s)));
    drop((commands, reports, health, bus));
    drop(node);
    p.process(svc).signal(signal);
    let code = p.process(svc).wait(20 * SECOND);
    assert_eq!(code, Some(0), "stderr:\n{}", p.process(svc).stderr());
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let left = p.all_files();
    assert!(left.is_empty(), "left: {left:?}");
    (summary, h)
}

#[test]
fn the_10_khz_timerfd_loop_counts_every_period_and_answers_every_command() {
    let (s, h) = run_service(
        "tfd10k",
        "mode = \"timer\"\nrate_hz = 10000.0\nwait = \"timerfd\"",
        &[],
        libc::SIGTERM,
    );
    println!("10 kHz timerfd: {s}");
    assert_eq!(h.period_ns, 100_000);
    assert_eq!(s["period_ns"], 100_000);
    assert_eq!(s["commands_accepted"], COMMANDS);
    assert_eq!(s["commands_rejected"], 0);
    // Every timer expiration is a cycle or a counted slip, and there cannot be more of them
    // than 100 µs periods in the loop's own run time (+1 for the first, at the start).
    let cycles = s["cycles"].as_u64().unwrap();
    let slips = s["cycle_slips"].as_u64().unwrap();
    let periods = s["duration_s"].as_f64().unwrap() / 1e-4;
    assert!(cycles >= 1);
    assert!(
        (cycles + slips) as f64 <= periods + 1.0,
        "{cycles} cycles + {slips} slips in {periods} periods"
    );
    // Each cycle's wake-up was measured against its own deadline.
    assert_eq!(s["wake_late_ns"]["count"], cycles);
}

#[test]
fn busy_polling_answers_every_command_and_stops_on_sigint() {
    let (s, h) = run_service(
        "busy",
        "mode = \"timer\"\nrate_hz = 1000.0",
        &["--mode", "busy-poll"],
        libc::SIGINT,
    );
    println!("busy-poll: {s}");
    assert_eq!(s["commands_accepted"], COMMANDS);
    assert_eq!(s["commands_rejected"], 0);
    // A busy-poll cycle runs when a poll finds new commands and computes the newest: at most
    // one per command (fewer when several arrive between two polls), never without one.
    let cycles = s["cycles"].as_u64().unwrap();
    assert!((1..=COMMANDS).contains(&cycles), "{s}");
    assert_eq!(s["cycle_slips"], 0, "busy polling has no periods to miss");
    assert!(h.cycles >= 1);
}
