//! Properties of the per-cycle kernel, each checked by an independent method.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::{JointState, KernelError, Workspace, evaluate};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::reference::{body_motions, kinetic_energy, momentum};
use edm_testkit::{SHIPPED_MODELS, shipped_model};
use nalgebra::{DMatrix, Vector3};

/// Every shipped model plus generated 14- and 32-joint chains.
fn all_models() -> Vec<Model> {
    let mut models: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    models.push(spatial_chain(14, 14));
    models.push(spatial_chain(32, 32));
    models
}

fn eval(model: &Model, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
    let qdd = vec![0.0; model.dof()];
    evaluate(model, ws, JointState { q, qd, qdd: &qdd }).unwrap();
}

#[test]
fn zero_momentum_motion_has_zero_momentum_summed_body_by_body() {
    for model in all_models() {
        let mut ws = Workspace::new(&model);
        let mut r = rng(1);
        let mut worst: f64 = 0.0;
        for _ in 0..40 {
            let q = random_q(&model, &mut r);
            let qd = random_vector(model.dof(), &mut r, 1.0);
            eval(&model, &mut ws, &q, &qd);
            let twist = ws.z() * DMatrix::from_column_slice(model.dof(), 1, &qd);
            let v = Vector3::new(twist[0], twist[1], twist[2]);
            let w = Vector3::new(twist[3], twist[4], twist[5]);
            let (p, l, scale) = momentum(&body_motions(&model, &q, &v, &w, &qd));
            worst = worst.max((p.norm() + l.norm()) / scale);
        }
        assert!(
            worst <= 1e-12,
            "{}: relative momentum {worst:e}",
            model.name()
        );
    }
}

#[test]
fn half_nu_h_nu_is_the_kinetic_energy_summed_body_by_body() {
    for model in all_models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(2);
        for _ in 0..20 {
            let q = random_q(&model, &mut r);
            let nu = random_vector(6 + n, &mut r, 1.0);
            edm_dynamics::crba::mass_matrix(&model, &mut ws, &q).unwrap();
            let nu_v = DMatrix::from_column_slice(6 + n, 1, &nu);
            let energy = 0.5 * (nu_v.transpose() * ws.mass_matrix() * &nu_v)[0];
            let v = Vector3::new(nu[0], nu[1], nu[2]);
            let w = Vector3::new(nu[3], nu[4], nu[5]);
            let reference = kinetic_energy(&body_motions(&model, &q, &v, &w, &nu[6..]));
            let rel = (energy - reference).abs() / reference;
            assert!(
                rel <= 1e-12,
                "{}: energy {energy} vs {reference} (rel {rel:e})",
                model.name()
            );
        }
    }
}

/// Moves the spacecraft frame origin by `d` (spacecraft axes): every point of the spacecraft
/// and every joint mounted on it gets coordinates `x − d`.
fn with_spacecraft_origin_moved(toml_name: &str, d: Vector3<f64>) -> Model {
    let path = edm_testkit::model_path(toml_name, "toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut desc = edm_model::format_toml::parse(&text, "moved").unwrap();
    let root = desc.links[0].name.clone();
    if let Some(inertial) = desc.links[0].inertial.as_mut() {
        inertial.origin.translation.vector -= d;
    }
    for j in desc.joints.iter_mut().filter(|j| j.parent == root) {
        j.origin.translation.vector -= d;
    }
    for f in desc.frames.iter_mut().filter(|f| f.link == root) {
        f.placement.translation.vector -= d;
    }
    edm_model::build::build_model(&desc).unwrap().model
}

#[test]
fn z2_does_not_depend_on_the_spacecraft_reference_point() {
    let d = Vector3::new(0.7, -0.4, 0.25);
    for name in SHIPPED_MODELS {
        let model = shipped_model(name);
        let moved = with_spacecraft_origin_moved(name, d);
        let (mut ws, mut ws_moved) = (Workspace::new(&model), Workspace::new(&moved));
        let mut r = rng(3);
        for _ in 0..20 {
            let q = random_q(&model, &mut r);
            let qd = random_vector(model.dof(), &mut r, 1.0);
            eval(&model, &mut ws, &q, &qd);
            eval(&moved, &mut ws_moved, &q, &qd);
            let z2 = ws.z2().into_owned();
            let dz2 = (&z2 - ws_moved.z2()).norm() / z2.norm();
            assert!(dz2 <= 1e-13, "{name}: Z2 changed by {dz2:e}");
            // The linear rows are those of the new origin: v' = v + ω × d.
            for j in 0..model.dof() {
                let w = Vector3::new(z2[(0, j)], z2[(1, j)], z2[(2, j)]);
                let v = ws.z1().column(j).into_owned() + w.cross(&d);
                let dv = (v - ws_moved.z1().column(j)).norm() / ws.z().norm();
                assert!(dv <= 1e-13, "{name}: Z1 column {j} off by {dv:e}");
            }
        }
    }
}

#[test]
fn block_cholesky_matches_a_full_six_by_six_cholesky_solve() {
    for model in all_models() {
        let mut ws = Workspace::new(&model);
        let mut r = rng(4);
        for _ in 0..10 {
            let q = random_q(&model, &mut r);
            let qd = vec![0.0; model.dof()];
            eval(&model, &mut ws, &q, &qd);
            let chol = ws.a().cholesky().expect("A is positive definite");
            let z_full = -chol.solve(ws.b());
            let rel = (&z_full - ws.z()).norm() / z_full.norm();
            assert!(
                rel <= 1e-12,
                "{}: block vs full Cholesky {rel:e}",
                model.name()
            );
        }
    }
}

#[test]
fn singular_values_and_null_space_agree_with_a_general_svd() {
    for model in all_models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(5);
        for _ in 0..20 {
            let q = random_q(&model, &mut r);
            eval(&model, &mut ws, &q, &vec![0.0; n]);
            let z2 = ws.z2().into_owned();
            let general = nalgebra::SVD::new(z2.clone(), true, true);
            let mut expected: Vec<f64> = general.singular_values.iter().copied().collect();
            expected.sort_by(|a, b| b.total_cmp(a));
            let smax = expected[0];
            let got = ws.singular_values();
            assert_eq!(got.len(), n.min(3));
            for (g, e) in got.iter().zip(&expected) {
                assert!(
                    (g - e).abs() <= 1e-12 * smax,
                    "{}: σ {g} vs {e}",
                    model.name()
                );
            }
            assert!(got.windows(2).all(|w| w[0] >= w[1]), "descending");

            let basis = ws.null_basis().into_owned();
            assert_eq!(ws.rank() + ws.nullity(), n);
            assert_eq!(basis.ncols(), ws.nullity());
            let residual = (&z2 * &basis).norm();
            assert!(
                residual <= 1e-12 * smax,
                "{}: |Z2 N| = {residual:e}",
                model.name()
            );
            let gram = basis.transpose() * &basis - DMatrix::identity(basis.ncols(), basis.ncols());
            assert!(
                gram.norm() <= 1e-12,
                "{}: NᵀN − I = {:e}",
                model.name(),
                gram.norm()
            );

            // Joint-space directions: Z2 uᵢ = σᵢ vᵢ with the attitude directions vᵢ.
            let u = ws.disturbance_directions();
            for i in 0..ws.rank() {
                let lhs = &z2 * u.column(i);
                let rhs = ws.attitude_directions_b().column(i) * got[i];
                assert!(
                    (lhs - rhs).norm() <= 1e-12 * smax,
                    "{}: direction {i}",
                    model.name()
                );
            }
            // The disturbance directions are orthogonal to the null space.
            assert!((u.transpose() * &basis).norm() <= 1e-12);
        }
    }
}

#[test]
fn spatial_arms_have_rank_three_and_nullity_n_minus_three() {
    for model in [
        shipped_model("arm7_large_spacecraft"),
        shipped_model("dual_arm"),
        spatial_chain(14, 14),
        spatial_chain(32, 32),
    ] {
        let mut ws = Workspace::new(&model);
        let mut r = rng(6);
        for _ in 0..10 {
            let q = random_q(&model, &mut r);
            eval(&model, &mut ws, &q, &vec![0.0; model.dof()]);
            assert_eq!(ws.rank(), 3, "{}", model.name());
            assert_eq!(ws.nullity(), model.dof() - 3, "{}", model.name());
        }
    }
}

/// `ω_b` and `h_w,b` against the naive body-by-body momentum, not the kernel's own `Z2` and
/// `S`: `ω_b` is the angular part of the spacecraft twist that makes the reference momentum
/// zero (a 6×6 solve over reference momenta of unit twists), and `h_w,b` is minus the angular
/// momentum the arm's motion gives a spacecraft held from rotating but free to translate
/// (`v = −p(q̇)/m`, then `l(v, 0, q̇)`: the momentum the wheels must take up). Tolerance 1e-9
/// relative: round-off of a 6×6 solve of a well-conditioned system; a wrong sign or a missing
/// block is O(1).
#[test]
fn omega_and_wheel_momentum_match_the_naive_reference_momentum() {
    for model in all_models() {
        let mut ws = Workspace::new(&model);
        let mut r = rng(7);
        let q = random_q(&model, &mut r);
        let qd = random_vector(model.dof(), &mut r, 1.0);
        eval(&model, &mut ws, &q, &qd);
        let zero = vec![0.0; model.dof()];
        let reference = |v: Vector3<f64>, w: Vector3<f64>, qd: &[f64]| {
            let (p, l, _) = momentum(&body_motions(&model, &q, &v, &w, qd));
            nalgebra::Vector6::new(p[0], p[1], p[2], l[0], l[1], l[2])
        };
        let mut a = nalgebra::Matrix6::zeros();
        for k in 0..6 {
            let mut twist = nalgebra::Vector6::zeros();
            twist[k] = 1.0;
            let col = reference(
                Vector3::new(twist[0], twist[1], twist[2]),
                Vector3::new(twist[3], twist[4], twist[5]),
                &zero,
            );
            a.set_column(k, &col);
        }
        let arm = reference(Vector3::zeros(), Vector3::zeros(), &qd);
        let twist = a.lu().solve(&(-arm)).unwrap();
        let omega = Vector3::new(twist[3], twist[4], twist[5]);
        assert!(
            (omega - ws.omega_b()).norm() <= 1e-9 * omega.norm(),
            "{}: ω {} vs reference {omega}",
            model.name(),
            ws.omega_b()
        );
        let mass: f64 = model.bodies().iter().map(|b| b.inertia.mass).sum();
        let p_arm = Vector3::new(arm[0], arm[1], arm[2]);
        let held = reference(-p_arm / mass, Vector3::zeros(), &qd);
        let h = -Vector3::new(held[3], held[4], held[5]);
        assert!(
            (h - ws.wheel_momentum_b()).norm() <= 1e-9 * h.norm(),
            "{}: h_w {} vs reference {h}",
            model.name(),
            ws.wheel_momentum_b()
        );
    }
}

#[test]
fn bad_inputs_are_rejected_not_computed() {
    let model = shipped_model("arm7_large_spacecraft");
    let mut ws = Workspace::new(&model);
    let ok = vec![0.1; 7];
    let short = vec![0.1; 6];
    let mut nan = ok.clone();
    nan[3] = f64::NAN;
    let err = evaluate(
        &model,
        &mut ws,
        JointState {
            q: &short,
            qd: &ok,
            qdd: &ok,
        },
    )
    .unwrap_err();
    assert_eq!(
        err,
        KernelError::WrongLength {
            what: "q",
            expected: 7,
            got: 6
        }
    );
    let err = evaluate(
        &model,
        &mut ws,
        JointState {
            q: &ok,
            qd: &nan,
            qdd: &ok,
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            KernelError::NonFinite {
                what: "qd",
                index: 3,
                ..
            }
        ),
        "{err:?}"
    );
    let err = evaluate(
        &model,
        &mut ws,
        JointState {
            q: &ok,
            qd: &ok,
            qdd: &[f64::INFINITY; 7],
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            KernelError::NonFinite {
                what: "qdd",
                index: 0,
                ..
            }
        ),
        "{err:?}"
    );
    let other = shipped_model("table2_three_link");
    let err = evaluate(
        &other,
        &mut ws,
        JointState {
            q: &ok[..3],
            qd: &ok[..3],
            qdd: &ok[..3],
        },
    )
    .unwrap_err();
    assert!(
        matches!(err, KernelError::WorkspaceMismatch { .. }),
        "{err:?}"
    );
}
