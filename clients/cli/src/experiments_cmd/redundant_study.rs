//! Table 2 arm, the redundant arm (paper Figs. 13–16): the end effector moves between the
//! same inertial points I and F along an arbitrary path — the straight joint line to the
//! inverse-kinematics solution of F nearest the start — and along the zero-disturbance path
//! (spacecraft held), 2 s each with a half-sine velocity profile.

use std::path::Path;

use edm_model::Model;
use edm_plan::ee::{BaseMode, EeTask, solve_position_ik};
use edm_plan::path::StraightPath;
use edm_plan::zero::{EeGoalReport, ee_goal_path};
use edm_plan::{Profile, SpacecraftPose, Trajectory};
use nalgebra::Vector3;
use serde::Serialize;

use super::plots::{ArmPanel, ROTATIONAL, SECOND_CURVE, arm_panels, time_series};
use super::scene::{arm_polyline, ee_point, spacecraft_square};
use super::study::{PathResult, evaluate};

/// The start configuration (rad) and the end-effector goal (m, inertial).
pub const START: [f64; 3] = [0.3, 1.0, 0.8];
pub const GOAL_N: [f64; 2] = [0.9, 1.6];

#[derive(Debug, Clone, Serialize)]
pub struct RedundantStudy {
    pub start_q: [f64; 3],
    pub start_n: [f64; 2],
    pub goal_n: [f64; 2],
    /// The arbitrary path's end configuration (rad).
    pub arbitrary_goal_q: Vec<f64>,
    pub arbitrary: PathResult,
    pub zero: PathResult,
    pub zero_report: EeGoalReport,
    /// End-effector errors at the end (m), by forward kinematics.
    pub arbitrary_ee_error_m: f64,
    pub zero_ee_error_m: f64,
}

fn snapshots(
    model: &Model,
    title: &str,
    traj: &Trajectory,
    color: plotters::style::RGBColor,
) -> anyhow::Result<ArmPanel> {
    let pose = SpacecraftPose::default();
    let n = traj.len();
    let mut arms = Vec::new();
    for k in 0..8 {
        let i = k * (n - 1) / 7;
        arms.push(arm_polyline(model, &pose, &traj.q[i])?);
    }
    let trace = traj
        .q
        .iter()
        .step_by(10)
        .map(|q| ee_point(model, &pose, q))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let first = trace.first().copied().unwrap_or_default();
    let last = ee_point(model, &pose, &traj.q[n - 1])?;
    Ok(ArmPanel {
        title: title.to_owned(),
        spacecraft: vec![spacecraft_square(model, &pose)],
        arms,
        arm_color: color,
        trace,
        markers: vec![("I".into(), first), ("F".into(), last)],
    })
}

pub fn run(model: &Model, out: &Path) -> anyhow::Result<RedundantStudy> {
    let profile = Profile::HalfSine;
    let pose = SpacecraftPose::default();
    let goal = Vector3::new(GOAL_N[0], GOAL_N[1], 0.0);
    let frame = model.end_effector();
    let q_f = solve_position_ik(model, frame, pose, 2, &goal, &START)?;
    let mut straight = StraightPath {
        from: START.to_vec(),
        to: q_f.clone(),
    };
    let arbitrary = evaluate(model, "arbitrary", &mut straight, 2.0, profile)?;
    let task = EeTask {
        frame,
        pose,
        dims: 2,
        mode: BaseMode::Held,
    };
    let (mut zpath, zero_report) = ee_goal_path(model, &START, task, goal)?;
    let zero = evaluate(model, "zero-disturbance", &mut zpath, 2.0, profile)?;
    let err = |traj: &Trajectory| -> anyhow::Result<f64> {
        let q = traj.q.last().map_or(START.to_vec(), Clone::clone);
        let p = ee_point(model, &pose, &q)?;
        Ok((p[0] - GOAL_N[0]).hypot(p[1] - GOAL_N[1]))
    };
    let start_n = ee_point(model, &pose, &START)?;

    arm_panels(
        &out.join("fig13_table2_paths.png"),
        "Two paths between the same end-effector points I and F, Table 2 arm (cf. Fig. 13); 8 instants, pale to solid",
        &[
            snapshots(
                model,
                "(a) arbitrary: straight joint line",
                &arbitrary.trajectory,
                edm_map_render::render::PATH_COLORS[0],
            )?,
            snapshots(
                model,
                "(b) zero-disturbance path",
                &zero.trajectory,
                edm_map_render::render::PATH_COLORS[1],
            )?,
        ],
    )?;
    let grams = |v: &[f64]| v.iter().map(|x| x * 1e3).collect::<Vec<f64>>();
    time_series(
        &out.join("fig16_fuel_rate_table2.png"),
        "Rate of attitude-jet fuel, Table 2 arm, 2 s half-sine (cf. Fig. 16)",
        "time (s); the motion ends at 2 s, the jets settle after",
        "rotational propellant flow (g/s)",
        &[
            (
                "arbitrary path",
                ROTATIONAL,
                &arbitrary.fuel.t_s,
                &grams(&arbitrary.fuel.rotational_rate_kg_s),
            ),
            (
                "zero-disturbance path",
                SECOND_CURVE,
                &zero.fuel.t_s,
                &grams(&zero.fuel.rotational_rate_kg_s),
            ),
        ],
    )?;
    Ok(RedundantStudy {
        start_q: START,
        start_n,
        goal_n: GOAL_N,
        arbitrary_goal_q: q_f,
        arbitrary_ee_error_m: err(&arbitrary.trajectory)?,
        zero_ee_error_m: err(&zero.trajectory)?,
        arbitrary,
        zero,
        zero_report,
    })
}
