//! Cross-check of the dynamics kernel against Pinocchio, an independent rigid-body library.
//!
//! The fixtures in `tests/fixtures/pinocchio/*.json` were produced by `generate.py` beside
//! them (see its README): Pinocchio loads each shipped URDF with a free-flyer root and
//! evaluates H (crba), the zero-gravity bias (nonLinearEffects), inverse dynamics (rnea),
//! Z = −A⁻¹B, the centre of mass, the wheel terms and end-effector placements and Jacobians
//! at seeded random states. Here our own URDF loader and kernel evaluate the same states and
//! every quantity must agree.
//!
//! Pinocchio's joint order is mapped to ours by joint name; nothing assumes the orders agree.
//!
//! Tolerances: both sides are exact, non-iterative algorithms in double precision reading the
//! same decimal numbers from the same file, so they differ only by rounding: a few ulps per
//! operation, amplified by the conditioning of what is compared (κ(A) ≤ 50 for the shipped
//! models, so Z = −A⁻¹B loses almost nothing; H and the bias mix spacecraft terms of ~1e3
//! with arm terms of ~1e-2, which is why D, the joint rows of the bias and the Jacobian
//! columns are also checked on their own). The measured relative errors are ≤ ~1e-14 (printed
//! with `--nocapture`). A bound of 1e-10 relative (Frobenius) keeps a margin of ~10⁴ over
//! rounding, yet any modelling or convention error (a wrong axis, a frame mix-up, a dropped
//! product of inertia, a sign, a joint mismatched by name, an inertia off in its 6th digit)
//! shows up at 1e-7 or far above, so it cannot pass; the self-tests at the end show that an
//! error of 10× the tolerance fails. The Z2 bound is the acceptance criterion.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

mod pinocchio;

use std::path::Path;

use edm_dynamics::{JointState, Workspace, crba, evaluate, jacobian, rnea};
use edm_model::Model;
use nalgebra::{DMatrix, DVector, Matrix3};
use pinocchio::{
    Fixture, Order, Report, Sample, fixture_dir, fnv1a64, load_fixture, load_our_model, matrix,
    rel, rel_v, vector3, workspace_root,
};

/// Every shipped URDF model with its end-effector frames. Each must have a fixture.
const MODELS: &[(&str, &[&str])] = &[
    ("table1_two_link", &["tip"]),
    ("table2_three_link", &["tip"]),
    ("spatial_three_link", &["tool"]),
    ("arm7_large_spacecraft", &["tool"]),
    ("dual_arm", &["left_tool", "right_tool"]),
];

/// ‖Z2_ours − Z2_pin‖_F / ‖Z2_pin‖_F: the acceptance criterion.
const TOL_Z2: f64 = 1e-10;
/// Every other quantity, relative (Frobenius); see the module comment.
const TOL: f64 = 1e-10;
/// Fewest samples a fixture must hold, and fewest with a non-identity spacecraft pose.
const MIN_SAMPLES: usize = 10;
const MIN_RANDOM_POSE_SAMPLES: usize = 1;

/// Loads a model's fixture and our model, compares, prints the errors and fails on any excess.
fn check_model(stem: &str) {
    let fixture = load_fixture(stem);
    let model = load_our_model(&fixture, stem);
    let report = compare(stem, &fixture, &model);
    report.print(stem);
    let failures = report.failures();
    assert!(
        failures.is_empty(),
        "{stem}: kernel disagrees with Pinocchio:\n  {}",
        failures.join("\n  ")
    );
}

/// Evaluates every fixture sample with our kernel and records the errors.
fn compare(stem: &str, fixture: &Fixture, model: &Model) -> Report {
    let ee_frames = frames_of(stem);
    let n = model.dof();
    let order = Order::new(model, &fixture.joint_names);
    assert_eq!(
        fixture.end_effector_frames, ee_frames,
        "{stem}: fixture end-effector frames"
    );
    assert!(
        fixture.samples.len() >= MIN_SAMPLES,
        "{stem}: only {} samples",
        fixture.samples.len()
    );
    let random_poses = fixture
        .samples
        .iter()
        .filter(|s| {
            let p = &s.spacecraft_pose;
            p.translation_n.iter().any(|x| *x != 0.0) || p.quaternion_xyzw[3].abs() != 1.0
        })
        .count();
    assert!(
        random_poses >= MIN_RANDOM_POSE_SAMPLES,
        "{stem}: no sample with a random spacecraft pose"
    );
    eprintln!(
        "{stem}: Pinocchio {}, {} samples ({random_poses} at a random spacecraft pose), \
         Pinocchio order {:?}, ours {:?}",
        fixture.pinocchio_version,
        fixture.samples.len(),
        fixture.joint_names,
        model.joint_names().collect::<Vec<_>>()
    );

    let frames: Vec<(&str, usize)> = ee_frames
        .iter()
        .map(|f| {
            let index = model
                .frame_index(f)
                .unwrap_or_else(|| panic!("{stem}: our model has no frame '{f}'"));
            (*f, index)
        })
        .collect();

    let mut ws = Workspace::new(model);
    let mut report = Report::default();
    let mut jac = DMatrix::zeros(6, n);
    let mut jac_star = DMatrix::zeros(6, n);
    for s in &fixture.samples {
        let k = s.index;
        for v in [&s.qd, &s.qdd] {
            assert_eq!(v.len(), n, "{stem} #{k}: joint vector length");
        }
        for v in [&s.nu, &s.nu_dot, &s.bias, &s.rnea_tau] {
            assert_eq!(v.len(), 6 + n, "{stem} #{k}: generalized vector length");
        }
        assert_eq!(s.q.len(), n, "{stem} #{k}: q has {} joints", s.q.len());
        let q: Vec<f64> = model
            .joint_names()
            .map(|name| {
                *s.q.get(name)
                    .unwrap_or_else(|| panic!("{stem} #{k}: no q for joint '{name}'"))
            })
            .collect();
        let qd = order.joint_vector(&s.qd);
        let qdd = order.joint_vector(&s.qdd);
        let nu = order.general_vector(&s.nu);
        let nu_dot = order.general_vector(&s.nu_dot);
        assert_eq!(&nu[6..], &qd[..], "{stem} #{k}: ν's joint part is q̇");

        // ---- reference values in our order ----
        let h_ref = order.general_square(&matrix(&s.mass_matrix));
        assert_eq!(h_ref.shape(), (6 + n, 6 + n));
        let z_ref = order.joint_columns(&matrix(&s.z));
        assert_eq!(z_ref.shape(), (6, n));
        let bias_ref = order.general_vector(&s.bias);
        let tau_ref = order.general_vector(&s.rnea_tau);

        // ---- A, B, Z, wheel terms: the per-cycle evaluation ----
        evaluate(
            model,
            &mut ws,
            JointState {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            },
        )
        .unwrap_or_else(|e| panic!("{stem} #{k}: evaluate: {e}"));
        let a = DMatrix::from_fn(6, 6, |r, c| ws.a()[(r, c)]);
        report.record("A", TOL, k, rel(&a, &h_ref.view((0, 0), (6, 6)).into()));
        report.record("B", TOL, k, rel(ws.b(), &h_ref.view((0, 6), (6, n)).into()));
        report.record(
            "Z2 (acceptance)",
            TOL_Z2,
            k,
            rel(&ws.z2().into(), &z_ref.rows(3, 3).into()),
        );
        report.record("Z1", TOL, k, rel(&ws.z1().into(), &z_ref.rows(0, 3).into()));
        report.record("Z", TOL, k, rel(ws.z(), &z_ref));
        report.record(
            "system centre of mass",
            TOL,
            k,
            rel_v(ws.system_com_b().as_slice(), &s.com_b),
        );
        report.record(
            "wheel momentum h_w = S Z2 q̇",
            TOL,
            k,
            rel_v(ws.wheel_momentum_b().as_slice(), &s.wheel_momentum_b),
        );
        report.record(
            "wheel torque τ_w = d/dt h_w",
            TOL,
            k,
            rel_v(ws.wheel_torque_b().as_slice(), &s.wheel_torque_b),
        );

        // ---- frames: placement, spacecraft-held and generalized Jacobians ----
        for &(name, index) in &frames {
            let reference = s
                .frames
                .get(name)
                .unwrap_or_else(|| panic!("{stem} #{k}: fixture lacks frame '{name}'"));
            let placement = jacobian::frame_placement_b(model, &ws, index)
                .unwrap_or_else(|e| panic!("{stem} #{k}: {e}"));
            let rot_ref = matrix(&reference.rotation_b);
            let rot = DMatrix::from_fn(3, 3, |r, c| placement.rot[(r, c)]);
            // ‖R‖_F = √3 for both: relative and absolute differ by a constant only.
            report.record("end-effector rotation", TOL, k, rel(&rot, &rot_ref));
            let p_ref = vector3(&reference.translation_b);
            report.record(
                "end-effector position",
                TOL,
                k,
                rel_v(placement.pos.as_slice(), p_ref.as_slice()),
            );

            let j_ref = order.general_columns(&matrix(&reference.jacobian_lwa));
            assert_eq!(j_ref.shape(), (6, 6 + n));
            let j_s: DMatrix<f64> = j_ref.columns(0, 6).into();
            let j_m: DMatrix<f64> = j_ref.columns(6, n).into();
            // Pinocchio's spacecraft columns at pose identity must be the rigid transport
            // [[I, −[p]×], [0, I]] that our generalized Jacobian assumes (v_f = v + ω × p).
            let mut transport = DMatrix::<f64>::identity(6, 6);
            let px = p_ref.cross_matrix();
            for r in 0..3 {
                for c in 0..3 {
                    transport[(r, 3 + c)] = -px[(r, c)];
                }
            }
            report.record(
                "Jacobian spacecraft columns J_s",
                TOL,
                k,
                rel(&transport, &j_s),
            );

            jacobian::frame_jacobian_fixed_base(model, &ws, index, &mut jac)
                .unwrap_or_else(|e| panic!("{stem} #{k}: {e}"));
            report.record("Jacobian joint columns J_m", TOL, k, rel(&jac, &j_m));
            jacobian::generalized_jacobian(model, &ws, index, &mut jac_star)
                .unwrap_or_else(|e| panic!("{stem} #{k}: {e}"));
            let j_star_ref = &j_m + &j_s * &z_ref;
            report.record(
                "generalized Jacobian J* = J_m + J_s Z",
                TOL,
                k,
                rel(&jac_star, &j_star_ref),
            );
        }

        // ---- full H ----
        crba::mass_matrix(model, &mut ws, &q).unwrap_or_else(|e| panic!("{stem} #{k}: crba: {e}"));
        let h = ws.mass_matrix().clone();
        report.record("H", TOL, k, rel(&h, &h_ref));
        report.record(
            "H joint block D",
            TOL,
            k,
            rel(
                &h.view((6, 6), (n, n)).into(),
                &h_ref.view((6, 6), (n, n)).into(),
            ),
        );
        // Symmetric up to rounding (rotated inertias R I Rᵀ are not bit-symmetric).
        report.record("H asymmetry ‖H − Hᵀ‖/‖H‖", TOL, k, rel(&h, &h.transpose()));

        // ---- bias C(q, ν) ν (zero gravity) and inverse dynamics H ν̇ + C ν ----
        rnea::bias_forces(model, &mut ws, &q, &nu)
            .unwrap_or_else(|e| panic!("{stem} #{k}: rnea: {e}"));
        let bias = ws.bias().clone();
        report.record("bias C(q,ν)ν", TOL, k, rel_v(bias.as_slice(), &bias_ref));
        report.record(
            "bias, spacecraft rows",
            TOL,
            k,
            rel_v(&bias.as_slice()[..6], &bias_ref[..6]),
        );
        report.record(
            "bias, joint rows",
            TOL,
            k,
            rel_v(&bias.as_slice()[6..], &bias_ref[6..]),
        );
        let tau: DVector<f64> = &h * DVector::from_column_slice(&nu_dot) + &bias;
        report.record(
            "inverse dynamics H ν̇ + C ν",
            TOL,
            k,
            rel_v(tau.as_slice(), &tau_ref),
        );
    }
    report
}

#[test]
fn every_model_has_a_fixture_and_every_fixture_a_model() {
    let dir = fixture_dir();
    let entries = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("missing fixture directory {}: {e}", dir.display()));
    let mut found: Vec<String> = entries
        .map(|e| e.expect("readable fixture directory").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| {
            p.file_stem()
                .expect("a file name")
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    found.sort();
    let mut expected: Vec<String> = MODELS.iter().map(|(m, _)| (*m).to_owned()).collect();
    expected.sort();
    assert_eq!(
        found,
        expected,
        "fixtures in {} and the models this test checks differ",
        dir.display()
    );
    for (stem, _) in MODELS {
        let urdf = workspace_root().join(format!("configs/models/{stem}.urdf"));
        assert!(
            Path::new(&urdf).is_file(),
            "missing model {}",
            urdf.display()
        );
    }
}

fn frames_of(stem: &str) -> &'static [&'static str] {
    MODELS
        .iter()
        .find(|(m, _)| *m == stem)
        .map(|(_, f)| *f)
        .unwrap_or_else(|| panic!("{stem} is not in MODELS"))
}

#[test]
fn table1_two_link_matches_pinocchio() {
    check_model("table1_two_link");
}

#[test]
fn table2_three_link_matches_pinocchio() {
    check_model("table2_three_link");
}

#[test]
fn spatial_three_link_matches_pinocchio() {
    check_model("spatial_three_link");
}

#[test]
fn arm7_large_spacecraft_matches_pinocchio() {
    check_model("arm7_large_spacecraft");
}

#[test]
fn dual_arm_matches_pinocchio() {
    check_model("dual_arm");
}

/// The fixture as if Pinocchio had ordered its joints differently: new joint `p` is old joint
/// `order[p]`. Every joint-indexed row and column moves; `q` is keyed by name and stays.
fn reorder(fixture: &Fixture, order: &[usize]) -> Fixture {
    let general = |i: usize| if i < 6 { i } else { 6 + order[i - 6] };
    let joints = |v: &[f64]| order.iter().map(|&o| v[o]).collect::<Vec<f64>>();
    let gen_vec = |v: &[f64]| (0..v.len()).map(|i| v[general(i)]).collect::<Vec<f64>>();
    let cols = |m: &[Vec<f64>], map: &dyn Fn(usize) -> usize| {
        m.iter()
            .map(|row| (0..row.len()).map(|c| row[map(c)]).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    let mut out = fixture.clone();
    out.joint_names = order
        .iter()
        .map(|&o| fixture.joint_names[o].clone())
        .collect();
    for s in &mut out.samples {
        s.qd = joints(&s.qd);
        s.qdd = joints(&s.qdd);
        s.nu = gen_vec(&s.nu);
        s.nu_dot = gen_vec(&s.nu_dot);
        s.bias = gen_vec(&s.bias);
        s.rnea_tau = gen_vec(&s.rnea_tau);
        let h = &s.mass_matrix;
        s.mass_matrix = (0..h.len())
            .map(|r| (0..h.len()).map(|c| h[general(r)][general(c)]).collect())
            .collect();
        s.z = cols(&s.z, &|c| order[c]);
        for f in s.frames.values_mut() {
            f.jacobian_lwa = cols(&f.jacobian_lwa, &general);
        }
    }
    out
}

fn fixture_and_model(stem: &str) -> (Fixture, Model) {
    let fixture = load_fixture(stem);
    let model = load_our_model(&fixture, stem);
    (fixture, model)
}

#[test]
fn a_fixture_in_another_joint_order_still_matches() {
    // Pinocchio happens to order the shipped models' joints as we do; prove the by-name
    // mapping by presenting the data in other orders.
    for (stem, order) in [
        ("dual_arm", vec![11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0]),
        ("dual_arm", vec![6, 0, 7, 1, 8, 2, 9, 3, 10, 4, 11, 5]),
        ("arm7_large_spacecraft", vec![3, 6, 0, 5, 1, 4, 2]),
    ] {
        let (fixture, model) = fixture_and_model(stem);
        let reordered = reorder(&fixture, &order);
        assert_ne!(reordered.joint_names, fixture.joint_names);
        let failures = compare(stem, &reordered, &model).failures();
        assert!(
            failures.is_empty(),
            "{stem} reordered {order:?}: {failures:?}"
        );
    }
}

#[test]
fn a_mislabelled_fixture_fails() {
    // Swapping two joint names without the data must be caught (Z2 among others).
    let (mut fixture, model) = fixture_and_model("dual_arm");
    fixture.joint_names.swap(1, 8);
    let failures = compare("dual_arm", &fixture, &model).failures();
    assert!(
        failures.iter().any(|f| f.starts_with("Z2")),
        "not caught: {failures:?}"
    );
}

#[test]
fn a_fixture_perturbed_just_above_tolerance_fails() {
    // One entry off by 1e-9 of the quantity's norm (10× the tolerance) must fail its check.
    fn bump(x: &mut f64, norm: f64) {
        *x += 1e-9 * norm;
    }
    fn norm(rows: &[Vec<f64>]) -> f64 {
        rows.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
    }
    let stem = "arm7_large_spacecraft";
    let (fixture, model) = fixture_and_model(stem);
    type Perturbation = Box<dyn Fn(&mut Sample)>;
    let cases: Vec<(&str, Perturbation)> = vec![
        (
            "Z2",
            Box::new(|s| {
                let z2 = norm(&s.z[3..6]);
                bump(&mut s.z[4][6], z2);
            }),
        ),
        (
            "H joint block D",
            Box::new(|s| {
                let d = norm(
                    &s.mass_matrix[6..]
                        .iter()
                        .map(|r| r[6..].to_vec())
                        .collect::<Vec<_>>(),
                );
                bump(&mut s.mass_matrix[12][12], d);
            }),
        ),
        (
            "bias, joint rows",
            Box::new(|s| {
                let b = s.bias[6..].iter().map(|x| x * x).sum::<f64>().sqrt();
                bump(&mut s.bias[9], b);
            }),
        ),
        (
            "Jacobian joint columns",
            Box::new(|s| {
                let f = s.frames.get_mut("tool").expect("frame tool");
                let j = norm(
                    &f.jacobian_lwa
                        .iter()
                        .map(|r| r[6..].to_vec())
                        .collect::<Vec<_>>(),
                );
                bump(&mut f.jacobian_lwa[2][9], j);
            }),
        ),
        (
            "end-effector position",
            Box::new(|s| {
                let f = s.frames.get_mut("tool").expect("frame tool");
                let p = f.translation_b.iter().map(|x| x * x).sum::<f64>().sqrt();
                bump(&mut f.translation_b[1], p);
            }),
        ),
    ];
    for (quantity, perturb) in cases {
        let mut bad = fixture.clone();
        perturb(&mut bad.samples[5]);
        let failures = compare(stem, &bad, &model).failures();
        assert!(
            failures.iter().any(|f| f.starts_with(quantity)),
            "a perturbation of {quantity} was not caught: {failures:?}"
        );
    }
}

#[test]
fn fnv1a64_matches_the_generator() {
    // Reference values of FNV-1a 64 (also what generate.py computes).
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
}

#[test]
fn matrix3_helper_is_row_major() {
    // The fixtures store matrices as lists of rows.
    let m = matrix(&[
        vec![1.0, 2.0, 3.0],
        vec![4.0, 5.0, 6.0],
        vec![7.0, 8.0, 9.0],
    ]);
    let expected = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
    assert_eq!(m, DMatrix::from_fn(3, 3, |r, c| expected[(r, c)]));
}
