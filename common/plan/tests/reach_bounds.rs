#![allow(clippy::unwrap_used)]
//! The free-floating reach bound, checked against end-effector positions computed without
//! it: the naive reference's body poses (`edm_testkit::reference`, no kernel code), the
//! spacecraft translated so the system centre of mass stays where it was at the start, the
//! attitude unchanged.

use edm_model::Model;
use edm_plan::SpacecraftPose;
use edm_plan::ee::{BaseMode, EeTask};
use edm_plan::error::PlanError;
use edm_plan::steer::FreeFloatingReach;
use edm_plan::zero::ee_goal_path;
use edm_testkit::random::{random_q, rng};
use edm_testkit::reference::body_poses;
use edm_testkit::{SHIPPED_MODELS, generate::spatial_chain, shipped_model};
use nalgebra::{Point3, UnitQuaternion, Vector3};

fn task(m: &Model, pose: SpacecraftPose) -> EeTask {
    EeTask {
        frame: m.end_effector(),
        pose,
        dims: 3,
        mode: BaseMode::FreeFloating,
    }
}

/// The end effector and the system centre of mass in the spacecraft frame at `q`.
fn ee_and_com_b(m: &Model, q: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let poses = body_poses(m, q);
    let frame = &m.frames()[m.end_effector()];
    let ee = (poses[frame.body] * frame.placement * Point3::origin()).coords;
    let total = m.total_mass();
    let com = m
        .bodies()
        .iter()
        .zip(&poses)
        .map(|(b, p)| (p * Point3::from(b.inertia.com)).coords * (b.inertia.mass / total))
        .sum();
    (ee, com)
}

/// Free floating from `start` with spacecraft pose `pose`: the end effector's inertial
/// position at `q` (centre of mass fixed, attitude held).
fn ee_n(m: &Model, pose: &SpacecraftPose, start: &[f64], q: &[f64]) -> Vector3<f64> {
    let (_, com0) = ee_and_com_b(m, start);
    let (ee, com) = ee_and_com_b(m, q);
    pose.to_inertial(&com0) + pose.attitude * (ee - com)
}

fn pose() -> SpacecraftPose {
    SpacecraftPose {
        position_n: Vector3::new(0.4, -1.1, 0.25),
        attitude: UnitQuaternion::from_euler_angles(0.3, -0.7, 1.9),
    }
}

#[test]
fn no_configuration_of_any_model_leaves_the_free_floating_bound() {
    let mut models: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    models.push(spatial_chain(6, 11)); // no prismatic joint below the seventh
    let mut r = rng(7);
    for m in &models {
        let t = task(m, pose());
        let bound = FreeFloatingReach::of(m, &t).unwrap().unwrap();
        let start = random_q(m, &mut r);
        let centre = bound.centre_n(m, &t, &start).unwrap();
        let mut farthest = 0.0f64;
        for _ in 0..3000 {
            let q = random_q(m, &mut r);
            let d = (ee_n(m, &t.pose, &start, &q) - centre).norm();
            assert!(
                d <= bound.reach_m * (1.0 + 1e-12),
                "{}: {d} m from the centre, bound {} m",
                m.name(),
                bound.reach_m
            );
            farthest = farthest.max(d);
        }
        // Not a vacuous bound: random configurations come within a few tens of percent.
        assert!(
            farthest > 0.5 * bound.reach_m,
            "{}: farthest {farthest} m of a {} m bound",
            m.name(),
            bound.reach_m
        );
    }
}

#[test]
fn a_one_joint_arm_is_always_exactly_at_its_bound() {
    let text = r#"
[model]
name = "one_link"
end_effector = "tool"

[[link]]
name = "spacecraft"
mass_kg = 300.0
com_m = [0.1, -0.05, 0.02]
inertia_kg_m2 = { xx = 60.0, yy = 70.0, zz = 80.0 }

[[link]]
name = "link1"
mass_kg = 12.0
com_m = [0.4, 0.03, -0.02]
inertia_kg_m2 = { xx = 0.1, yy = 0.6, zz = 0.6 }

[[link]]
name = "tool"
mass_kg = 0.0
com_m = [0.0, 0.0, 0.0]
inertia_kg_m2 = { xx = 0.0, yy = 0.0, zz = 0.0 }

[[joint]]
name = "joint1"
type = "revolute"
parent = "spacecraft"
child = "link1"
origin_xyz_m = [1.0, 0.2, 0.1]
origin_rpy_rad = [0.1, 0.2, -0.3]
axis = [0.0, 0.0, 1.0]
position_min = -3.0
position_max = 3.0

[[joint]]
name = "tool_mount"
type = "fixed"
parent = "link1"
child = "tool"
origin_xyz_m = [0.9, 0.0, 0.05]
"#;
    let m = edm_model::load_toml_str(text, "<one_link>").unwrap().model;
    assert_eq!(m.dof(), 1);
    let t = task(&m, pose());
    let bound = FreeFloatingReach::of(&m, &t).unwrap().unwrap();
    // Closed form: g = const + R₁ (tool − (m₁/M) ρ₁), so the reach is |tool − (m₁/M) ρ₁|.
    let closed: f64 =
        (Vector3::new(0.9, 0.0, 0.05) - Vector3::new(0.4, 0.03, -0.02) * (12.0 / 312.0)).norm();
    assert!(
        (bound.reach_m - closed).abs() <= 1e-15,
        "{} vs {closed}",
        bound.reach_m
    );
    let start = [0.4];
    let centre = bound.centre_n(&m, &t, &start).unwrap();
    for k in 0..=60 {
        let q = [-3.0 + 0.1 * k as f64];
        let d = (ee_n(&m, &t.pose, &start, &q) - centre).norm();
        assert!((d - closed).abs() <= 1e-13, "q = {}: {d} vs {closed}", q[0]);
    }
}

#[test]
fn a_free_floating_goal_beyond_the_bound_is_refused_before_any_search() {
    let m = shipped_model("arm7_large_spacecraft");
    let t = task(&m, pose());
    let start = [0.0, 0.6, 0.0, -1.0, 0.0, 0.9, 0.0];
    let bound = FreeFloatingReach::of(&m, &t).unwrap().unwrap();
    let centre = bound.centre_n(&m, &t, &start).unwrap();
    let here = ee_n(&m, &t.pose, &start, &start);
    let out = (here - centre).normalize();
    let goal = centre + out * (bound.reach_m + 0.01);
    match ee_goal_path(&m, &start, t, goal) {
        Err(PlanError::BeyondFreeFloatingReach {
            distance_m,
            reach_m,
        }) => {
            assert!((reach_m - bound.reach_m).abs() <= 1e-15);
            assert!((distance_m - (bound.reach_m + 0.01)).abs() <= 1e-12);
        }
        other => panic!("{:?}", other.map(|r| r.1)),
    }
}
