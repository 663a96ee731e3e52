//! `edm experiments` end to end: every picture and table is written, and the numbers in
//! results.json show what the paper shows — each checked against the study's own
//! independent measurement (free-floating simulation, kernel fuel estimate, RK4 line trace,
//! finite-difference wheel torque).
#![allow(clippy::unwrap_used)]

use std::process::Command;

use serde_json::Value;

fn f(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {x}"))
}

/// `a` and `b` agree to `rel` relative (or `abs` absolute).
fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

#[test]
fn experiments_write_every_picture_and_reproduce_the_papers_orderings() {
    let out = std::env::temp_dir().join(format!("edm-experiments-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_edm"))
        .args(["experiments", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    for name in [
        "fig4_edm_table1.png",
        "fig8_paths_table1.png",
        "fig9_fuel_table1.png",
        "fig7ab_relocation.png",
        "fig7c_relocation_map.png",
        "fig13_table2_paths.png",
        "fig16_fuel_rate_table2.png",
        "tables.md",
        "results.json",
    ] {
        let meta = std::fs::metadata(out.join(name)).unwrap();
        assert!(meta.len() > 1000, "{name} is {} bytes", meta.len());
    }
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();

    // Every path: θ of the planner = θ of a free-floating simulation; the simulated attitude
    // fuel ≈ the kernel's ∫|τ_w,b| estimate; the peak wheel torque = finite differences.
    let mut all = Vec::new();
    for p in r["hot_spot"]["paths"].as_array().unwrap() {
        all.push(p.clone());
    }
    for t in r["hot_spot"]["timings"].as_array().unwrap() {
        all.push(t["result"].clone());
    }
    for key in ["arbitrary", "relocated"] {
        all.push(r["relocation"][key].clone());
    }
    for key in ["arbitrary", "zero"] {
        all.push(r["redundant"][key].clone());
    }
    for p in &all {
        let name = p["name"].as_str().unwrap();
        let theta = f(p, &["metrics", "rotational_disturbance_rad"]);
        assert!(
            close(theta, f(p, &["fuel", "free_rotation_rad"]), 2e-3, 1e-6),
            "{name}: θ"
        );
        let rot = f(p, &["fuel", "rotational_kg"]);
        let est = f(p, &["fuel", "rotational_estimate_kg"]);
        if theta > 1e-3 {
            assert!(
                close(rot, est, 0.25, 0.0),
                "{name}: fuel {rot} vs estimate {est}"
            );
        }
        assert!(
            close(
                f(p, &["metrics", "peak_wheel_torque_nm"]),
                f(p, &["peak_torque_fd_nm"]),
                0.02,
                1e-4
            ),
            "{name}: peak torque"
        );
    }

    // Fig. 9: the hot-spot path disturbs and costs less than the straight line; crossing in
    // the hot region costs most.
    let paths = r["hot_spot"]["paths"].as_array().unwrap();
    let theta: Vec<f64> = paths
        .iter()
        .map(|p| f(p, &["metrics", "rotational_disturbance_rad"]))
        .collect();
    let fuel: Vec<f64> = paths
        .iter()
        .map(|p| f(p, &["fuel", "rotational_kg"]))
        .collect();
    assert!(theta[1] < 0.5 * theta[0], "{theta:?}");
    assert!(fuel[1] < fuel[0] && fuel[0] < fuel[2], "{fuel:?}");

    // Issue 15, item 6: the minimum-peak torque timing of the hot-spot path has a far lower
    // peak wheel torque (kernel and finite differences) at no more rotational or total fuel,
    // the same θ, within the profile's joint-rate peaks, and an `auto` duration no longer;
    // on the straight line it is the profile again.
    let timings = r["hot_spot"]["timings"].as_array().unwrap();
    let names: Vec<&str> = timings
        .iter()
        .map(|t| t["result"]["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "straight, constant acceleration",
            "straight, min-peak torque",
            "hot-spot, constant acceleration",
            "hot-spot, min-peak torque"
        ]
    );
    let m = |i: usize, k: &str| f(&timings[i]["result"], &["metrics", k]);
    let fuel_of = |i: usize, k: &str| f(&timings[i]["result"], &["fuel", k]);
    let total_of = |i: usize| fuel_of(i, "rotational_kg") + fuel_of(i, "translational_kg");
    let auto = |i: usize| f(&timings[i], &["auto_duration_s"]);
    assert!(m(3, "peak_wheel_torque_nm") < 0.1 * m(2, "peak_wheel_torque_nm"));
    assert!(f(&timings[3]["result"], &["peak_torque_fd_nm"]) < 0.1 * m(2, "peak_wheel_torque_nm"));
    assert!(fuel_of(3, "rotational_kg") <= fuel_of(2, "rotational_kg"));
    assert!(
        total_of(3) <= total_of(2),
        "{} vs {}",
        total_of(3),
        total_of(2)
    );
    assert!(close(
        m(3, "rotational_disturbance_rad"),
        m(2, "rotational_disturbance_rad"),
        1e-3,
        0.0
    ));
    assert!(m(3, "peak_joint_speed") <= m(2, "peak_joint_speed") * (1.0 + 1e-3));
    assert!(m(3, "peak_joint_acceleration") <= m(2, "peak_joint_acceleration") * (1.0 + 1e-2));
    assert!(auto(3) <= auto(2));
    assert!(close(
        m(1, "peak_wheel_torque_nm"),
        m(0, "peak_wheel_torque_nm"),
        0.01,
        0.0
    ));
    assert!(close(total_of(1), total_of(0), 0.01, 0.0));
    for t in timings {
        assert!(close(
            f(&t["result"], &["metrics", "duration_s"]),
            1.0,
            1e-12,
            0.0
        ));
    }

    // Fig. 7: F′ on the start's line (planner and independent trace), rotational fuel ~0.
    let rel = &r["relocation"];
    assert!(f(rel, &["report", "residual_rad"]) <= 1e-6);
    assert!(f(rel, &["line_check_rad"]) <= 1e-6);
    assert!(f(rel, &["relocated_ee_error_m"]) <= 1e-6);
    assert!(
        f(rel, &["relocated", "fuel", "rotational_kg"])
            < 0.01 * f(rel, &["arbitrary", "fuel", "rotational_kg"])
    );

    // Fig. 16: zero disturbance, goal reached, far less fuel, the rest mostly translational.
    let red = &r["redundant"];
    assert!(f(red, &["zero", "metrics", "rotational_disturbance_rad"]) <= 1e-6);
    assert!(f(red, &["zero", "fuel", "free_rotation_rad"]) <= 1e-6);
    assert!(f(red, &["zero_ee_error_m"]) <= 1e-6 && f(red, &["arbitrary_ee_error_m"]) <= 1e-6);
    let total =
        |k: &str| f(red, &[k, "fuel", "rotational_kg"]) + f(red, &[k, "fuel", "translational_kg"]);
    assert!(total("zero") < 0.5 * total("arbitrary"));
    assert!(
        f(red, &["zero", "fuel", "translational_kg"]) > f(red, &["zero", "fuel", "rotational_kg"])
    );
    let _ = std::fs::remove_dir_all(&out);
}
