//! `edm bench latency` (issue 13): the real commander against the real `edm-disturbance`
//! and the socket baseline it starts itself. What is checked is what the tool promises —
//! every command answered, the JSON shape, ordered percentiles, a different `--model`
//! refused naming both — never how fast this machine is.
#![allow(clippy::unwrap_used)]

use std::process::{Command, Output};
use std::time::Duration;

use edm_integration_tests::{Pipeline, binary, wait_until};
use serde_json::Value;

fn edm(p: &Pipeline, args: &[&str]) -> Output {
    // `--transport both` starts edm-disturbance from edm's own directory: build it too.
    binary("edm-disturbance");
    Command::new(binary("edm"))
        .args(args)
        .env("EDM_IPC_PREFIX", p.settings().prefix())
        .env("EDM_IPC_ROOT", p.settings().root_path())
        .env("RUST_LOG", "warn")
        .output()
        .unwrap()
}

/// `edm bench latency` with `args` and the settings every test here shares (20 warm-up
/// commands, the table2 model, JSON, and a 20 s timeout: a stalled machine may hold a
/// report for long, and late is not lost); it must succeed, and its JSON is returned.
fn latency_json(p: &Pipeline, args: &[&str]) -> Value {
    let mut all = vec!["bench", "latency"];
    all.extend_from_slice(args);
    all.extend_from_slice(&[
        "--warmup",
        "20",
        "--model",
        "table2_three_link",
        "--format",
        "json",
        "--timeout-ms",
        "20000",
    ]);
    let out = edm(p, &all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn ordered(v: &Value) {
    let keys = ["min", "p50", "p90", "p99", "p999", "max"];
    let xs: Vec<f64> = keys.iter().map(|k| v[*k].as_f64().unwrap()).collect();
    assert!(xs[0] > 0.0, "{v}");
    assert!(
        xs.windows(2).all(|w| w[0] <= w[1]),
        "percentiles out of order: {v}"
    );
}

#[test]
fn both_transports_answer_every_command_and_report_the_documented_shape() {
    let p = Pipeline::new("latency");
    for mode in ["poll", "event"] {
        let v = latency_json(
            &p,
            &[
                "--transport",
                "both",
                "--mode",
                mode,
                "--rate",
                "0",
                "--samples",
                "300",
            ],
        );
        assert_eq!(v["mode"], mode);
        assert_eq!(v["model"], "table2_three_link");
        for t in ["iceoryx2", "uds"] {
            let s = &v[t];
            assert_eq!(s["sent"], 300, "{t}: {s}");
            // One command, one report, waited for (however late): none lost.
            assert_eq!(s["received"], 300, "{t}: {s}");
            ordered(&s["latency_us"]);
            for part in ["to_service", "compute", "back"] {
                ordered(&s["parts_us"][part]);
                // Each part of a sample is at most the sample (the histograms' 3 digits).
                let (part_min, total_max) = (
                    s["parts_us"][part]["min"].as_f64().unwrap(),
                    s["latency_us"]["max"].as_f64().unwrap(),
                );
                assert!(part_min <= total_max * 1.001, "{t} {part}: {s}");
            }
        }
        // Back to back nothing paces, so nothing is split by the pacer's stalls.
        assert!(v["iceoryx2"]["pacing"].is_null(), "{v}");
        let r = &v["ratio_uds_over_iceoryx2"];
        let p50 = v["uds"]["latency_us"]["p50"].as_f64().unwrap()
            / v["iceoryx2"]["latency_us"]["p50"].as_f64().unwrap();
        assert!((r["p50"].as_f64().unwrap() - p50).abs() < 1e-9 * p50, "{r}");
    }
    // Both services were stopped and nothing stays in the domain.
    assert!(p.leftovers().shm.is_empty(), "{:?}", p.leftovers().shm);
}

#[test]
fn a_spinning_pacer_splits_every_sample_by_whether_its_cpu_stalled_before_the_send() {
    let p = Pipeline::new("latency-pacing");
    let v = latency_json(
        &p,
        &[
            "--transport",
            "uds",
            "--mode",
            "poll",
            "--pin",
            "0,1",
            "--rate",
            "2000",
            "--samples",
            "400",
        ],
    );
    let s = &v["uds"];
    assert_eq!(s["received"], 400, "{s}");
    let pacing = &s["pacing"];
    assert_eq!(pacing["stall_threshold_us"].as_f64(), Some(5.0), "{s}");
    let (after, clean) = (&pacing["after_stall"], &pacing["clean"]);
    let count = |c: &Value| c["samples"].as_u64().unwrap();
    // Every received sample is in exactly one class.
    assert_eq!(count(after) + count(clean), 400, "{pacing}");
    for c in [after, clean] {
        if count(c) > 0 {
            ordered(&c["latency_us"]);
            ordered(&c["to_service_us"]);
            // A class's samples are samples of the whole (the histograms' 3 digits).
            let (lo, hi) = (
                c["latency_us"]["min"].as_f64().unwrap(),
                c["latency_us"]["max"].as_f64().unwrap(),
            );
            assert!(
                lo >= s["latency_us"]["min"].as_f64().unwrap() * 0.999,
                "{s}"
            );
            assert!(
                hi <= s["latency_us"]["max"].as_f64().unwrap() * 1.001,
                "{s}"
            );
        }
    }
}

#[test]
fn a_running_service_is_asked_for_its_model_and_a_different_one_is_refused() {
    let mut p = Pipeline::new("latency-model");
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            "table2_three_link",
            "--prefix",
            &prefix,
            "--mode",
            "on-command",
        ],
    );
    let bench = |p: &Pipeline, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "latency",
            "--prefix",
            &prefix,
            "--samples",
            "50",
            "--warmup",
            "5",
            "--rate",
            "0",
            "--format",
            "json",
            "--timeout-ms",
            "20000",
        ];
        args.extend_from_slice(extra);
        edm(p, &args)
    };
    // No --model: the service's is used.
    let out = bench(&p, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "table2_three_link");
    assert_eq!(v["iceoryx2"]["received"], 50);
    assert!(v.get("uds").is_none());
    // A different --model: refused, both named.
    let out = bench(&p, &["--model", "table1_two_link"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("table1_two_link") && err.contains("table2_three_link"),
        "{err}"
    );
    p.process(svc).signal(libc::SIGTERM);
    assert!(wait_until(Duration::from_secs(10), || !p
        .process(svc)
        .running()));
}
