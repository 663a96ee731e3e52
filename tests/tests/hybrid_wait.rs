//! `edm-disturbance` with `wait = "hybrid"` (issue 13): the real binary, its statistics file
//! read back. What the code promises, not how fast the machine is: one recorded lateness and
//! one sleep/spin split per cycle, every lateness below a period (it is measured from the
//! newest deadline; older ones are slips), the margin inside its cap, the counters adding up
//! and the CPU use of the loop thread stated.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::StreamSubscriber;
use edm_msgs::Health;
use serde_json::Value;

const SECOND: Duration = Duration::from_secs(1);
const RATE_HZ: f64 = 2000.0;
const PERIOD_NS: u64 = 500_000;
const SPIN_FRACTION: f64 = 0.4;

fn config() -> String {
    format!(
        "[loop]\nmode = \"timer\"\nrate_hz = {RATE_HZ:?}\nwait = \"hybrid\"\n\
         hybrid_quantile = 0.99\nhybrid_max_spin_fraction = {SPIN_FRACTION:?}\n\
         health_rate_hz = 50.0\nhousekeeping_interval_ms = 5.0\n\
         {}",
        ["[1.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]", "[0.0, 0.0, 1.0]"]
            .iter()
            .enumerate()
            .map(|(i, axis)| format!(
                "[[wheels.wheel]]\nname = \"w{i}\"\naxis_b = {axis}\nrotor_inertia_kg_m2 = 0.05\n\
                 torque_max_nm = 50.0\npower_max_w = 1e6\nspeed_max_rad_s = 5000.0\n"
            ))
            .collect::<String>()
    )
}

fn u(v: &Value, path: &str) -> u64 {
    v.pointer(path)
        .and_then(Value::as_u64)
        .unwrap_or_else(|| panic!("{path} missing in {v}"))
}

#[test]
fn the_hybrid_wait_accounts_for_every_cycle() {
    let mut p = Pipeline::new("hybrid");
    let root = p.settings().root_path().to_path_buf();
    let cfg = root.join("hybrid.toml");
    std::fs::write(&cfg, config()).unwrap();
    let stats = root.join("hybrid-stats.json");
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            "table2_three_link",
            "--config",
            cfg.to_str().unwrap(),
            "--prefix",
            &prefix,
            "--stats-json",
            stats.to_str().unwrap(),
        ],
    );
    let node = p.node("hybrid-test");
    let health: StreamSubscriber<Health> =
        Bus::new(&node, &p.prefix).unwrap().subscriber().unwrap();
    // Run until the service has done more cycles than one margin-estimation window (1000
    // wake-ups), so the margin was re-estimated from measured lateness at least once.
    let mut cycles = 0;
    assert!(
        wait_until(60 * SECOND, || {
            if let Some(h) = health.take_latest().unwrap() {
                cycles = h.cycles;
            }
            cycles > 2_500 || !p.process(svc).running()
        }),
        "the service did not run 2 500 cycles; stderr:\n{}",
        p.process(svc).stderr()
    );
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(
        p.process(svc).wait(10 * SECOND),
        Some(0),
        "{}",
        p.process(svc).stderr()
    );
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();

    let cycles = u(&s, "/cycles");
    let slips = u(&s, "/cycle_slips");
    assert!(cycles > 2_500, "{s}");
    assert_eq!(u(&s, "/period_ns"), PERIOD_NS);
    // One lateness and one spin per cycle; one sleep lateness per sleep.
    assert_eq!(u(&s, "/wake_late_ns/count"), cycles);
    assert_eq!(u(&s, "/hybrid/spin_ns/count"), cycles);
    let sleeps = u(&s, "/hybrid/sleeps");
    assert!(sleeps <= cycles);
    assert_eq!(u(&s, "/hybrid/sleep_late_ns/count"), sleeps);
    // Lateness is measured from the newest deadline passed: below one period (3 significant
    // digits of the histogram allowed), whatever the machine did; the rest are slips.
    assert!(
        (u(&s, "/wake_late_ns/max") as f64) < PERIOD_NS as f64 * 1.001,
        "{s}"
    );
    // The margin stays inside its cap; the cap is the configured fraction of the period.
    let cap = u(&s, "/hybrid/max_margin_ns");
    assert_eq!(cap, (PERIOD_NS as f64 * SPIN_FRACTION) as u64);
    assert_eq!(u(&s, "/hybrid/margin_ns/first"), cap, "starts at the cap");
    assert!(u(&s, "/hybrid/margin_ns/min") > 0);
    assert!(u(&s, "/hybrid/margin_ns/max") <= cap);
    // Every slip is blamed on one part of the loop, and only waits that slipped are.
    let cause = |k: &str, f: &str| u(&s, &format!("/hybrid/slips_by_cause/{k}/{f}"));
    let causes = ["overran", "woke_late", "stalled_in_spin"];
    assert_eq!(
        causes.iter().map(|k| cause(k, "slips")).sum::<u64>(),
        slips,
        "{s}"
    );
    for k in causes {
        assert!(cause(k, "waits") <= cause(k, "slips"), "{s}");
    }
    // Counted periods cannot exceed the periods in the loop's wall time.
    let wall = u(&s, "/loop_cpu/wall_ns");
    assert!(cycles + slips <= wall / PERIOD_NS + 1, "{s}");
    // The CPU use is stated and is a fraction of one core (one thread).
    let cpu = u(&s, "/loop_cpu/cpu_ns");
    assert!(cpu > 0 && cpu <= wall, "{s}");
    let fraction = s.pointer("/loop_cpu/fraction").unwrap().as_f64().unwrap();
    assert!((fraction - cpu as f64 / wall as f64).abs() < 1e-9);
    println!(
        "{cycles} cycles, {slips} slips, {sleeps} sleeps, margin {:?}, loop CPU {:.1} %",
        s.pointer("/hybrid/margin_ns").unwrap(),
        100.0 * fraction
    );
}
