//! `edm-record` (issue 11): the real binary over real shared memory. Its writer thread (JSON,
//! zstd, file I/O) runs at `SCHED_IDLE`, read from `/proc` while it records. A burst of joint
//! commands with a 9 KiB report each, sent while this test keeps every CPU busy at normal
//! priority (so the idle-class writer gets next to no CPU time and the spool backs up,
//! while receipt goes on), followed at once by SIGTERM, leaves a valid file with every joint
//! command in order, nothing lost, and the spool drained.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::iceoryx2::prelude::{PortFactory, ServiceName};
use edm_msgs::{DisturbanceReport, JointCommand};
use edm_recording::Recording;

const SECOND: Duration = Duration::from_secs(1);
const COMMANDS: u64 = 3000;
/// `SCHED_IDLE` (`linux/sched.h`).
const SCHED_IDLE: i64 = 5;

/// (name, policy) of every thread of `pid` (`/proc/<pid>/task/<tid>/stat`: `comm` in
/// parentheses, then fields 3…; the policy is field 41).
fn thread_policies(pid: i32) -> Vec<(String, i64)> {
    let mut out = Vec::new();
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for t in tasks.flatten() {
        let Ok(stat) = std::fs::read_to_string(t.path().join("stat")) else {
            continue;
        };
        let (Some(open), Some(close)) = (stat.find('('), stat.rfind(')')) else {
            continue;
        };
        let name = stat[open + 1..close].to_owned();
        // After ") ": field 3 is the first; field 41 is the 39th.
        let policy = stat[close + 2..]
            .split_whitespace()
            .nth(41 - 3)
            .and_then(|p| p.parse().ok())
            .unwrap_or(-1);
        out.push((name, policy));
    }
    out
}

#[test]
fn the_writer_is_idle_class_and_sigterm_drains_the_spool_losing_nothing() {
    let mut p = Pipeline::new("recorder");
    let root = p.settings().root_path().to_path_buf();
    let out = root.join("burst.mcap");
    let prefix = p.prefix.clone();
    let rec = p.spawn(
        "edm-record",
        &[
            "--prefix",
            &prefix,
            "--out",
            out.to_str().unwrap(),
            "--topics",
            "joint_command,disturbance_report",
        ],
    );
    let node = p.node("burst");
    let bus = Bus::new(&node, &prefix).unwrap();
    let commands = bus.publisher::<JointCommand>().unwrap();
    let reports = bus.publisher::<DisturbanceReport>().unwrap();
    assert!(
        wait_until(30 * SECOND, || commands.subscriber_count() >= 1
            && reports.subscriber_count() >= 1),
        "edm-record did not subscribe; stderr:\n{}",
        p.process(rec).stderr()
    );

    // It reads on its own timer through subscribers without listeners: no publish of the
    // pipeline notifies it (this test's publishers have notifiers only).
    for stream in [commands.name(), reports.name()] {
        let listeners = node
            .node()
            .service_builder(&ServiceName::new(stream).unwrap())
            .event()
            .open()
            .unwrap()
            .dynamic_config()
            .number_of_listeners();
        assert_eq!(listeners, 0, "listeners on {stream}");
    }

    // The writer thread ("edm-record-writer", cut to 15 bytes) is SCHED_IDLE; the
    // receiving thread is not.
    let pid = p.process(rec).pid();
    let threads = thread_policies(pid);
    let writer: Vec<_> = threads
        .iter()
        .filter(|(n, _)| n.starts_with("edm-record-writ"))
        .collect();
    assert_eq!(writer.len(), 1, "{threads:?}");
    assert_eq!(writer[0].1, SCHED_IDLE, "{threads:?}");
    let main = threads.iter().find(|(n, _)| n == "edm-record").unwrap();
    assert_ne!(main.1, SCHED_IDLE, "{threads:?}");

    // Every CPU busy at normal priority: the idle-class writer waits, receipt does not.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let cpus = std::thread::available_parallelism().map_or(2, |n| n.get());
    let busy: Vec<_> = (0..cpus)
        .map(|_| {
            let stop = stop.clone();
            std::thread::spawn(move || {
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    std::hint::spin_loop();
                }
            })
        })
        .collect();
    // A burst at ≈ 5 kHz (within what the subscriber queues between two takes), each
    // command with a report, then SIGTERM at once.
    let mut report = DisturbanceReport::ZERO;
    for seq in 1..=COMMANDS {
        let cmd =
            JointCommand::new(seq, edm_os::now_ns(), &[0.1; 7], &[0.0; 7], &[0.0; 7]).unwrap();
        commands.publish(cmd).unwrap();
        report.command_sequence = seq;
        report.compute_stamp_ns = edm_os::now_ns();
        report.z2[0][0] = seq as f64 * 1e-3;
        reports.publish(report).unwrap();
        std::thread::sleep(Duration::from_micros(200));
    }
    // Until every command was taken (not necessarily written) — then stop.
    std::thread::sleep(Duration::from_millis(200));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    for b in busy {
        b.join().unwrap();
    }
    p.process(rec).signal(libc::SIGTERM);
    assert_eq!(
        p.process(rec).wait(120 * SECOND),
        Some(0),
        "{}",
        p.process(rec).stderr()
    );
    let stderr = p.process(rec).stderr();
    println!("{stderr}");

    let recording = Recording::open(&out).unwrap();
    let recorded = recording.typed::<JointCommand>().unwrap();
    let sequences: Vec<u64> = recorded.iter().map(|s| s.value.sequence).collect();
    assert_eq!(
        sequences,
        (1..=COMMANDS).collect::<Vec<_>>(),
        "every joint command, in order\n{stderr}"
    );
    let log_times: Vec<u64> = recorded.iter().map(|s| s.log_time_ns).collect();
    assert!(log_times.windows(2).all(|w| w[0] <= w[1]));
    // The reports that were received are all written (latest-value: the spool never reached
    // half its bound here, so none was dropped).
    let reports_written = recording.typed::<DisturbanceReport>().unwrap().len();
    let line = stderr
        .lines()
        .find(|l| l.trim_start().starts_with("disturbance_report"))
        .unwrap();
    assert!(
        line.contains(&format!("{reports_written} received, 0 dropped")),
        "{line} vs {reports_written} written"
    );
    let line = stderr
        .lines()
        .find(|l| l.trim_start().starts_with("joint_command"))
        .unwrap();
    assert!(
        line.contains(&format!("{COMMANDS} received, 0 dropped")),
        "{line}"
    );
    assert!(
        stderr.contains("writer thread SCHED_IDLE"),
        "the summary names the writer's class\n{stderr}"
    );
    // The writer was held back: at least a third of the 28 MB of reports was spooled at once
    // (so the drain after SIGTERM had that much to write).
    let peak_mb: f64 = stderr
        .split("spool: peak ")
        .nth(1)
        .and_then(|r| r.split(" MB").next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(peak_mb >= 9.0, "spool peak {peak_mb} MB\n{stderr}");
    drop((commands, reports, bus));
    drop(node);
    assert!(p.leftovers().is_empty(), "{:?}", p.leftovers());
}

/// A writer that cannot write (here: the file-size limit of `ulimit -f`, 200 KiB, with
/// `SIGXFSZ` ignored, so a write past it fails with `EFBIG` as on a full disk) ends the
/// recording at once with the writer's error — not a recorder that keeps receiving and
/// reports the samples it can no longer write as lost at the spool's bound.
#[test]
fn a_write_failure_ends_the_recording_with_the_writers_error() {
    let mut p = Pipeline::new("recorder-full");
    let root = p.settings().root_path().to_path_buf();
    let out = root.join("full.mcap");
    let prefix = p.prefix.clone();
    let exe = edm_integration_tests::binary("edm-record");
    let rec = p.spawn_exe(
        "edm-record",
        std::path::Path::new("/bin/sh"),
        &[
            "-c",
            "trap '' XFSZ; ulimit -f 400; exec \"$0\" \"$@\"",
            exe.to_str().unwrap(),
            "--prefix",
            &prefix,
            "--out",
            out.to_str().unwrap(),
            "--topics",
            "disturbance_report",
            "--quiet",
        ],
    );
    let node = p.node("feed");
    let bus = Bus::new(&node, &prefix).unwrap();
    let reports = bus.publisher::<DisturbanceReport>().unwrap();
    assert!(
        wait_until(30 * SECOND, || reports.subscriber_count() >= 1),
        "edm-record did not subscribe; stderr:\n{}",
        p.process(rec).stderr()
    );
    // Reports whose numbers vary, so they do not compress to nothing, until the recorder
    // stops by itself (the limit is reached within the first few hundred).
    let mut report = DisturbanceReport::ZERO;
    let mut seq = 0u64;
    while p.process(rec).running() && seq < 50_000 {
        seq += 1;
        report.command_sequence = seq;
        report.compute_stamp_ns = edm_os::now_ns();
        for (k, row) in report.null_basis.iter_mut().enumerate() {
            row[0] = (seq * 31 + k as u64) as f64 * 1.234_567_89e-3;
        }
        reports.publish(report).unwrap();
        std::thread::sleep(Duration::from_micros(200));
    }
    let code = p.process(rec).wait(30 * SECOND);
    let stderr = p.process(rec).stderr();
    assert!(
        code.is_some_and(|c| c != 0),
        "exit {code:?} after {seq} reports\n{stderr}"
    );
    assert!(
        stderr.contains("File too large"),
        "the writer's own error\n{stderr}"
    );
    assert!(
        !stderr.contains("spool is at its bound"),
        "not reported as losses at the bound\n{stderr}"
    );
    drop((reports, bus));
    drop(node);
    assert!(p.leftovers().is_empty(), "{:?}", p.leftovers());
}
