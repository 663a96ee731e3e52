//! `edm sim` end to end: the required keys in the JSON output, and clear errors (exit code
//! 1, never a panic) for bad trajectories and configs.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

/// A scratch directory for this test binary.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("edm-sim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Table 2 arm, 2 s half-sine move sampled every 50 ms.
fn table2_csv() -> PathBuf {
    let mut text = String::from("t,joint1,joint2,joint3\n");
    let (a, b) = ([0.3, 0.8, -0.6], [1.6, -0.6, 1.2]);
    for k in 0..=40 {
        let t = k as f64 * 0.05;
        let s = (1.0 - (std::f64::consts::PI * t / 2.0).cos()) / 2.0;
        let q: Vec<String> = (0..3)
            .map(|j| format!("{}", a[j] + (b[j] - a[j]) * s))
            .collect();
        text.push_str(&format!("{t},{}\n", q.join(",")));
    }
    let path = scratch("table2.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn edm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_edm"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn json_output_has_the_required_keys_and_wheels_hold_the_attitude() {
    let csv = table2_csv();
    let csv = csv.to_str().unwrap();
    let run = |mode: &str| {
        let out = edm(&[
            "sim",
            "--trajectory",
            csv,
            "--mode",
            mode,
            "--format",
            "json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let free = run("free");
    for key in [
        "attitude_quat_wxyz",
        "rotation_vector",
        "position_n",
        "fuel",
        "max_attitude_error_rad",
        "rotational_disturbance_rad",
        "momentum_drift",
        "joint_tracking_error_max",
    ] {
        assert!(free.get(key).is_some(), "missing key {key}");
    }
    for key in ["rotational", "translational", "total"] {
        assert!(free["fuel"][key].is_number(), "fuel.{key}");
    }
    let wheels = run("wheels");
    let jets = run("jets");
    let (f, w) = (
        free["max_attitude_error_rad"].as_f64().unwrap(),
        wheels["max_attitude_error_rad"].as_f64().unwrap(),
    );
    assert!(f > 0.3 && w < 1e-4, "free {f}, wheels {w}");
    assert!(jets["fuel"]["total"].as_f64().unwrap() > 0.0);
    assert!(free["momentum_drift"].as_f64().unwrap() < 1e-9);
}

#[test]
fn bad_input_gives_a_clear_error_not_a_panic() {
    let cases = [
        (
            "t,joint1,joint9,joint3\n0,0,0,0\n1,1,1,1\n",
            "unknown joint 'joint9'",
        ),
        (
            "t,joint1,joint2,joint3\n0,0,0,0\n1,1,1,1\n0.5,1,1,1\n",
            "does not increase",
        ),
        ("t,joint1,joint2,joint3\n0,0,NaN,0\n1,1,1,1\n", "not finite"),
        (
            "t,joint1,joint2\n0,0,0\n1,1,1\n",
            "no column for joint(s) joint3",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let path = scratch(&format!("bad{i}.csv"));
        std::fs::write(&path, text).unwrap();
        let out = edm(&["sim", "--trajectory", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
    let config = scratch("bad.toml");
    std::fs::write(&config, "[jets]\nisp_s = -3.0\n").unwrap();
    let csv = table2_csv();
    let out = edm(&[
        "sim",
        "--trajectory",
        csv.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("jets.isp_s"), "{err}");
}
