//! `edm demo`, the README's first command, runs the whole pipeline and holds the attitude.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use edm_integration_tests::binary;

#[test]
fn the_demo_runs_the_pipeline_and_the_wheels_hold_the_attitude() {
    // The demo starts these two next to `edm`.
    binary("edm-disturbance");
    binary("edm-sim");
    let child = Command::new(binary("edm"))
        .arg("demo")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The demo's private domain is named after its process id (`edmdemo<pid>_`).
    let domain_prefix = format!("edmdemo{}_", child.id());
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "edm demo failed:\n{stdout}\n{stderr}");
    let value = |label: &str| -> f64 {
        let line = stdout
            .lines()
            .find(|l| l.contains(label))
            .unwrap_or_else(|| panic!("no '{label}' in:\n{stdout}"));
        line.split(':')
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let free = value("free floating");
    let held = value("wheels fed by the service");
    assert!(
        free > 0.1,
        "free floating rotates the spacecraft by tens of degrees: {free}"
    );
    assert!(held < 1e-4, "the wheels hold it: {held}");
    assert!(
        stdout.contains("shared-memory files left after shutdown: 0"),
        "{stdout}"
    );
    // Checked here too, not only by the demo's own count: nothing of its domain in /dev/shm.
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with(&domain_prefix))
        .collect();
    assert!(left.is_empty(), "the demo left {left:?}");
}
