//! The Pinocchio fixtures of `tests/fixtures/pinocchio/`: their schema, loading them and our
//! model of the same URDF, mapping Pinocchio's joint order to ours, and the per-quantity
//! error report. Used by `pinocchio_crosscheck.rs`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use edm_model::Model;
use nalgebra::{DMatrix, Vector3};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
pub struct Fixture {
    pub pinocchio_version: String,
    pub model_file: String,
    model_fnv1a64: String,
    pub joint_names: Vec<String>,
    pub end_effector_frames: Vec<String>,
    pub samples: Vec<Sample>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct Sample {
    pub index: usize,
    pub spacecraft_pose: Pose,
    pub q: BTreeMap<String, f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub nu: Vec<f64>,
    pub nu_dot: Vec<f64>,
    pub mass_matrix: Vec<Vec<f64>>,
    pub z: Vec<Vec<f64>>,
    pub bias: Vec<f64>,
    pub rnea_tau: Vec<f64>,
    pub com_b: Vec<f64>,
    pub wheel_momentum_b: Vec<f64>,
    pub wheel_torque_b: Vec<f64>,
    pub frames: BTreeMap<String, FrameReference>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct Pose {
    pub translation_n: Vec<f64>,
    pub quaternion_xyzw: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct FrameReference {
    pub rotation_b: Vec<Vec<f64>>,
    pub translation_b: Vec<f64>,
    pub jacobian_lwa: Vec<Vec<f64>>,
}

pub fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn fixture_dir() -> PathBuf {
    manifest_dir().join("tests/fixtures/pinocchio")
}

pub fn workspace_root() -> PathBuf {
    manifest_dir().join("../..")
}

/// FNV-1a 64 of a file's bytes; `generate.py` stores the same hash of the URDF it read.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let r = rows.len();
    let c = rows.first().map_or(0, Vec::len);
    assert!(rows.iter().all(|row| row.len() == c), "ragged matrix");
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

pub fn vector3(v: &[f64]) -> Vector3<f64> {
    assert_eq!(v.len(), 3);
    Vector3::new(v[0], v[1], v[2])
}

/// ‖ours − reference‖_F / ‖reference‖_F (absolute if the reference is exactly zero).
pub fn rel(ours: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    assert_eq!(ours.shape(), reference.shape());
    let d = (ours - reference).norm();
    let r = reference.norm();
    if r == 0.0 { d } else { d / r }
}

pub fn rel_v(ours: &[f64], reference: &[f64]) -> f64 {
    rel(
        &DMatrix::from_column_slice(ours.len(), 1, ours),
        &DMatrix::from_column_slice(reference.len(), 1, reference),
    )
}

/// Maps Pinocchio's joint order to ours by name: `perm[p]` is our index of Pinocchio joint p.
pub struct Order {
    pub perm: Vec<usize>,
}

impl Order {
    pub fn new(model: &Model, pin_names: &[String]) -> Order {
        let ours: Vec<&str> = model.joint_names().collect();
        assert_eq!(
            ours.len(),
            pin_names.len(),
            "joint count differs: ours {ours:?}, Pinocchio {pin_names:?}"
        );
        let perm: Vec<usize> = pin_names
            .iter()
            .map(|name| {
                model
                    .joint_index(name)
                    .unwrap_or_else(|| panic!("Pinocchio joint '{name}' is not in our model"))
            })
            .collect();
        let mut seen = vec![false; perm.len()];
        for &j in &perm {
            assert!(!seen[j], "two Pinocchio joints map to our joint {j}");
            seen[j] = true;
        }
        Order { perm }
    }

    /// Generalized index (6 spacecraft coordinates, then joints) Pinocchio → ours.
    pub fn general(&self, i: usize) -> usize {
        if i < 6 { i } else { 6 + self.perm[i - 6] }
    }

    /// A (6+n)-vector in Pinocchio's order, in ours.
    pub fn general_vector(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; v.len()];
        for (i, x) in v.iter().enumerate() {
            out[self.general(i)] = *x;
        }
        out
    }

    /// An n-vector of joint values in Pinocchio's order, in ours.
    pub fn joint_vector(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; v.len()];
        for (p, x) in v.iter().enumerate() {
            out[self.perm[p]] = *x;
        }
        out
    }

    /// Rows and columns over generalized coordinates: a (6+n)² matrix.
    pub fn general_square(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(m.nrows(), m.ncols());
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                out[(self.general(r), self.general(c))] = m[(r, c)];
            }
        }
        out
    }

    /// Columns over generalized coordinates (rows untouched): 6×(6+n) Jacobians.
    pub fn general_columns(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(m.nrows(), m.ncols());
        for c in 0..m.ncols() {
            out.set_column(self.general(c), &m.column(c));
        }
        out
    }

    /// Columns over joints (rows untouched): 6×n matrices such as Z.
    pub fn joint_columns(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(m.nrows(), m.ncols());
        for c in 0..m.ncols() {
            out.set_column(self.perm[c], &m.column(c));
        }
        out
    }
}

/// Worst error per quantity over a model's samples, and the check of it.
#[derive(Default)]
pub struct Report {
    pub worst: BTreeMap<&'static str, (f64, f64, usize)>,
}

impl Report {
    pub fn record(&mut self, what: &'static str, tolerance: f64, sample: usize, err: f64) {
        assert!(
            err.is_finite(),
            "{what}: non-finite error in sample {sample}"
        );
        let e = self.worst.entry(what).or_insert((0.0, tolerance, sample));
        if err > e.0 {
            *e = (err, tolerance, sample);
        }
    }

    pub fn failures(&self) -> Vec<String> {
        self.worst
            .iter()
            .filter(|(_, (err, tol, _))| err > tol)
            .map(|(what, (err, tol, sample))| {
                format!("{what}: {err:.3e} > {tol:.0e} (sample {sample})")
            })
            .collect()
    }

    pub fn print(&self, name: &str) {
        eprintln!("{name}: worst relative error per quantity (tolerance, sample)");
        for (what, (err, tol, sample)) in &self.worst {
            let verdict = if err <= tol { "ok" } else { "FAIL" };
            eprintln!("  {what:<44} {err:9.2e}  (≤ {tol:.0e}, #{sample})  {verdict}");
        }
    }
}

pub fn load_fixture(stem: &str) -> Fixture {
    let path = fixture_dir().join(format!("{stem}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "missing Pinocchio fixture {} ({e}); regenerate it (tests/fixtures/pinocchio/README.md)",
            path.display()
        )
    });
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("cannot parse fixture {}: {e}", path.display()))
}

pub fn load_our_model(fixture: &Fixture, stem: &str) -> Model {
    let expected = format!("configs/models/{stem}.urdf");
    assert_eq!(
        fixture.model_file, expected,
        "fixture {stem} is for another model"
    );
    let path = workspace_root().join(&fixture.model_file);
    let bytes = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("missing model file {}: {e}", path.display()));
    assert_eq!(
        format!("{:016x}", fnv1a64(&bytes)),
        fixture.model_fnv1a64,
        "{} changed since its Pinocchio fixture was generated: regenerate the fixtures \
         (tests/fixtures/pinocchio/README.md)",
        path.display()
    );
    let out = edm_model::load_model(&path)
        .unwrap_or_else(|e| panic!("our loader rejects {}: {e}", path.display()));
    for w in &out.warnings {
        eprintln!("{stem}: loader warning: {w}");
    }
    out.model
}
