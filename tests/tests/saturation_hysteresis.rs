//! The saturation monitor's hysteresis through the real `edm-disturbance` binary: a wheel's
//! momentum warning rises through caution, warning, saturated as a held torque fills the
//! rotor, and — the torque reversed — falls back through warning, caution to info, each
//! falling step only once the usage is the hysteresis (0.05) below the threshold it clears.
//! The thresholds are the service's defaults (caution 0.7, warning 0.85, saturated 1.0).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{Health, JointCommand, LimitKind, SaturationWarning, Severity};

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);

/// 500 Hz, three orthogonal wheels of small momentum capacity (0.01 kg·m² × 20 rad/s =
/// 0.2 N·m·s), torque and power far from their limits.
fn config() -> String {
    let mut text = String::from(
        "[loop]\nmode = \"timer\"\nrate_hz = 500.0\nstale_timeout_ms = 150.0\nhealth_rate_hz = 50.0\n\
         event_min_interval_ms = 50.0\nhousekeeping_interval_ms = 5.0\n\
         [limits]\ndefault_acceleration_max = 50.0\n",
    );
    for (name, axis) in [
        ("x", "[1.0, 0.0, 0.0]"),
        ("y", "[0.0, 1.0, 0.0]"),
        ("z", "[0.0, 0.0, 1.0]"),
    ] {
        text.push_str(&format!(
            "[[wheels.wheel]]\nname = \"{name}\"\naxis_b = {axis}\nrotor_inertia_kg_m2 = 0.01\n\
             torque_max_nm = 50.0\npower_max_w = 1e6\nspeed_max_rad_s = 20.0\n"
        ));
    }
    text
}

fn command(seq: u64, qdd: [f64; 3]) -> JointCommand {
    JointCommand::new(seq, edm_os::now_ns(), &[0.2, 0.9, -0.4], &[0.0; 3], &qdd).unwrap()
}

/// Publishes commands with `qdd` every 5 ms until `done(warnings)`; at most 2000 of them.
fn drive(
    commands: &StreamPublisher<JointCommand>,
    warnings_in: &StreamSubscriber<SaturationWarning>,
    warnings: &mut Vec<SaturationWarning>,
    seq: &mut u64,
    qdd: [f64; 3],
    done: impl Fn(&[SaturationWarning]) -> bool,
) -> bool {
    for _ in 0..2000 {
        *seq += 1;
        commands.publish(command(*seq, qdd)).unwrap();
        std::thread::sleep(Duration::from_millis(5));
        warnings_in.take_all(|w| warnings.push(*w)).unwrap();
        if done(warnings) {
            return true;
        }
    }
    false
}

#[test]
fn momentum_warnings_rise_at_the_thresholds_and_fall_only_below_them_by_the_hysteresis() {
    let mut p = Pipeline::new("hysteresis");
    let path = p.settings().root_path().join("service.toml");
    std::fs::write(&path, config()).unwrap();
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--config",
            path.to_str().unwrap(),
            "--prefix",
            &prefix,
        ],
    );
    let node = p.node("test");
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let warnings_in: StreamSubscriber<SaturationWarning> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    assert!(
        wait_until(20 * SECOND, || health.take_latest().unwrap().is_some()),
        "{}",
        p.process(svc).stderr()
    );
    let momentum = LimitKind::Momentum.code();
    let mut warnings = Vec::new();
    let mut seq = 0;
    // Rising: a held joint acceleration needs a held wheel torque, which fills the rotor —
    // slowly enough (about 0.5 % of the capacity per 2 ms cycle; [2, −3, 2.5] rad/s² fills it
    // in a few cycles and jumps over levels) that every level shows.
    let qdd = [0.1, -0.15, 0.125];
    assert!(
        drive(&commands, &warnings_in, &mut warnings, &mut seq, qdd, |w| w
            .iter()
            .any(
                |s| s.kind == momentum && s.severity == Severity::Saturated.code()
            )),
        "no momentum saturation: {warnings:?}"
    );
    let wheel = warnings
        .iter()
        .find(|s| s.kind == momentum && s.severity == Severity::Saturated.code())
        .unwrap()
        .wheel;
    // Falling: the opposite acceleration empties it again, down to info.
    let reversed = qdd.map(|x| -x);
    assert!(
        drive(
            &commands,
            &warnings_in,
            &mut warnings,
            &mut seq,
            reversed,
            |w| w.iter().any(|s| s.wheel == wheel
                && s.kind == momentum
                && s.severity == Severity::Info.code())
        ),
        "the momentum warning never cleared: {warnings:?}"
    );
    let mine: Vec<&SaturationWarning> = warnings
        .iter()
        .filter(|s| s.wheel == wheel && s.kind == momentum)
        .collect();
    for s in &mine {
        println!(
            "wheel {wheel}: severity {} margin {:.4}",
            s.severity, s.margin
        );
    }
    let severities: Vec<u8> = mine.iter().map(|s| s.severity).collect();
    assert_eq!(
        severities,
        [
            Severity::Caution,
            Severity::Warning,
            Severity::Saturated,
            Severity::Warning,
            Severity::Caution,
            Severity::Info
        ]
        .map(Severity::code),
        "rises through each level, then falls through each level"
    );
    // `margin = 1 − usage`. Rising, each level comes as soon as its threshold is crossed:
    // margins at most 0.3, 0.15, 0 (a cycle's fill past them). Falling, each level clears
    // only below its threshold by 0.05: margins above 0.05, 0.2, 0.35 — not just above 0,
    // 0.15, 0.3 as they would without hysteresis (one cycle's change, about 0.5 % of the
    // capacity here, keeps them within 0.05 of the lowered threshold).
    let margins: Vec<f64> = mine.iter().map(|s| s.margin).collect();
    for (k, limit) in [0.3, 0.15, 0.0].iter().enumerate() {
        assert!(
            margins[k] <= limit + 1e-9 && margins[k] > limit - 0.05,
            "rising step {k}: margin {} for threshold margin {limit}",
            margins[k]
        );
    }
    for (k, lowered) in [0.05, 0.2, 0.35].iter().enumerate() {
        let m = margins[3 + k];
        assert!(
            m > lowered - 1e-9 && m < lowered + 0.05,
            "falling step {k}: margin {m}, hysteresis threshold margin {lowered}"
        );
    }
    drop((commands, warnings_in, health, bus));
    drop(node);
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(30 * SECOND), Some(0));
    let left = p.all_files();
    assert!(left.is_empty(), "left: {left:?}");
}
