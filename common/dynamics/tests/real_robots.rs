//! URDFs of real robots (Franka Panda, UR5, KUKA iiwa), mounted on a spacecraft with the
//! native format's `[[mount]]`, load and give physically consistent results, and their `Z2`
//! agrees with Pinocchio's for the same mounted system.
//!
//! The URDFs are third-party files fetched by `tools/fetch-robot-urdfs.sh` (`tools/test-all.sh`
//! and CI run it). If they are absent the tests fail and name that command.
//!
//! Two kinds of check. `real_robot_urdfs_load_on_a_spacecraft_and_conserve_momentum` checks
//! properties computed from our own built model (momentum conservation, rank), which a
//! modelling error shared by the kernel and that check would not reveal. The independent
//! reference is `fixtures/real_robots/z2.json`, made by `generate.py` beside it: Pinocchio
//! builds the system itself (a free flyer carrying the spacecraft body, the URDF read by its
//! own parser and appended at the mount placement) and computes `Z = −A⁻¹B` from `pin.crba`
//! in the LOCAL convention (spacecraft body axes) at q = 0 and two seeded configurations
//! within the limits.
//!
//! Tolerance: both sides are exact, non-iterative double-precision algorithms reading the
//! same decimals, so they differ by rounding amplified by the conditioning of `A` (the
//! measured worst relative error per robot is printed with `--nocapture`). The acceptance
//! bound is 1e-9 relative (Frobenius), as for the other Pinocchio fixtures; a modelling
//! error (a wrong mount rotation, a dropped root-link inertia, a joint matched to the wrong
//! name) is orders of magnitude above it, and
//! `a_perturbed_z2_or_a_wrong_mount_rotation_fails_the_comparison` shows the comparison can
//! fail.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::reference::{body_motions, momentum};
use nalgebra::{DMatrix, Vector3};
use serde::Deserialize;

/// ‖Z2_ours − Z2_pin‖_F / ‖Z2_pin‖_F, the acceptance bound (see the module comment).
const TOL_Z2: f64 = 1e-9;
/// The spacecraft: mass (kg), centre of mass (m, spacecraft frame) and the principal
/// inertia about it (kg·m², spacecraft body axes). `generate.py` uses the same numbers and
/// stores them; the test checks that the fixture's copy is these.
const SPACECRAFT_MASS_KG: f64 = 1500.0;
const SPACECRAFT_COM_M: [f64; 3] = [0.0, 0.0, 0.0];
const SPACECRAFT_INERTIA_KG_M2: [f64; 3] = [900.0, 1100.0, 1200.0];
/// Where the robot's root link sits: origin (m) and URDF roll-pitch-yaw (rad) of the root
/// link frame in the spacecraft frame (on its +x face, the arm's z axis along +x).
const MOUNT_XYZ_M: [f64; 3] = [1.2, 0.0, 0.0];
const MOUNT_RPY_RAD: [f64; 3] = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
/// The robots, in the fixture's order.
const ROBOTS: [&str; 3] = ["panda", "ur5", "iiwa"];

#[derive(Debug, Deserialize)]
struct Fixture {
    pinocchio_version: String,
    spacecraft: SpacecraftFixture,
    mount: MountFixture,
    robots: Vec<RobotFixture>,
}

#[derive(Debug, Deserialize)]
struct SpacecraftFixture {
    mass_kg: f64,
    com_m: [f64; 3],
    inertia_diag_kg_m2: [f64; 3],
}

#[derive(Debug, Deserialize)]
struct MountFixture {
    origin_xyz_m: [f64; 3],
    origin_rpy_rad: [f64; 3],
}

#[derive(Debug, Deserialize)]
struct RobotFixture {
    robot: String,
    urdf: String,
    fnv1a64: String,
    /// Spacecraft plus arm, kg, as Pinocchio's model of the system has it.
    system_mass_kg: f64,
    /// Pinocchio's joint order: the columns of every `z2`.
    joint_names: Vec<String>,
    samples: Vec<SampleFixture>,
}

#[derive(Debug, Deserialize)]
struct SampleFixture {
    /// Joint positions by name, rad or m.
    q: BTreeMap<String, f64>,
    /// 3×n rows [ωx, ωy, ωz] (rad/s per joint rate, spacecraft body axes).
    z2: Vec<Vec<f64>>,
}

fn fixture() -> Fixture {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/real_robots/z2.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn fnv1a64(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A scratch folder for the generated TOML files, one per test (tests run in parallel).
fn scratch(test: &str) -> PathBuf {
    let tmp = std::env::temp_dir().join(format!("edm-real-robots-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    tmp
}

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

/// The 1500 kg spacecraft of the `SPACECRAFT_*` constants carrying `robot` on its +x face,
/// its root link at `MOUNT_XYZ_M` with roll-pitch-yaw `rpy` (rad; `MOUNT_RPY_RAD` but for
/// the test that a wrong rotation fails).
fn spacecraft_with(robot: &str, dir: &Path, tmp: &Path, rpy: [f64; 3]) -> edm_model::BuildOutput {
    let [ixx, iyy, izz] = SPACECRAFT_INERTIA_KG_M2;
    // `{:?}` prints an f64 with the shortest decimals that read back to it exactly.
    let toml = format!(
        r#"[model]
name = "{robot}_on_spacecraft"

[[link]]
name = "spacecraft"
mass_kg = {SPACECRAFT_MASS_KG:?}
com_m = {SPACECRAFT_COM_M:?}
inertia_kg_m2 = {{ xx = {ixx:?}, yy = {iyy:?}, zz = {izz:?} }}

[[mount]]
urdf = "{}"
parent = "spacecraft"
origin_xyz_m = {MOUNT_XYZ_M:?}
origin_rpy_rad = {rpy:?}
"#,
        dir.join(format!("{robot}.urdf")).display()
    );
    let path = tmp.join(format!("{robot}_on_spacecraft.toml"));
    std::fs::write(&path, toml).unwrap();
    edm_model::load_model(&path).unwrap_or_else(|e| panic!("{robot}: {e}"))
}

/// `Z2` (3×n, rad/s per joint rate, spacecraft body axes; columns in our joint order) at the
/// joint positions `q` given by name.
fn z2_at(model: &edm_model::Model, q: &BTreeMap<String, f64>) -> DMatrix<f64> {
    let q: Vec<f64> = model.joints().iter().map(|j| q[&j.name]).collect();
    let zeros = vec![0.0; model.dof()];
    let mut ws = Workspace::new(model);
    evaluate(
        model,
        &mut ws,
        JointState {
            q: &q,
            qd: &zeros,
            qdd: &zeros,
        },
    )
    .unwrap();
    ws.z2().into_owned()
}

/// ‖Z2_ours − Z2_pin‖_F / ‖Z2_pin‖_F, our columns matched to Pinocchio's (`names`) by name.
fn z2_error(
    ours: &DMatrix<f64>,
    model: &edm_model::Model,
    names: &[String],
    pin: &[Vec<f64>],
) -> f64 {
    assert_eq!(pin.len(), 3, "Z2 has three rows");
    let mut diff = 0.0;
    let mut norm = 0.0;
    for (c, name) in names.iter().enumerate() {
        let k = model
            .joint_index(name)
            .unwrap_or_else(|| panic!("Pinocchio's joint {name} is not in our model"));
        for r in 0..3 {
            diff += (ours[(r, k)] - pin[r][c]).powi(2);
            norm += pin[r][c].powi(2);
        }
    }
    (diff / norm).sqrt()
}

#[test]
fn real_robot_urdfs_load_on_a_spacecraft_and_conserve_momentum() {
    let dir = urdf_dir();
    let tmp = scratch("momentum");
    // (robot, movable joints, mimic warnings)
    for (robot, dof, mimics) in [("panda", 9, 1), ("ur5", 6, 0), ("iiwa", 7, 0)] {
        let out = spacecraft_with(robot, &dir, &tmp, MOUNT_RPY_RAD);
        let model = out.model;
        assert_eq!(model.dof(), dof, "{robot}");
        // The mimic warnings; the end-effector choice (the URDF's tool link or a guess) is
        // not what this test is about.
        let physical = out
            .warnings
            .iter()
            .filter(|w| !w.is_end_effector_choice())
            .count();
        assert_eq!(physical, mimics, "{robot}: {:?}", out.warnings);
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

#[test]
fn the_mounted_robots_z2_agrees_with_pinocchio_building_the_same_system() {
    let dir = urdf_dir();
    let tmp = scratch("pinocchio");
    let fx = fixture();
    // Pinocchio built the system from these numbers: they must be the ones our TOML has.
    assert_eq!(fx.spacecraft.mass_kg, SPACECRAFT_MASS_KG);
    assert_eq!(fx.spacecraft.com_m, SPACECRAFT_COM_M);
    assert_eq!(fx.spacecraft.inertia_diag_kg_m2, SPACECRAFT_INERTIA_KG_M2);
    assert_eq!(fx.mount.origin_xyz_m, MOUNT_XYZ_M);
    assert_eq!(fx.mount.origin_rpy_rad, MOUNT_RPY_RAD);
    let names: Vec<&str> = fx.robots.iter().map(|r| r.robot.as_str()).collect();
    assert_eq!(names, ROBOTS, "robots in the fixture");
    let mut report = Vec::new();
    for robot in &fx.robots {
        let text = std::fs::read(dir.join(&robot.urdf)).unwrap();
        assert_eq!(
            format!("{:016x}", fnv1a64(&text)),
            robot.fnv1a64,
            "{}: the file differs from the one the fixture was made from (regenerate it: \
             fixtures/real_robots/README.md)",
            robot.urdf
        );
        let model = spacecraft_with(&robot.robot, &dir, &tmp, MOUNT_RPY_RAD).model;
        // The same movable joints under the same names (the mount keeps the URDF's names;
        // the Panda's mimic finger is an independent joint on both sides).
        let mut ours: Vec<&str> = model.joint_names().collect();
        let mut theirs: Vec<&str> = robot.joint_names.iter().map(String::as_str).collect();
        ours.sort_unstable();
        theirs.sort_unstable();
        assert_eq!(ours, theirs, "{}: movable joints", robot.robot);
        let mass_err = (model.total_mass() - robot.system_mass_kg).abs() / robot.system_mass_kg;
        assert!(
            mass_err <= 1e-12,
            "{}: system mass {mass_err:e}",
            robot.robot
        );
        assert_eq!(robot.samples.len(), 3, "{}: samples", robot.robot);
        let mut worst = (0.0_f64, 0);
        for (s, sample) in robot.samples.iter().enumerate() {
            let z2 = z2_at(&model, &sample.q);
            assert!(
                z2.iter().all(|x| x.is_finite()),
                "{}: finite Z2",
                robot.robot
            );
            let err = z2_error(&z2, &model, &robot.joint_names, &sample.z2);
            assert!(
                err <= TOL_Z2,
                "{} sample {s}: Z2 differs from Pinocchio's by {err:e} (relative)",
                robot.robot
            );
            if err >= worst.0 {
                worst = (err, s);
            }
        }
        report.push(format!(
            "{}: worst relative Z2 error {:.1e} (sample {})",
            robot.robot, worst.0, worst.1
        ));
    }
    eprintln!(
        "mounted robots vs. Pinocchio {}: {}",
        fx.pinocchio_version,
        report.join("; ")
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_perturbed_z2_or_a_wrong_mount_rotation_fails_the_comparison() {
    let dir = urdf_dir();
    let tmp = scratch("fails");
    let fx = fixture();
    let robot = fx.robots.iter().find(|r| r.robot == "panda").unwrap();
    let sample = &robot.samples[1];
    let model = spacecraft_with("panda", &dir, &tmp, MOUNT_RPY_RAD).model;
    let z2 = z2_at(&model, &sample.q);
    assert!(z2_error(&z2, &model, &robot.joint_names, &sample.z2) <= TOL_Z2);
    // One entry off by 10× the tolerance (relative to the whole matrix) must fail.
    let mut bumped = z2.clone();
    bumped[(1, 2)] += 10.0 * TOL_Z2 * z2.norm();
    assert!(z2_error(&bumped, &model, &robot.joint_names, &sample.z2) > TOL_Z2);
    // The arm mounted without the pitch, or pitched the other way, must fail by far.
    for rpy in [[0.0, 0.0, 0.0], [0.0, -MOUNT_RPY_RAD[1], 0.0]] {
        let wrong = spacecraft_with("panda", &dir, &tmp, rpy).model;
        let err = z2_error(
            &z2_at(&wrong, &sample.q),
            &wrong,
            &robot.joint_names,
            &sample.z2,
        );
        assert!(err > 1e3 * TOL_Z2, "mount rpy {rpy:?}: error only {err:e}");
        eprintln!("panda mounted with rpy {rpy:?}: relative Z2 error {err:.2e} (fails)");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
