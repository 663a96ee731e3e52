//! `edm experiments --out DIR`: the paper's studies reproduced — tables (Markdown, ready for
//! docs/EXPERIMENTS.md), the numbers (JSON) and the pictures (PNG).
//!
//! - [`hotspot_study`]: Table 1 arm, straight vs hot-spot vs crossing (Figs. 4, 8, 9);
//! - [`relocation_study`]: Table 1 arm, spacecraft relocation (Fig. 7);
//! - [`redundant_study`]: Table 2 arm, arbitrary vs zero-disturbance path (Figs. 13, 16);
//! - [`fuel`]: the simulator stepped in-process as its lockstep mode does, jets holding;
//! - [`map`], [`plots`], [`scene`]: the pictures; [`study`]: one path measured.

mod fuel;
mod hotspot_study;
mod map;
pub(crate) mod plots;
mod redundant_study;
mod relocation_study;
mod scene;
mod study;

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use study::PathResult;

#[derive(Debug, Args)]
pub(crate) struct ExperimentsArgs {
    /// Output directory (created): PNG pictures, tables.md, results.json.
    #[arg(long)]
    out: PathBuf,
}

pub(crate) fn run(args: ExperimentsArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let table1 = crate::load_model("table1_two_link")?;
    let table2 = crate::load_model("table2_three_link")?;
    eprintln!("Table 1 arm: straight, hot-spot and crossing paths …");
    let hot = hotspot_study::run(&table1, &args.out).context("the hot-spot study")?;
    eprintln!("Table 1 arm: relocation …");
    let reloc = relocation_study::run(&table1, &args.out).context("the relocation study")?;
    eprintln!("Table 2 arm: arbitrary and zero-disturbance paths …");
    let red = redundant_study::run(&table2, &args.out).context("the redundant-arm study")?;

    let results = json!({
        "hot_spot": hot,
        "relocation": reloc,
        "redundant": red,
        "units": {
            "fuel": "kg of propellant: rotational = ∫|τ|/(arm·Isp·g0) dt, translational = ∫|F|/(Isp·g0) dt, Isp 220 s, arm 0.5 m",
            "angles": "rad", "lengths": "m", "torque": "N·m", "momentum": "N·m·s"
        },
    });
    let path = args.out.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&results)?)
        .with_context(|| format!("writing {}", path.display()))?;
    let tables = tables(&hot, &reloc, &red)?;
    let path = args.out.join("tables.md");
    std::fs::write(&path, &tables).with_context(|| format!("writing {}", path.display()))?;
    print!("{tables}");
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

/// One row of a fuel table (three significant digits).
fn row(out: &mut String, p: &PathResult) -> std::fmt::Result {
    let f = &p.fuel;
    let g = plots::sig3;
    writeln!(
        out,
        "| {} | {} | {} | {} | {} ({}) | {} ({}) | {} | {} ({}) |",
        p.name,
        g(p.metrics.path_length_rad),
        g(p.metrics.rotational_disturbance_rad),
        g(f.free_rotation_rad),
        g(f.rotational_kg),
        g(f.rotational_estimate_kg),
        g(f.translational_kg),
        g(f.translational_estimate_kg),
        g(f.rotational_kg + f.translational_kg),
        g(p.metrics.peak_wheel_torque_nm),
        g(p.peak_torque_fd_nm),
    )
}

const HEADER: &str = "| path | joint travel (rad) | θ = ∫\\|Z2 q̇\\|dt (rad) | θ, free-floating simulation (rad) | rotational fuel (kg) (held rigidly) | translational fuel (kg) (held rigidly) | total (kg) | peak \\|τ_w,b\\| (N·m) (finite differences) |\n|---|---|---|---|---|---|---|---|\n";

const TIMING_HEADER: &str = "| path, timing | peak \\|τ_w,b\\| (N·m) (finite differences) | peak \\|q̈\\| (rad/s²) | peak \\|q̇\\| (rad/s) | θ = ∫\\|Z2 q̇\\|dt (rad) | rotational fuel (kg) (held rigidly) | translational fuel (kg) (held rigidly) | total (kg) | `auto` duration (s) |\n|---|---|---|---|---|---|---|---|---|\n";

/// One row of the timing comparison (three significant digits, θ and durations four).
fn timing_row(out: &mut String, t: &hotspot_study::TimingResult) -> std::fmt::Result {
    let p = &t.result;
    let f = &p.fuel;
    let g = plots::sig3;
    writeln!(
        out,
        "| {} | {} ({}) | {} | {} | {:.4} | {} ({}) | {} ({}) | {} | {:.3} |",
        p.name,
        g(p.metrics.peak_wheel_torque_nm),
        g(p.peak_torque_fd_nm),
        g(p.metrics.peak_joint_acceleration),
        g(p.metrics.peak_joint_speed),
        p.metrics.rotational_disturbance_rad,
        g(f.rotational_kg),
        g(f.rotational_estimate_kg),
        g(f.translational_kg),
        g(f.translational_estimate_kg),
        g(f.rotational_kg + f.translational_kg),
        t.auto_duration_s,
    )
}

fn tables(
    hot: &hotspot_study::HotSpotStudy,
    reloc: &relocation_study::RelocationStudy,
    red: &redundant_study::RedundantStudy,
) -> anyhow::Result<String> {
    let mut s = String::new();
    let deg = |r: f64| r.to_degrees();
    writeln!(
        s,
        "### Table 1 arm: straight, hot-spot and crossing paths (1.0 s, constant acceleration)\n\n\
         I = ({:.0}°, {:.0}°), F = ({:.0}°, {:.0}°); the crossing path passes through ({:.1}°, {:.1}°). \
         Hot-spot search: λ = {:.4} rad/rad ({:?}).\n",
        deg(hot.start_rad[0]),
        deg(hot.start_rad[1]),
        deg(hot.goal_rad[0]),
        deg(hot.goal_rad[1]),
        deg(hot.crossing_waypoint_rad[0]),
        deg(hot.crossing_waypoint_rad[1]),
        hot.hot_spot.length_weight,
        hot.hot_spot.chosen,
    )?;
    s.push_str(HEADER);
    for p in &hot.paths {
        row(&mut s, p)?;
    }
    writeln!(
        s,
        "\nHot-spot paths with larger length weights (λ as a fraction of the mean σmax):\n"
    )?;
    s.push_str(HEADER);
    for (_, p) in &hot.length_weight_sweep {
        row(&mut s, p)?;
    }
    writeln!(
        s,
        "\nThe straight and hot-spot paths timed two ways over 1.0 s (issue 15, item 6): the \
         constant-acceleration profile, and the minimum-peak wheel-torque timing that keeps \
         each joint's speed and acceleration within the profile's peaks (sampled every \
         {} ms):\n",
        hotspot_study::TIMING_SAMPLE_PERIOD_S * 1e3
    )?;
    s.push_str(TIMING_HEADER);
    for t in &hot.timings {
        timing_row(&mut s, t)?;
    }
    let r = &reloc.report;
    writeln!(
        s,
        "\n### Table 1 arm: spacecraft relocation (1.0 s, constant acceleration)\n\n\
         Rotation about I: θ = {:.5} rad ({:.2}°); new spacecraft pose ({:.4} m, {:.4} m, yaw {:.5} rad); \
         F′ = ({:.5}, {:.5}) rad; residual of the planner's Newton {:.1e} rad; distance of F′ from \
         the line through I traced independently (RK4, 1e-3 rad steps) {:.1e} rad; end-effector \
         error after the relocated path {:.1e} m.\n",
        r.theta_rad,
        r.theta_rad.to_degrees(),
        r.pose_after.x_m,
        r.pose_after.y_m,
        r.pose_after.yaw_rad,
        r.goal_q[0],
        r.goal_q[1],
        r.residual_rad,
        reloc.line_check_rad,
        reloc.relocated_ee_error_m,
    )?;
    s.push_str(HEADER);
    row(&mut s, &reloc.arbitrary)?;
    row(&mut s, &reloc.relocated)?;
    let a = &red.arbitrary;
    let z = &red.zero;
    let ta = a.fuel.rotational_kg + a.fuel.translational_kg;
    let tz = z.fuel.rotational_kg + z.fuel.translational_kg;
    writeln!(
        s,
        "\n### Table 2 arm: arbitrary vs zero-disturbance path (2 s, half-sine)\n\n\
         I = ({:.3}, {:.3}) m (q = {:?} rad), F = ({:.3}, {:.3}) m; the arbitrary path ends at \
         q = ({:.4}, {:.4}, {:.4}) rad, the zero-disturbance path at q = ({:.4}, {:.4}, {:.4}) rad \
         ({} segment(s)); end-effector errors {:.1e} m and {:.1e} m.\n",
        red.start_n[0],
        red.start_n[1],
        red.start_q,
        red.goal_n[0],
        red.goal_n[1],
        red.arbitrary_goal_q[0],
        red.arbitrary_goal_q[1],
        red.arbitrary_goal_q[2],
        red.zero_report.goal_q[0],
        red.zero_report.goal_q[1],
        red.zero_report.goal_q[2],
        red.zero_report.segments,
        red.arbitrary_ee_error_m,
        red.zero_ee_error_m,
    )?;
    s.push_str(HEADER);
    row(&mut s, a)?;
    row(&mut s, z)?;
    writeln!(
        s,
        "\n| | arbitrary | zero-disturbance | ratio |\n|---|---|---|---|\n\
         | ours, total fuel (kg) | {} | {} | {:.2} |\n\
         | ours, rotational share | {:.0} % | {:.0} % | |\n\
         | paper, total fuel (units) | 0.587 | 0.160 | {:.2} |\n\
         | paper, remainder | | mostly translational | |",
        plots::sig3(ta),
        plots::sig3(tz),
        ta / tz,
        100.0 * a.fuel.rotational_kg / ta,
        100.0 * z.fuel.rotational_kg / tz,
        0.587 / 0.160,
    )?;
    Ok(s)
}
