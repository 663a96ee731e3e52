//! `edm plan` end to end: the joint-limit report and `--duration auto`, which must give the
//! shortest duration within the Table 1 arm's limits (3 rad/s, 20 rad/s²) — checked on the
//! returned trajectory itself, by finite differences of its positions, not by the planner's
//! own peaks.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use serde_json::Value;

fn plan(method: &str, duration: &str) -> std::process::Output {
    plan_with(method, "constant-acceleration", duration, &[])
}

fn plan_with(method: &str, profile: &str, duration: &str, extra: &[&str]) -> std::process::Output {
    let args = [
        "--from=-2.618,0.349",
        "--to=-1.047,2.094",
        "--profile",
        profile,
        "--duration",
        duration,
        "--format",
        "json",
    ];
    table1_plan(method, &[&args[..], extra].concat())
}

/// `edm plan --model table1_two_link --method <method> <args>`.
fn table1_plan(method: &str, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_edm"))
        .args(["plan", "--model", "table1_two_link", "--method", method])
        .args(args)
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

/// A start or joint goal outside a joint's position limits (the Table 1 arm: ±π) is refused
/// before any planning, naming the configuration, the joint, its value and the range — for
/// every method (before: a straight plan to 100 rad was returned with a limit warning, and
/// the hot-spot search for 1e300 rad said only "the grid search found no path").
#[test]
fn a_start_or_goal_outside_the_joint_limits_is_refused_naming_the_joint() {
    let cases = [
        (
            "--from=-4,0.349",
            "--to=-1.047,2.094",
            "the start configuration",
            "'joint1' at -4 ",
        ),
        (
            "--from=-2.618,0.349",
            "--to=0,100",
            "the joint goal",
            "'joint2' at 100 ",
        ),
        (
            "--from=-2.618,0.349",
            "--to=1e300,0",
            "the joint goal",
            "'joint1' at 1e300 ",
        ),
    ];
    for method in ["straight", "hot-spot"] {
        for (from, to, what, joint) in cases {
            let out = table1_plan(method, &[from, to, "--duration", "1"]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{method} {from} {to}: {err}");
            assert!(
                err.contains(what) && err.contains(joint) && err.contains("position limits [-3.14"),
                "{method} {from} {to}: {err}"
            );
            assert!(out.stdout.is_empty(), "{method}: printed a plan");
        }
    }
}

/// `--profile min-peak-torque` (issue 15, item 6) on the hot-spot path: over 1 s a peak wheel
/// torque under a tenth of the constant-acceleration profile's, with no joint faster or
/// accelerating harder; `auto` within the limits by finite differences of the positions and
/// no longer than the profile's; refused on the way to `edm-planner`, which cannot carry it.
#[test]
fn min_peak_torque_timing_lowers_the_hot_spot_peak_and_auto_keeps_the_limits() {
    let json = |out: std::process::Output| -> Value {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let f = |v: &Value, k: &str| v["metrics"][k].as_f64().unwrap();
    let ca = json(plan("hot-spot", "1"));
    let mp = json(plan_with("hot-spot", "min-peak-torque", "1", &[]));
    assert_eq!(mp["settings"]["profile"], "min-peak-torque");
    assert!((f(&mp, "duration_s") - 1.0).abs() < 1e-12);
    assert!(f(&mp, "peak_wheel_torque_nm") < 0.1 * f(&ca, "peak_wheel_torque_nm"));
    assert!(f(&mp, "peak_joint_speed") <= f(&ca, "peak_joint_speed") * (1.0 + 1e-3));
    assert!(f(&mp, "peak_joint_acceleration") <= f(&ca, "peak_joint_acceleration") * 1.01);

    let ca_auto = json(plan("hot-spot", "auto"));
    let mp_auto = json(plan_with("hot-spot", "min-peak-torque", "auto", &[]));
    assert!(
        mp_auto["metrics"]["limit_excesses"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    let (v, a) = peaks_by_differences(&mp_auto["trajectory"]);
    let use_of_limits = (v / 3.0).max((a / 20.0).sqrt());
    assert!(
        use_of_limits <= 1.0 && use_of_limits > 0.99,
        "{use_of_limits}"
    );
    assert!(f(&mp_auto, "duration_s") <= f(&ca_auto, "duration_s"));

    let out = plan_with("hot-spot", "min-peak-torque", "1", &["--via-planner"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("min-peak-torque"), "{err}");
}

/// A 7-DOF goal the zero-disturbance planner cannot reach (held start 0 of the survey in
/// docs/EXPERIMENTS.md §5b, 0.3 m along +y): exit code 1, the refusal's one sentence says
/// where the straight motion stops and which direction it lost, and `--verbose` gives the
/// configuration where it stopped (seven joint values, inside the model's limits).
#[test]
fn a_refused_7_dof_plan_says_why_and_verbose_says_where() {
    let out = Command::new(env!("CARGO_BIN_EXE_edm"))
        .args([
            "plan",
            "--model",
            "arm7_large_spacecraft",
            "--method",
            "zero-disturbance",
            "--from=0.0,0.6,0.0,-1.0,0.0,0.9,0.0",
            "--to-ee=2.522863374331857,0.28206244146376064,0.10948438279788714",
            "--duration",
            "2",
            "--verbose",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty());
    assert!(
        stderr.contains("no zero-disturbance path found")
            && stderr.contains("m short, where such motions can no longer move it along ("),
        "{stderr}"
    );
    let line = stderr
        .lines()
        .find(|l| l.contains("stopped at q = ["))
        .unwrap_or_else(|| panic!("{stderr}"));
    let inside = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
    let q: Vec<f64> = inside.split(", ").map(|v| v.parse().unwrap()).collect();
    let model = edm_model::builtin::resolve("arm7_large_spacecraft")
        .unwrap()
        .model;
    assert_eq!(q.len(), model.dof());
    for (j, v) in model.joints().iter().zip(&q) {
        if let Some((lo, hi)) = j.limits.position {
            assert!(
                *v >= lo && *v <= hi,
                "{} = {v} outside [{lo}, {hi}]",
                j.name
            );
        }
    }
}
