//! `edm plan` end to end: the joint-limit report and `--duration auto`, which must give the
//! shortest duration within the Table 1 arm's limits (3 rad/s, 20 rad/s²) — checked on the
//! returned trajectory itself, by finite differences of its positions, not by the planner's
//! own peaks.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use serde_json::Value;

fn plan(method: &str, duration: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_edm"))
        .args([
            "plan",
            "--model",
            "table1_two_link",
            "--method",
            method,
            "--from=-2.618,0.349",
            "--to=-1.047,2.094",
            "--profile",
            "constant-acceleration",
            "--duration",
            duration,
            "--format",
            "json",
        ])
        .output()
        .unwrap()
}

/// Largest |q̇| and |q̈| over joints by central differences of the sampled positions
/// (`trajectory`: the document's `{t, q, qd, qdd}`; only `t` and `q` are used).
fn peaks_by_differences(trajectory: &Value) -> (f64, f64) {
    let nums = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let t = nums(&trajectory["t"]);
    let rows: Vec<Vec<f64>> = trajectory["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(nums)
        .collect();
    let (mut v, mut a) = (0.0_f64, 0.0_f64);
    for k in 1..rows.len() - 1 {
        let h = t[k + 1] - t[k];
        for j in 0..rows[k].len() {
            let (qm, q, qp) = (rows[k - 1][j], rows[k][j], rows[k + 1][j]);
            v = v.max(((qp - qm) / (2.0 * h)).abs());
            a = a.max(((qp - 2.0 * q + qm) / (h * h)).abs());
        }
    }
    (v, a)
}

#[test]
fn auto_duration_is_the_shortest_within_the_joint_limits() {
    for method in ["straight", "hot-spot"] {
        let fast = plan(method, "1");
        assert!(
            fast.status.success(),
            "{}",
            String::from_utf8_lossy(&fast.stderr)
        );
        let fast: Value = serde_json::from_slice(&fast.stdout).unwrap();
        assert!(
            !fast["metrics"]["limit_excesses"]
                .as_array()
                .unwrap()
                .is_empty(),
            "{method} in 1 s exceeds the 3 rad/s limit"
        );

        let out = plan(method, "auto");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: Value = serde_json::from_slice(&out.stdout).unwrap();
        let m = &json["metrics"];
        assert!(m["limit_excesses"].as_array().unwrap().is_empty(), "{m}");
        let (v, a) = peaks_by_differences(&json["trajectory"]);
        let use_of_limits = (v / 3.0).max((a / 20.0).sqrt());
        println!(
            "{method}: auto duration {:.4} s, peak speed {v:.4} rad/s, acceleration {a:.3} rad/s² \
             ({:.2} % of the binding limit)",
            m["duration_s"],
            100.0 * use_of_limits
        );
        // Within the limits, and not slower than needed (the margin is 0.2 %; differences
        // and sampling take a little more).
        assert!(use_of_limits <= 1.0, "{use_of_limits}");
        assert!(use_of_limits > 0.99, "{use_of_limits}: not the shortest");
    }
}

#[test]
fn a_bad_duration_is_a_clear_error() {
    for bad in ["abc", "0", "-1", "nan"] {
        let out = plan("straight", bad);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("positive number of seconds or `auto`"),
            "{bad}: {err}"
        );
    }
}
