//! The latency the link adds: command → report, from a commander in domain B to
//! `edm-disturbance` (on-command) in domain A across two `edm-link` over Zenoh on 127.0.0.1
//! and back, against the same commander in domain A (shared memory only). Prints
//! min / p50 / p90 / p99 / max per rate; nothing is asserted on time (BENCHMARKS.md §8).
//!
//! `cargo test --test latency -- --ignored --nocapture` (in services/link); the sample count
//! per rate is EDM_LINK_LATENCY_SAMPLES (default 2000).

#![allow(clippy::unwrap_used)]

use std::net::TcpListener;
use std::path::Path;
use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_msgs::{DisturbanceReport, Health, JointCommand};
use edm_os::now_ns;

const MODEL: &str = "table2_three_link";
const GUARD: Duration = Duration::from_secs(30);
const Q: [f64; 3] = [0.3, 0.8, -0.6];

fn samples() -> usize {
    std::env::var("EDM_LINK_LATENCY_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000)
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

/// Commands at `rate_hz` (one at a time: send, wait for its report, sleep to the next
/// period); returns the latencies (µs) and how many reports did not come.
fn measure(bus: &Bus<'_>, first_sequence: u64, rate_hz: f64, n: usize) -> (Vec<f64>, usize) {
    let publisher = bus.publisher::<JointCommand>().unwrap();
    let reports = bus.subscriber::<DisturbanceReport>().unwrap();
    let zero = [0.0; 3];
    let period_ns = (1e9 / rate_hz) as u64;
    let mut out = Vec::with_capacity(n);
    let mut missing = 0;
    let start = now_ns();
    for i in 0..n {
        let k = first_sequence + i as u64;
        let next = start + i as u64 * period_ns;
        edm_os::sleep_until_ns(next).unwrap();
        let stamp = now_ns();
        publisher
            .publish(JointCommand::new(k, stamp, &Q, &zero, &zero).unwrap())
            .unwrap();
        let deadline = stamp + 100_000_000;
        let mut got = None;
        while got.is_none() && now_ns() < deadline {
            reports
                .poll_all(|r| {
                    if r.command_sequence == k {
                        got = Some(now_ns());
                    }
                })
                .unwrap();
            if got.is_none() {
                std::hint::spin_loop();
            }
        }
        match got {
            Some(t) => out.push((t - stamp) as f64 / 1e3),
            None => missing += 1,
        }
    }
    (out, missing)
}

fn row(what: &str, rate: &str, (mut l, missing): (Vec<f64>, usize), n: usize) -> String {
    l.sort_by(|a, b| a.total_cmp(b));
    format!(
        "| {what} | {rate} | {} / {n} | {:.0} / {:.0} / {:.0} / {:.0} / {:.0} |",
        n - missing,
        l[0],
        percentile(&l, 0.5),
        percentile(&l, 0.9),
        percentile(&l, 0.99),
        l[l.len() - 1]
    )
}

#[test]
#[ignore = "a measurement (BENCHMARKS.md §8): cargo test --test latency -- --ignored --nocapture"]
fn command_to_report_across_the_link_and_back() {
    let n = samples();
    let mut a = Pipeline::new("lat");
    let mut b = Pipeline::new("lat");
    let prefix = a.prefix.clone();
    let listen = format!("tcp/127.0.0.1:{}", free_port());
    let link = Path::new(env!("CARGO_BIN_EXE_edm-link"));
    a.spawn(
        "edm-disturbance",
        &[
            "--prefix",
            &prefix,
            "--model",
            MODEL,
            "--mode",
            "on-command",
        ],
    );
    a.spawn_exe(
        "edm-link",
        link,
        &["--prefix", &prefix, "--listen", &listen],
    );
    b.spawn_exe(
        "edm-link",
        link,
        &["--prefix", &prefix, "--connect", &listen],
    );
    let node_a = a.node("edm-lat-a");
    let node_b = b.node("edm-lat-b");
    let bus_a = Bus::new(&node_a, &prefix).unwrap();
    let bus_b = Bus::new(&node_b, &prefix).unwrap();
    let health_b = bus_b.subscriber::<Health>().unwrap();
    assert!(wait_until(GUARD, || health_b
        .poll_latest()
        .unwrap()
        .is_some()));
    // Let the joint_command bridge settle (both ends discovered each other).
    std::thread::sleep(Duration::from_secs(1));

    let t = Instant::now();
    let mut rows = Vec::new();
    let mut seq = 1;
    for (rate, label) in [(100.0, "100 Hz"), (1000.0, "1 kHz")] {
        // One domain first (the shared-memory baseline, the same harness), then across.
        let local = measure(&bus_a, seq, rate, n);
        seq += n as u64;
        rows.push(row("shared memory (one domain)", label, local, n));
        // A new commander on the far side: the service sees the link's publisher, whose
        // sequence continues.
        let across = measure(&bus_b, seq, rate, n);
        seq += n as u64;
        rows.push(row("across edm-link (B → A → B)", label, across, n));
    }
    println!("| path | rate | received / sent | min / p50 / p90 / p99 / max (µs) |");
    println!("|---|---|---:|---|");
    for r in rows {
        println!("{r}");
    }
    println!("({n} samples per row, {:?})", t.elapsed());
}
