//! The Table 1 hot-spot maneuver timed two ways over 1 s: the constant-acceleration profile
//! and the minimum-peak wheel-torque timing (issue 15, item 6). Prints the peak wheel torque,
//! peak |q̈|, ∫|Z2 q̇|dt and the `auto` duration of each (fuel: `edm experiments`).
//!
//! `cargo run --release -p edm-plan --example min_peak_hotspot -- [GRID_INTERVALS]`; with
//! `DIAG=1` it also counts the jumps of q̈ between 1 ms samples (the timing's bang-bang
//! switches).
#![allow(clippy::unwrap_used, clippy::print_stdout)]

use edm_plan::hotspot::{HotSpotOptions, hot_spot_path};
use edm_plan::metrics::shortest_duration_within_rate_limits;
use edm_plan::peak_timing::{MinPeakOptions, min_peak_torque_trajectory};
use edm_plan::{Profile, Timing, compute_metrics, time_parameterize};
use edm_testkit::shipped_model;

fn main() {
    let m = shipped_model("table1_two_link");
    let deg = std::f64::consts::PI / 180.0;
    let (from, to) = ([-150.0 * deg, 20.0 * deg], [-60.0 * deg, 120.0 * deg]);
    let (mut path, _) = hot_spot_path(&m, &from, &to, &HotSpotOptions::default()).unwrap();
    let names: Vec<String> = m.joint_names().map(str::to_owned).collect();
    let timing = |d| Timing {
        duration_s: d,
        profile: Profile::ConstantAcceleration,
        sample_period_s: 1e-3,
    };
    let ca = time_parameterize(&mut path, timing(1.0), names.clone()).unwrap();
    let intervals: usize = std::env::args().nth(1).map_or(4000, |a| a.parse().unwrap());
    for keep in [true, false] {
        let opts = MinPeakOptions {
            keep_reference_rates: keep,
            intervals,
        };
        let (mp, report) =
            min_peak_torque_trajectory(&m, &mut path, timing(1.0), names.clone(), opts).unwrap();
        println!("keep_reference_rates {keep}: {report:?}");
        if std::env::var_os("DIAG").is_some() {
            for (name, traj) in [("ca", &ca), ("mp", &mp)] {
                let mut jumps = 0;
                let mut big = 0.0_f64;
                for k in 1..traj.len() {
                    let d = (0..2)
                        .map(|j| (traj.qdd[k][j] - traj.qdd[k - 1][j]).abs())
                        .fold(0.0, f64::max);
                    big = big.max(d);
                    if d > 300.0 {
                        jumps += 1;
                    }
                }
                println!(
                    "  {name}: q̈ jumps > 300 rad/s² between samples: {jumps}, largest {big:.0}"
                );
            }
        }
        for (name, traj) in [("constant-acceleration", &ca), ("min-peak", &mp)] {
            let x = compute_metrics(&m, traj, None).unwrap();
            let auto = shortest_duration_within_rate_limits(&m, traj).unwrap();
            println!(
                "  {name}: peak torque {:.1} N·m, peak |q̈| {:.1}, peak |q̇| {:.2}, θ {:.4} rad, \
                 duration {:.6} s, auto {:.3} s",
                x.peak_wheel_torque_nm,
                x.peak_joint_acceleration,
                x.peak_joint_speed,
                x.rotational_disturbance_rad,
                x.duration_s,
                auto
            );
        }
    }
}
