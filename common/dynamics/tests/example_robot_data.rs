//! Every robot description that the `example-robot-data` package ships and Pinocchio loads
//! loads here too (warnings allowed: CAD inertias that no rigid body can have), and its `Z2`
//! agrees with Pinocchio's.
//!
//! The URDFs are third-party files fetched by `tools/fetch-robot-urdfs.sh` (CI runs it) into
//! `target/robot-urdfs/example-robot-data` (or `$EDM_ROBOT_URDF_DIR/example-robot-data`); the
//! test fails, naming that command, when they are missing. The reference values
//! (`fixtures/example_robot_data/z2.json`) were made by `generate.py` beside them with
//! Pinocchio: a free flyer at the URDF root link (the spacecraft), `Z = −A⁻¹B` from
//! `pin.crba` in the LOCAL convention (spacecraft body axes), at q = 0 and two seeded random
//! configurations within the limits.
//!
//! Tolerance: both sides are exact, non-iterative double-precision algorithms reading the
//! same decimals, so they differ by rounding amplified by the conditioning of `A` (the
//! measured worst relative error is printed with `--nocapture`). The acceptance bound is
//! 1e-9 relative (Frobenius); any modelling error (a wrong axis, a dropped inertia, a fixed
//! joint merged into the wrong body, a joint mismatched by name) is orders of magnitude
//! above it; `a_perturbed_z2_fails_the_comparison` shows the comparison can fail.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use edm_dynamics::{JointState, Workspace, evaluate};
use nalgebra::DMatrix;
use serde::Deserialize;

/// ‖Z2_ours − Z2_pin‖_F / ‖Z2_pin‖_F, the acceptance criterion.
const TOL_Z2: f64 = 1e-9;
/// example-robot-data 6.0.0 ships 69 URDFs; Pinocchio 4.1.0 loads 68 of them, 66 with joints.
const MIN_ROBOTS: usize = 68;

#[derive(Debug, Deserialize)]
struct Fixture {
    example_robot_data_version: String,
    pinocchio_version: String,
    not_loaded: BTreeMap<String, String>,
    robots: Vec<Robot>,
}

#[derive(Debug, Deserialize)]
struct Robot {
    urdf: String,
    fnv1a64: String,
    joint_names: Vec<String>,
    samples: Vec<Sample>,
}

#[derive(Debug, Deserialize)]
struct Sample {
    q: BTreeMap<String, f64>,
    z2: Vec<Vec<f64>>,
}

fn fixture() -> Fixture {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/example_robot_data/z2.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The fetched `robots/` folder of example-robot-data; panics (the test fails) if absent.
fn robots_dir() -> PathBuf {
    let base = std::env::var_os("EDM_ROBOT_URDF_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| edm_testkit::workspace_root().join("target/robot-urdfs"));
    let dir = base.join("example-robot-data");
    assert!(
        dir.join("COMPLETE").is_file(),
        "the example-robot-data URDFs are missing in {}: run tools/fetch-robot-urdfs.sh",
        dir.display()
    );
    dir
}

fn fnv1a64(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn urdfs_under(dir: &Path, root: &Path, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            urdfs_under(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "urdf") {
            out.push(path.strip_prefix(root).unwrap().display().to_string());
        }
    }
}

/// Relative Frobenius distance of our Z2 (columns in our joint order) to Pinocchio's
/// (columns in `names` order).
fn z2_error(
    ours: &DMatrix<f64>,
    model: &edm_model::Model,
    names: &[String],
    pin: &[Vec<f64>],
) -> f64 {
    let mut diff = 0.0;
    let mut norm = 0.0;
    for (c, name) in names.iter().enumerate() {
        let k = model.joint_index(name).unwrap();
        for r in 0..3 {
            diff += (ours[(r, k)] - pin[r][c]).powi(2);
            norm += pin[r][c].powi(2);
        }
    }
    (diff / norm).sqrt()
}

#[test]
fn every_description_pinocchio_loads_loads_and_agrees_on_z2() {
    let dir = robots_dir();
    let fx = fixture();
    assert!(
        fx.robots.len() >= MIN_ROBOTS,
        "{} robots in the fixture",
        fx.robots.len()
    );
    // The fixture covers every fetched file: a new file needs a new fixture.
    let mut files = Vec::new();
    urdfs_under(&dir, &dir, &mut files);
    files.sort();
    let mut covered: Vec<String> = fx
        .robots
        .iter()
        .map(|r| r.urdf.clone())
        .chain(fx.not_loaded.keys().cloned())
        .collect();
    covered.sort();
    assert_eq!(
        files, covered,
        "fetched URDFs vs. the fixture: regenerate it (generate.py)"
    );

    let mut worst = (0.0_f64, String::new());
    let mut warned = Vec::new();
    let mut refused = Vec::new();
    let mut jointless = Vec::new();
    for robot in &fx.robots {
        let path = dir.join(&robot.urdf);
        let text = std::fs::read(&path).unwrap();
        assert_eq!(
            format!("{:016x}", fnv1a64(&text)),
            robot.fnv1a64,
            "{}: the file differs from the one the fixture was made from",
            robot.urdf
        );
        let loaded = edm_model::load_model(&path);
        if robot.joint_names.is_empty() {
            // No joint, no arm: Z2 would be 3×0. Refused on purpose, with that reason.
            let err = loaded
                .err()
                .unwrap_or_else(|| panic!("{}: loads", robot.urdf));
            assert_eq!(err.problem(), Some(&edm_model::Problem::NoJoints), "{err}");
            jointless.push(robot.urdf.clone());
            continue;
        }
        let out = match loaded {
            Ok(out) => out,
            Err(e) => {
                refused.push(format!("{}: {e}", robot.urdf));
                continue;
            }
        };
        let model = out.model;
        if !out.warnings.is_empty() {
            warned.push(format!("{} ({})", robot.urdf, out.warnings.len()));
        }
        let mut ours: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
        let mut theirs = robot.joint_names.clone();
        ours.sort();
        theirs.sort();
        assert_eq!(ours, theirs, "{}: movable joints", robot.urdf);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        for (s, sample) in robot.samples.iter().enumerate() {
            let q: Vec<f64> = model.joints().iter().map(|j| sample.q[&j.name]).collect();
            let zeros = vec![0.0; n];
            evaluate(
                &model,
                &mut ws,
                JointState {
                    q: &q,
                    qd: &zeros,
                    qdd: &zeros,
                },
            )
            .unwrap_or_else(|e| panic!("{} sample {s}: {e}", robot.urdf));
            let z2 = ws.z2().into_owned();
            assert!(
                z2.iter().all(|x| x.is_finite()),
                "{}: finite Z2",
                robot.urdf
            );
            let err = z2_error(&z2, &model, &robot.joint_names, &sample.z2);
            assert!(
                err <= TOL_Z2,
                "{} sample {s}: Z2 differs from Pinocchio's by {err:e} (relative)",
                robot.urdf
            );
            if err > worst.0 {
                worst = (err, format!("{} sample {s}", robot.urdf));
            }
        }
    }
    assert!(
        refused.is_empty(),
        "Pinocchio loads these, we refuse them:\n{}",
        refused.join("\n")
    );
    // The two drones (hector, iris) have no joint at all.
    assert!(jointless.len() <= 2, "jointless: {jointless:?}");
    eprintln!(
        "{} robots of example-robot-data {} agree with Pinocchio {} (worst relative Z2 error \
         {:e}, {}); refused for having no joint: {jointless:?}; loaded with warnings: {}",
        fx.robots.len() - jointless.len(),
        fx.example_robot_data_version,
        fx.pinocchio_version,
        worst.0,
        worst.1,
        warned.join(", ")
    );
}

#[test]
fn a_perturbed_z2_fails_the_comparison() {
    let dir = robots_dir();
    let fx = fixture();
    let robot = fx
        .robots
        .iter()
        .find(|r| r.urdf.ends_with("panda.urdf"))
        .unwrap();
    let model = edm_model::load_model(dir.join(&robot.urdf)).unwrap().model;
    let sample = &robot.samples[1];
    let q: Vec<f64> = model.joints().iter().map(|j| sample.q[&j.name]).collect();
    let zeros = vec![0.0; model.dof()];
    let mut ws = Workspace::new(&model);
    evaluate(
        &model,
        &mut ws,
        JointState {
            q: &q,
            qd: &zeros,
            qdd: &zeros,
        },
    )
    .unwrap();
    let z2 = ws.z2().into_owned();
    assert!(z2_error(&z2, &model, &robot.joint_names, &sample.z2) <= TOL_Z2);
    // One entry off by 10× the tolerance (relative to the whole matrix) must fail.
    let mut bumped = z2.clone();
    bumped[(1, 2)] += 10.0 * TOL_Z2 * z2.norm();
    assert!(z2_error(&bumped, &model, &robot.joint_names, &sample.z2) > TOL_Z2);
}
