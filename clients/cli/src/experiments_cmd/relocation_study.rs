//! Table 1 arm, spacecraft relocation (paper Fig. 7): the end effector moves from I to F in
//! inertial space; the arbitrary path (the straight joint line, nearly across the lines) is
//! compared with the path along the start's zero-disturbance line after the spacecraft is
//! rotated about I so that the goal configuration F' lies on that line. 1.0 s, constant
//! acceleration then deceleration (the paper gives no timing for Fig. 7; as for Fig. 9).

use std::path::Path;

use edm_dynamics::{JointState, Workspace, evaluate as kernel};
use edm_model::Model;
use edm_plan::Profile;
use edm_plan::path::StraightPath;
use edm_plan::relocate::{RelocationReport, relocate_path};
use edm_plan::{SpacecraftPose, Trajectory};
use nalgebra::Vector3;
use serde::Serialize;

use super::map::{Map, points};
use super::plots::{ArmPanel, arm_panels};
use super::scene::{arm_polyline, ee_point, spacecraft_square};
use super::study::{PathResult, evaluate};

/// I and F as joint configurations with the spacecraft at the origin (rad).
pub const START: [f64; 2] = [0.4, 1.2];
pub const GOAL: [f64; 2] = [1.1, 0.5];

#[derive(Debug, Clone, Serialize)]
pub struct RelocationStudy {
    pub report: RelocationReport,
    /// Independent check: distance of F' from the zero-disturbance line through I, traced by
    /// fixed-step RK4 (1e-3 rad) on the kernel's null vector (rad).
    pub line_check_rad: f64,
    pub arbitrary: PathResult,
    pub relocated: PathResult,
    /// End-effector error of the relocated path in the new spacecraft pose (m).
    pub relocated_ee_error_m: f64,
}

/// Closest approach of the RK4-traced line through `from` to `target` (rad).
fn line_distance(model: &Model, from: [f64; 2], target: [f64; 2], arc: f64) -> anyhow::Result<f64> {
    let mut ws = Workspace::new(model);
    let z = [0.0; 2];
    let mut null = |q: [f64; 2], r: [f64; 2]| -> anyhow::Result<[f64; 2]> {
        kernel(
            model,
            &mut ws,
            JointState {
                q: &q,
                qd: &z,
                qdd: &z,
            },
        )?;
        let nb = ws.null_basis();
        let d = [nb[(0, 0)], nb[(1, 0)]];
        Ok(if d[0] * r[0] + d[1] * r[1] < 0.0 {
            [-d[0], -d[1]]
        } else {
            d
        })
    };
    let h = 1e-3;
    let steps = (arc.abs() / h).ceil() as usize + 200;
    let seg = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let u = (((target[0] - a[0]) * dx + (target[1] - a[1]) * dy) / (dx * dx + dy * dy))
            .clamp(0.0, 1.0);
        (target[0] - a[0] - u * dx).hypot(target[1] - a[1] - u * dy)
    };
    let d0 = null(from, [1.0, 0.0])?;
    let mut closest = f64::INFINITY;
    for sign in [1.0, -1.0] {
        let mut q = from;
        let mut t = [sign * d0[0], sign * d0[1]];
        for _ in 0..steps {
            let k1 = null(q, t)?;
            let k2 = null([q[0] + 0.5 * h * k1[0], q[1] + 0.5 * h * k1[1]], k1)?;
            let k3 = null([q[0] + 0.5 * h * k2[0], q[1] + 0.5 * h * k2[1]], k1)?;
            let k4 = null([q[0] + h * k3[0], q[1] + h * k3[1]], k1)?;
            let prev = q;
            for i in 0..2 {
                q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t = k4;
            closest = closest.min(seg(prev, q));
        }
    }
    Ok(closest)
}

fn panel(
    model: &Model,
    title: &str,
    pose: &SpacecraftPose,
    traj: &Trajectory,
    labels: [&str; 2],
) -> anyhow::Result<ArmPanel> {
    let first = &traj.q[0];
    let last = traj.q.last().unwrap_or(first);
    let trace = traj
        .q
        .iter()
        .step_by(10)
        .map(|q| ee_point(model, pose, q))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(ArmPanel {
        title: title.to_owned(),
        spacecraft: vec![spacecraft_square(model, pose)],
        arms: vec![
            arm_polyline(model, pose, first)?,
            arm_polyline(model, pose, last)?,
        ],
        arm_color: edm_map_render::render::PATH_COLORS[0],
        trace,
        markers: vec![
            (labels[0].to_owned(), ee_point(model, pose, first)?),
            (labels[1].to_owned(), ee_point(model, pose, last)?),
        ],
    })
}

pub fn run(model: &Model, out: &Path) -> anyhow::Result<RelocationStudy> {
    let profile = Profile::ConstantAcceleration;
    let pose0 = SpacecraftPose::default();
    let goal_n: Vector3<f64> = {
        let p = ee_point(model, &pose0, &GOAL)?;
        Vector3::new(p[0], p[1], 0.0)
    };
    let mut straight = StraightPath {
        from: START.to_vec(),
        to: GOAL.to_vec(),
    };
    let arbitrary = evaluate(model, "arbitrary (I→F)", &mut straight, 1.0, profile)?;
    let (mut line, report, pose1) = relocate_path(
        model,
        &START,
        goal_n,
        pose0,
        model.end_effector(),
        Some(&GOAL),
    )?;
    let relocated = evaluate(model, "relocated (I→F′)", &mut line, 1.0, profile)?;
    let f1 = [report.goal_q[0], report.goal_q[1]];
    let line_check_rad = line_distance(model, START, f1, report.line_arc_rad)?;
    let end = relocated
        .trajectory
        .q
        .last()
        .map_or(f1.to_vec(), Clone::clone);
    let e = ee_point(model, &pose1, &end)?;
    let relocated_ee_error_m = (e[0] - goal_n.x).hypot(e[1] - goal_n.y);

    arm_panels(
        &out.join("fig7ab_relocation.png"),
        "Before and after spacecraft relocation, Table 1 arm (cf. Fig. 7a, 7b); pale: arm at the start, solid: at the end",
        &[
            panel(
                model,
                "(a) arbitrary spacecraft pose, path I→F",
                &pose0,
                &arbitrary.trajectory,
                ["I", "F"],
            )?,
            panel(
                model,
                &format!(
                    "(b) rotated {:.1}° about I, path I→F′ on the line",
                    report.theta_rad.to_degrees()
                ),
                &pose1,
                &relocated.trajectory,
                ["I", "F (configuration F′)"],
            )?,
        ],
    )?;
    let map = Map::new(model)?;
    map.write(
        &out.join("fig7c_relocation_map.png"),
        "Relocation in the map: I→F across the lines, I→F′ along one (cf. Fig. 7c)",
        &[
            ("arbitrary I→F", points(&arbitrary.trajectory.q, 5)),
            (
                "zero-disturbance line I→F′",
                points(&relocated.trajectory.q, 5),
            ),
        ],
        &[("I", START), ("F", GOAL), ("F′", f1)],
    )?;
    Ok(RelocationStudy {
        report,
        line_check_rad,
        arbitrary,
        relocated,
        relocated_ee_error_m,
    })
}
