//! `edm bench stalls` (issue 13): the real binary, stopped for a known time while it spins,
//! must report that stall and the slips it forces; bad arguments end in an error naming
//! them. Nothing here depends on how fast or how quiet this machine is: the injected stall
//! is a lower bound the meter must see, whatever else happens.
#![allow(clippy::unwrap_used)]

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use edm_integration_tests::binary;
use serde_json::Value;

#[test]
fn a_stall_injected_by_stopping_the_process_is_measured_and_sets_the_slip_floor() {
    let mut child = Command::new(binary("edm"))
        .args(["bench", "stalls", "--seconds", "1.5", "--cpu", "0"])
        .args(["--rate", "1000,10000", "--format", "json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    // Stop it only once it spins (a loaded machine may start it slowly).
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains("spinning on CPU 0") {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no start line");
    }
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: signalling our own child, which is still running (it spins for 1.5 s).
    assert_eq!(unsafe { libc::kill(pid, libc::SIGSTOP) }, 0);
    std::thread::sleep(Duration::from_millis(60));
    // SAFETY: as above.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGCONT) }, 0);
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{rest}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let max_us = v["stalls_us"]["max"].as_f64().unwrap();
    // At least the 60 ms between the two signals, less the few µs the thread may still run
    // before the stop lands.
    assert!(max_us >= 59_000.0, "the 60 ms stop was not seen: {v}");
    let longest = v["longest"][0]["us"].as_f64().unwrap();
    assert!((longest - max_us).abs() <= 0.001 * max_us, "{v}");
    let at = v["longest"][0]["at_s"].as_f64().unwrap();
    assert!((0.0..1.5).contains(&at), "{v}");
    let over_1ms = &v["over"][2];
    assert_eq!(over_1ms["at_least_us"].as_f64().unwrap(), 1000.0);
    assert!(over_1ms["count"].as_u64().unwrap() >= 1, "{v}");
    assert!(over_1ms["total_ms"].as_f64().unwrap() >= 59.0, "{v}");
    // A stall of g ms holds back at least floor(g) − 1 of a 1 kHz loop's periods and
    // floor(10 g) − 1 of a 10 kHz loop's.
    let rates = v["rates"].as_array().unwrap();
    let slips = |k: usize| rates[k]["min_slips"].as_u64().unwrap() as f64;
    assert_eq!(rates[0]["hz"].as_u64().unwrap(), 1000);
    assert!(slips(0) >= (max_us / 1000.0).floor() - 1.0, "{v}");
    assert!(slips(1) >= (max_us / 100.0).floor() - 1.0, "{v}");
    assert!(slips(1) >= slips(0), "{v}");
    let periods = rates[0]["periods"].as_f64().unwrap();
    assert!((1400.0..=1600.0).contains(&periods), "{v}");
    let percent = rates[0]["min_slip_percent"].as_f64().unwrap();
    assert!((percent - 100.0 * slips(0) / periods).abs() < 1e-9, "{v}");
    // The guest did not run the stopped thread: its CPU time falls short by the stop.
    let ran = v["cpu_time_fraction"].as_f64().unwrap();
    assert!(ran <= 1.0 - 0.05 / 1.5, "{v}");
}

#[test]
fn bad_arguments_are_refused_naming_them() {
    for (args, named) in [
        (vec!["--seconds", "0"], "--seconds"),
        (vec!["--seconds", "nan"], "--seconds"),
        (vec!["--seconds", "1e9"], "--seconds"),
        (vec!["--rate", "0"], "--rate"),
        (vec!["--rate", "2000000"], "--rate"),
        (vec!["--cpu", "100000"], "--cpu"),
        (vec!["--rt-priority", "120"], "--rt-priority"),
    ] {
        let out = Command::new(binary("edm"))
            .args(["bench", "stalls"])
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted");
        assert!(stderr.contains(named), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
