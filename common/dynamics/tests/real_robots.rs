//! URDFs of real robots (Franka Panda, UR5, KUKA iiwa), mounted on a spacecraft with the
//! native format's `[[mount]]`, load and give physically consistent results.
//!
//! The URDFs are third-party files fetched by `tools/fetch-robot-urdfs.sh` (`tools/test-all.sh`
//! and CI run it). If they are absent the test fails and names that command.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::reference::{body_motions, momentum};
use nalgebra::{DMatrix, Vector3};

/// The fetched robot URDFs; panics (the test fails, naming the command that fetches them)
/// if they are absent: a test that cannot run does not pass.
fn urdf_dir() -> PathBuf {
    let dir = std::env::var_os("EDM_ROBOT_URDF_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| edm_testkit::workspace_root().join("target/robot-urdfs"));
    let missing: Vec<&str> = ["panda", "ur5", "iiwa"]
        .into_iter()
        .filter(|r| !dir.join(format!("{r}.urdf")).is_file())
        .collect();
    assert!(
        missing.is_empty(),
        "robot URDFs {missing:?} missing in {}: run `tools/fetch-robot-urdfs.sh \
         target/robot-urdfs` (or `tools/test-all.sh`, which does), or point \
         EDM_ROBOT_URDF_DIR at a folder that has them",
        dir.display()
    );
    dir
}

/// A 1500 kg spacecraft carrying `robot` on its +x face.
fn spacecraft_with(
    robot: &str,
    dir: &std::path::Path,
    tmp: &std::path::Path,
) -> edm_model::BuildOutput {
    let toml = format!(
        r#"[model]
name = "{robot}_on_spacecraft"

[[link]]
name = "spacecraft"
mass_kg = 1500.0
com_m = [0.0, 0.0, 0.0]
inertia_kg_m2 = {{ xx = 900.0, yy = 1100.0, zz = 1200.0 }}

[[mount]]
urdf = "{}"
parent = "spacecraft"
origin_xyz_m = [1.2, 0.0, 0.0]
origin_rpy_rad = [0.0, 1.5707963267948966, 0.0]
"#,
        dir.join(format!("{robot}.urdf")).display()
    );
    let path = tmp.join(format!("{robot}_on_spacecraft.toml"));
    std::fs::write(&path, toml).unwrap();
    edm_model::load_model(&path).unwrap_or_else(|e| panic!("{robot}: {e}"))
}

#[test]
fn real_robot_urdfs_load_on_a_spacecraft_and_conserve_momentum() {
    let dir = urdf_dir();
    let tmp = std::env::temp_dir().join(format!("edm-real-robots-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // (robot, movable joints, mimic warnings)
    for (robot, dof, mimics) in [("panda", 9, 1), ("ur5", 6, 0), ("iiwa", 7, 0)] {
        let out = spacecraft_with(robot, &dir, &tmp);
        let model = out.model;
        assert_eq!(model.dof(), dof, "{robot}");
        assert_eq!(out.warnings.len(), mimics, "{robot}: {:?}", out.warnings);
        let mut ws = Workspace::new(&model);
        let mut r = rng(61);
        for _ in 0..20 {
            let q = random_q(&model, &mut r);
            let qd = random_vector(dof, &mut r, 1.0);
            evaluate(
                &model,
                &mut ws,
                JointState {
                    q: &q,
                    qd: &qd,
                    qdd: &vec![0.0; dof],
                },
            )
            .unwrap();
            assert_eq!(ws.rank(), 3, "{robot}: a real arm disturbs all three axes");
            assert_eq!(ws.nullity(), dof - 3);
            let twist = ws.z() * DMatrix::from_column_slice(dof, 1, &qd);
            let v = Vector3::new(twist[0], twist[1], twist[2]);
            let w = Vector3::new(twist[3], twist[4], twist[5]);
            let (p, l, scale) = momentum(&body_motions(&model, &q, &v, &w, &qd));
            assert!((p.norm() + l.norm()) / scale <= 1e-12, "{robot}: momentum");
        }
        eprintln!(
            "{robot}: {} bodies, {dof} joints, end effector {}",
            model.bodies().len(),
            model.frames()[model.end_effector()].name
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
