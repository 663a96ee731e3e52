//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use edm_ipc::testing::TestDomain;
use edm_ipc::{PlacementDefault, ZeroCopySend};

/// A small latest-value payload.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, PlacementDefault)]
#[repr(C)]
#[type_name("edm.test.Sample.v1")]
pub struct Sample {
    pub seq: u64,
    pub stamp_ns: u64,
    pub value: f64,
}

impl Sample {
    pub fn new(seq: u64) -> Self {
        Self {
            seq,
            stamp_ns: edm_os::now_ns(),
            value: seq as f64 * 0.5,
        }
    }
}

/// A large payload written in place.
#[derive(Debug, Clone, Copy, ZeroCopySend, PlacementDefault)]
#[repr(C)]
#[type_name("edm.test.Large.v1")]
pub struct Large {
    pub seq: u64,
    pub data: [f64; 65536],
}

// SAFETY: an integer and floats: all-zero bytes are a valid value.
unsafe impl edm_ipc::Zeroable for Large {}

/// Env var that turns a re-executed test binary into a child process.
pub const CHILD_ENV: &str = "EDM_IPC_TEST_CHILD";
/// Line a child prints once its ports exist.
pub const READY: &str = "EDM_IPC_CHILD_READY";

/// Re-runs this test binary, executing only the ignored test `entry` in `mode`, inside
/// `domain`.
pub fn spawn_child(
    entry: &str,
    mode: &str,
    domain: &TestDomain,
) -> (Child, BufReader<ChildStdout>) {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            entry,
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, mode)
        .envs(domain.env())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = BufReader::new(child.stdout.take().unwrap());
    (child, stdout)
}

/// Reads the child's stdout until the READY line.
pub fn wait_ready(stdout: &mut BufReader<ChildStdout>) {
    let mut line = String::new();
    loop {
        line.clear();
        let n = stdout.read_line(&mut line).unwrap();
        assert!(n > 0, "child exited before it was ready");
        if line.contains(READY) {
            return;
        }
    }
}

/// Waits for the child to exit (at most `timeout`), killing it on timeout.
pub fn wait_exit(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            panic!("child did not exit within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

pub fn read_stderr(child: &mut Child) -> String {
    use std::io::Read;
    let mut text = String::new();
    if let Some(mut stderr) = child.stderr.take() {
        stderr.read_to_string(&mut text).unwrap();
    }
    text
}

pub fn send_signal(child: &Child, signal: i32) {
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: plain syscall on our own child's pid.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
}

/// Polls `condition` until it holds (at most 30 s: a hang guard, not a speed check).
pub fn eventually(mut condition: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        if condition() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}
