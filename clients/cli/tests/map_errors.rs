//! `edm map` refusals: every check runs before anything is written (no partial output), a
//! `--through` point outside the map names the joint (model order) and the range, and
//! `map.json` marks the line through the given point.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("edm-map-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn map(args: &[&str], out: &PathBuf) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_edm"))
        .arg("map")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (o.status.success(), String::from_utf8(o.stderr).unwrap())
}

#[test]
fn a_failing_map_writes_nothing_and_says_why_in_one_sentence() {
    let out = out_dir("three");
    let (ok, err) = map(
        &[
            "--model",
            "table2_three_link",
            "--joints",
            "0,1,2",
            "--resolution",
            "5",
        ],
        &out,
    );
    assert!(!ok);
    assert!(err.contains("--through is required"), "{err}");
    assert!(!out.exists(), "partial output left in {}", out.display());
    let out = out_dir("outside");
    let (ok, err) = map(
        &[
            "--model",
            "table1_two_link",
            "--joints",
            "1,0",
            "--through=0.5,9",
            "--range",
            "90",
        ],
        &out,
    );
    assert!(!ok);
    // Joint 2 in model order, whatever the axis order of --joints; the range it breaks.
    assert!(err.contains("joint 2") && err.contains("9 rad"), "{err}");
    assert!(
        err.contains("[-1.5707963267948966, 1.5707963267948966]"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!out.exists());
}

#[test]
fn map_json_marks_the_line_through_the_given_point() {
    let out = out_dir("through");
    let (ok, err) = map(
        &[
            "--model",
            "table1_two_link",
            "--joints",
            "0,1",
            "--through=-0.5,1.0",
            "--resolution",
            "24",
        ],
        &out,
    );
    assert!(ok, "{err}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("map.json")).unwrap()).unwrap();
    assert_eq!(j["through_rad"], serde_json::json!([-0.5, 1.0]));
    let lines = j["lines"].as_array().unwrap();
    let marked: Vec<usize> = (0..lines.len())
        .filter(|&k| lines[k]["through"] == true)
        .collect();
    assert_eq!(marked, vec![0]);
    // The marked line is the one in lines.csv that passes through the point.
    let csv = std::fs::read_to_string(out.join("lines.csv")).unwrap();
    // line,point,<axis 1>,<axis 2>,arc,sigma_max; distance to the polyline's segments.
    let pts: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|r| r.split(',').collect::<Vec<_>>())
        .filter(|v| v[0] == "0")
        .map(|v| (v[2].parse().unwrap(), v[3].parse().unwrap()))
        .collect();
    let (px, py) = (-0.5_f64, 1.0_f64);
    let mut best = f64::INFINITY;
    for w in pts.windows(2) {
        let ((ax, ay), (bx, by)) = (w[0], w[1]);
        let (dx, dy) = (bx - ax, by - ay);
        let l2 = dx * dx + dy * dy;
        let u = if l2 > 0.0 {
            (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((px - ax - u * dx).hypot(py - ay - u * dy));
    }
    assert!(best < 1e-3, "line 0 passes {best} rad from the point");
    std::fs::remove_dir_all(&out).unwrap();
}
