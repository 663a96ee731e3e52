//! Table 1 arm, the hot-spot study (paper Figs. 4, 8, 9): from I in a hot spot to F across
//! the lines, 1.0 s with constant acceleration then deceleration; the straight line, the
//! automated hot-spot path, and a path that crosses the lines in the hot region.

use std::path::Path;

use anyhow::Context;
use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use edm_plan::Profile;
use edm_plan::hotspot::{HotSpotOptions, HotSpotReport, hot_spot_path};
use edm_plan::metrics::shortest_duration_within_rate_limits;
use edm_plan::path::{JointPath, SplinePath, StraightPath};
use edm_plan::peak_timing::{MinPeakOptions, MinPeakReport, min_peak_torque_trajectory};
use edm_plan::{Timing, time_parameterize};
use serde::Serialize;

use super::map::{Map, points};
use super::plots::{ROTATIONAL, TRANSLATIONAL, grouped_bars};
use super::study::{PathResult, evaluate, evaluate_trajectory};

/// I and F (rad): I in the hot spot near the stretched arm, F across the lines.
pub const START: [f64; 2] = [-150.0 * DEG, 20.0 * DEG];
pub const GOAL: [f64; 2] = [-60.0 * DEG, 120.0 * DEG];
const DEG: f64 = std::f64::consts::PI / 180.0;
/// The crossing path may be at most this much longer than the straight line.
pub const CROSSING_LENGTH_RATIO: f64 = 1.6;

/// The study's results.
#[derive(Debug, Clone, Serialize)]
pub struct HotSpotStudy {
    pub start_rad: [f64; 2],
    pub goal_rad: [f64; 2],
    pub paths: Vec<PathResult>,
    pub hot_spot: HotSpotReport,
    /// The crossing path's middle waypoint (rad).
    pub crossing_waypoint_rad: [f64; 2],
    /// Hot-spot paths with other length weights (ratio of mean σmax → results).
    pub length_weight_sweep: Vec<(f64, PathResult)>,
    /// The straight and hot-spot paths over 1.0 s, each with the constant-acceleration
    /// profile and with the minimum-peak wheel-torque timing (issue 15, item 6).
    pub timings: Vec<TimingResult>,
}

/// One path with one timing: measured, simulated, and its `auto` duration.
#[derive(Debug, Clone, Serialize)]
pub struct TimingResult {
    pub result: PathResult,
    /// The shortest duration (s) at which the same timing keeps the model's joint-rate
    /// limits (`edm plan --duration auto`).
    pub auto_duration_s: f64,
    /// The minimum-peak timing's report; `None` for the profile.
    pub min_peak: Option<MinPeakReport>,
}

/// Sample period (s) of the timing comparison: the minimum-peak timing switches `s̈`
/// bang-bang (11 jumps above 300 rad/s² in `q̈` on the hot-spot path, up to 3e3), which the
/// simulator's per-step commands resolve at 0.25 ms (free-floating θ within 6e-5 of the
/// planner's) but not at 1 ms (4e-3); both timings are compared at the same period.
pub const TIMING_SAMPLE_PERIOD_S: f64 = 2.5e-4;

/// `path` over 1.0 s with the constant-acceleration profile and with the minimum-peak
/// wheel-torque timing (keeping the profile's joint-rate peaks).
fn compare_timings(
    model: &Model,
    name: &str,
    path: &mut dyn JointPath,
) -> anyhow::Result<[TimingResult; 2]> {
    let timing = Timing {
        duration_s: 1.0,
        profile: Profile::ConstantAcceleration,
        sample_period_s: TIMING_SAMPLE_PERIOD_S,
    };
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    let auto = |t: &edm_plan::Trajectory| {
        shortest_duration_within_rate_limits(model, t).context("the model has no rate limits")
    };
    let ca = time_parameterize(path, timing, names.clone())?;
    let (mp, report) =
        min_peak_torque_trajectory(model, path, timing, names, MinPeakOptions::default())?;
    Ok([
        TimingResult {
            auto_duration_s: auto(&ca)?,
            result: evaluate_trajectory(model, &format!("{name}, constant acceleration"), ca)?,
            min_peak: None,
        },
        TimingResult {
            auto_duration_s: auto(&mp)?,
            result: evaluate_trajectory(model, &format!("{name}, min-peak torque"), mp)?,
            min_peak: Some(report),
        },
    ])
}

/// `∫|Z2 dq|` of a spline (rad), composite Simpson on 400 intervals: the crossing search.
fn spline_disturbance(model: &Model, sp: &SplinePath) -> anyhow::Result<f64> {
    use edm_plan::path::JointPath;
    let mut ws = Workspace::new(model);
    let m = 400;
    let l = sp.length();
    let mut total = 0.0;
    for i in 0..=m {
        let s = l * i as f64 / m as f64;
        let p = sp.eval(s);
        disturbance_matrix(model, &mut ws, &p.q)?;
        let z2 = ws.z2();
        let r: f64 = (0..3)
            .map(|r| (0..2).map(|j| z2[(r, j)] * p.dq[j]).sum::<f64>().powi(2))
            .sum::<f64>()
            .sqrt();
        let w = if i == 0 || i == m {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        total += w * r * l / (3.0 * m as f64);
    }
    Ok(total)
}

/// The crossing path: a spline I → W → F with W off the straight line's midpoint, on the
/// side and at the distance (0.15 … 1.2 rad) where the spline disturbs the spacecraft most,
/// no longer than [`CROSSING_LENGTH_RATIO`] × the straight line.
fn crossing_path(model: &Model) -> anyhow::Result<(SplinePath, [f64; 2])> {
    let (a, b) = (START, GOAL);
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    let normal = [-d[1] / len, d[0] / len];
    let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    let mut best: Option<(f64, SplinePath, [f64; 2])> = None;
    for k in 1..=8 {
        for sign in [1.0, -1.0] {
            let off = sign * 0.15 * k as f64;
            let w = [mid[0] + off * normal[0], mid[1] + off * normal[1]];
            let Some(sp) = SplinePath::new(&[a.to_vec(), w.to_vec(), b.to_vec()]) else {
                continue;
            };
            use edm_plan::path::JointPath;
            if sp.length() > CROSSING_LENGTH_RATIO * len {
                continue;
            }
            let dist = spline_disturbance(model, &sp)?;
            if best.as_ref().is_none_or(|(bd, _, _)| dist > *bd) {
                best = Some((dist, sp, w));
            }
        }
    }
    let (_, sp, w) = best.context("no crossing path within the length budget")?;
    Ok((sp, w))
}

pub fn run(model: &Model, out: &Path) -> anyhow::Result<HotSpotStudy> {
    let profile = Profile::ConstantAcceleration;
    let mut straight = StraightPath {
        from: START.to_vec(),
        to: GOAL.to_vec(),
    };
    let (mut hot, report) = hot_spot_path(model, &START, &GOAL, &HotSpotOptions::default())?;
    let (mut crossing, w) = crossing_path(model)?;
    let paths = vec![
        evaluate(model, "straight", &mut straight, 1.0, profile)?,
        evaluate(model, "hot-spot", &mut hot, 1.0, profile)?,
        evaluate(model, "crossing", &mut crossing, 1.0, profile)?,
    ];
    let mut sweep = Vec::new();
    for ratio in [0.1, 0.3] {
        let opts = HotSpotOptions {
            length_weight_ratio: ratio,
            ..HotSpotOptions::default()
        };
        let (mut p, _) = hot_spot_path(model, &START, &GOAL, &opts)?;
        sweep.push((
            ratio,
            evaluate(model, &format!("hot-spot λ={ratio}"), &mut p, 1.0, profile)?,
        ));
    }

    let mut timings = Vec::new();
    timings.extend(compare_timings(model, "straight", &mut straight)?);
    timings.extend(compare_timings(model, "hot-spot", &mut hot)?);

    let map = Map::new(model)?;
    map.write(
        &out.join("fig4_edm_table1.png"),
        "Enhanced Disturbance Map, Table 1 arm (cf. Fig. 4)",
        &[],
        &[],
    )?;
    let overlays: Vec<(&str, Vec<[f64; 2]>)> = paths
        .iter()
        .map(|p| (p.name.as_str(), points(&p.trajectory.q, 5)))
        .collect();
    map.write(
        &out.join("fig8_paths_table1.png"),
        "Three paths from I to F, Table 1 arm (cf. Fig. 8)",
        &overlays,
        &[("I", START), ("F", GOAL)],
    )?;
    let categories: Vec<String> = paths.iter().map(|p| p.name.clone()).collect();
    let notes: Vec<String> = paths
        .iter()
        .map(|p| format!("θ = {:.3} rad", p.metrics.rotational_disturbance_rad))
        .collect();
    grouped_bars(
        &out.join("fig9_fuel_table1.png"),
        "Jet fuel to hold the spacecraft, Table 1 arm, 1.0 s (cf. Fig. 9)",
        "propellant (kg)",
        &categories,
        &[
            (
                "rotational",
                ROTATIONAL,
                paths.iter().map(|p| p.fuel.rotational_kg).collect(),
            ),
            (
                "translational",
                TRANSLATIONAL,
                paths.iter().map(|p| p.fuel.translational_kg).collect(),
            ),
        ],
        &notes,
    )?;
    Ok(HotSpotStudy {
        start_rad: START,
        goal_rad: GOAL,
        paths,
        hot_spot: report,
        crossing_waypoint_rad: w,
        length_weight_sweep: sweep,
        timings,
    })
}
