//! Survey of the end-effector zero-disturbance planner on the Table 2 arm: 8 start
//! configurations × a polar grid of goals (radius 1.0, 1.8, 2.5 m about the shoulder,
//! directions −100° … 100°, goals inside the spacecraft cube left out), held and free
//! floating. Prints one line per problem and a Markdown summary by swing about the shoulder.
//!
//! `cargo run --release -p edm-plan --example ee_survey`
#![allow(clippy::unwrap_used)]

use std::time::Instant;

use edm_dynamics::Workspace;
use edm_model::Model;
use edm_plan::SpacecraftPose;
use edm_plan::ee::{BaseMode, EeTask, planar_task_determinant};
use edm_plan::zero::ee_goal_path;
use nalgebra::Vector3;

/// End-effector position of the Table 2 arm (planar, shoulder at (0.5, 0)), m.
fn ee(q: &[f64]) -> (f64, f64) {
    let (t1, t2, t3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    (
        0.5 + t1.cos() + t2.cos() + t3.cos(),
        t1.sin() + t2.sin() + t3.sin(),
    )
}

/// det [J_xy; Z2_z]: where the straight-line method is singular.
fn task_det(m: &Model, ws: &mut Workspace, q: &[f64]) -> f64 {
    planar_task_determinant(m, ws, q).unwrap()
}

struct Row {
    mode: BaseMode,
    swing_deg: f64,
    ok: bool,
    crossed: bool,
    segments: usize,
    length: f64,
    ms: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let m = edm_model::builtin::resolve("table2_three_link")
        .unwrap()
        .model;
    let mut ws = Workspace::new(&m);
    let pose = SpacecraftPose::default();
    let starts = [
        [0.3, 1.0, 0.8],
        [-0.5, 1.2, 0.9],
        [0.2, -1.1, -0.7],
        [0.0, 0.8, 1.0],
        [1.0, -0.5, 1.5],
        [-1.2, 0.4, -1.3],
        [0.05, 0.05, 0.05],
        [0.6, -1.6, 2.0],
    ];
    let mut rows = Vec::new();
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        for q0 in &starts {
            let d0 = task_det(&m, &mut ws, q0);
            let (x0, y0) = ee(q0);
            for r in [1.0, 1.8, 2.5] {
                for a_deg in [-100.0f64, -50.0, 0.0, 50.0, 100.0] {
                    let a = a_deg.to_radians();
                    let goal = Vector3::new(0.5 + r * a.cos(), r * a.sin(), 0.0);
                    if goal.x.abs() < 0.6 && goal.y.abs() < 0.6 {
                        continue;
                    }
                    let swing =
                        ((a - y0.atan2(x0 - 0.5)).to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
                    let task = EeTask {
                        frame: m.end_effector(),
                        pose,
                        dims: 2,
                        mode,
                    };
                    let t = Instant::now();
                    let res = ee_goal_path(&m, q0, task, goal);
                    let ms = t.elapsed().as_secs_f64() * 1e3;
                    let row = match &res {
                        Ok((_, rep)) => Row {
                            mode,
                            swing_deg: swing.abs(),
                            ok: true,
                            crossed: d0.signum() != task_det(&m, &mut ws, &rep.goal_q).signum(),
                            segments: rep.segments,
                            length: rep.path_length_rad,
                            ms,
                        },
                        Err(_) => Row {
                            mode,
                            swing_deg: swing.abs(),
                            ok: false,
                            crossed: false,
                            segments: 0,
                            length: f64::NAN,
                            ms,
                        },
                    };
                    match res {
                        Ok((_, rep)) => println!(
                            "ok   {mode:?} {q0:?} → ({:.2}, {:.2}) swing {:.0}°: {} segment(s), \
                             {:.2} rad, EE error {:.1e} m, {ms:.0} ms",
                            goal.x,
                            goal.y,
                            row.swing_deg,
                            rep.segments,
                            rep.path_length_rad,
                            rep.ee_error_m
                        ),
                        Err(e) => println!(
                            "FAIL {mode:?} {q0:?} → ({:.2}, {:.2}) swing {:.0}°: {e}",
                            goal.x, goal.y, row.swing_deg
                        ),
                    }
                    rows.push(row);
                }
            }
        }
    }
    println!();
    println!(
        "| base | swing about the shoulder | solved | of which chained | ending across det[J;Z2]=0 \
         | median joint travel (rad) | median time (ms) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        for (lo, hi) in [(0.0, 45.0), (45.0, 90.0), (90.0, 181.0)] {
            let sel: Vec<&Row> = rows
                .iter()
                .filter(|r| r.mode == mode && r.swing_deg >= lo && r.swing_deg < hi)
                .collect();
            let ok: Vec<&&Row> = sel.iter().filter(|r| r.ok).collect();
            println!(
                "| {mode:?} | {lo:.0}–{:.0}° | {}/{} | {} | {} | {:.2} | {:.0} |",
                hi.min(180.0),
                ok.len(),
                sel.len(),
                ok.iter().filter(|r| r.segments > 1).count(),
                ok.iter().filter(|r| r.crossed).count(),
                median(ok.iter().map(|r| r.length).collect()),
                median(sel.iter().map(|r| r.ms).collect()),
            );
        }
    }
    let solved = rows.iter().filter(|r| r.ok).count();
    println!("\nsolved {solved}/{} problems", rows.len());
}
