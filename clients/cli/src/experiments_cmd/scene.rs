//! The system's outline in the inertial plane for the arm drawings: the arm as the polyline
//! of its joint origins and end effector, the spacecraft as a square whose half side is the
//! distance of the first joint from the spacecraft origin (the arm sits on a face; the paper
//! gives no dimensions).

use anyhow::Context;
use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_model::Model;
use edm_plan::SpacecraftPose;
use nalgebra::Vector3;

/// Joint origins (joint 1 first) and the end effector at `q`, inertial x, y (m).
pub fn arm_polyline(
    model: &Model,
    pose: &SpacecraftPose,
    q: &[f64],
) -> anyhow::Result<Vec<[f64; 2]>> {
    let mut ws = Workspace::new(model);
    disturbance_matrix(model, &mut ws, q)?;
    let frame = model.end_effector();
    let mut chain = Vec::new();
    let mut body = model
        .frames()
        .get(frame)
        .context("the model's end effector")?
        .body;
    while body > 0 {
        chain.push(ws.body_placement_b(body).pos);
        body = model.joints()[body - 1].parent;
    }
    chain.reverse();
    chain.push(frame_placement_b(model, &ws, frame)?.pos);
    Ok(chain
        .iter()
        .map(|p| {
            let n = pose.to_inertial(p);
            [n.x, n.y]
        })
        .collect())
}

/// The end effector at `q`, inertial x, y (m).
pub fn ee_point(model: &Model, pose: &SpacecraftPose, q: &[f64]) -> anyhow::Result<[f64; 2]> {
    arm_polyline(model, pose, q)?
        .last()
        .copied()
        .context("an arm without joints")
}

/// The spacecraft square (corners, inertial x, y, m).
pub fn spacecraft_square(model: &Model, pose: &SpacecraftPose) -> Vec<[f64; 2]> {
    let half = model
        .joints()
        .first()
        .map_or(0.5, |j| j.origin.translation.vector.norm().max(0.1));
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(a, b)| {
            let n = pose.to_inertial(&Vector3::new(a * half, b * half, 0.0));
            [n.x, n.y]
        })
        .collect()
}
