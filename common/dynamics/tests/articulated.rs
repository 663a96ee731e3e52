//! The O(n) floating-base dynamics (`articulated`) against the `H`-based reference: build `H`
//! (composite-rigid-body) and the bias (Newton–Euler), factor and solve. Every shipped model,
//! the generated 14- and 32-joint chains, with a spacecraft load and a removed rotor inertia.
#![allow(clippy::unwrap_used)]

use edm_dynamics::articulated::{
    BaseLoad, accelerations, articulate, forward_dynamics, hybrid_load, hybrid_motion,
    hybrid_prepare, hybrid_solve, inverse_dynamics,
};
use edm_dynamics::crba::mass_matrix;
use edm_dynamics::rnea::bias_forces;
use edm_dynamics::spatial::Wrench;
use edm_dynamics::{KernelError, Workspace};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::{SHIPPED_MODELS, shipped_model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn models() -> Vec<Model> {
    let mut m: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    m.push(spatial_chain(14, 14));
    m.push(spatial_chain(32, 32));
    m
}

/// A load like the simulator's: jets and the rotors' reaction, and a rotor spin inertia well
/// below the spacecraft's (three orthogonal wheels of 0.05 kg·m² plus a skewed one).
fn load(r: &mut rand_chacha::ChaCha8Rng, with_rotors: bool) -> BaseLoad {
    let w = random_vector(6, r, 5.0);
    let g = Vector3::new(1.0, 1.0, 1.0).normalize();
    BaseLoad {
        wrench_b: Wrench {
            f: Vector3::new(w[0], w[1], w[2]),
            n: Vector3::new(w[3], w[4], w[5]),
        },
        removed_inertia_b: if with_rotors {
            Matrix3::identity() * 0.05 + g * g.transpose() * 0.02
        } else {
            Matrix3::zeros()
        },
    }
}

/// The reference: `(H − diag(0, J, 0)) ν̇ = [w; τ] − C ν`, solved densely.
fn reference(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
    tau: &[f64],
    load: &BaseLoad,
) -> (DMatrix<f64>, DVector<f64>) {
    let n = model.dof();
    mass_matrix(model, ws, q).unwrap();
    bias_forces(model, ws, q, nu).unwrap();
    let mut h = ws.mass_matrix().clone();
    for r in 0..3 {
        for c in 0..3 {
            h[(3 + r, 3 + c)] -= load.removed_inertia_b[(r, c)];
        }
    }
    let mut rhs = -ws.bias().clone();
    for i in 0..3 {
        rhs[i] += load.wrench_b.f[i];
        rhs[3 + i] += load.wrench_b.n[i];
    }
    for j in 0..n {
        rhs[6 + j] += tau[j];
    }
    (h, rhs)
}

/// The normwise backward error of `x` as a solution of `m x = b`:
/// `|m x − b| / (|m| |x| + |b|)` (Frobenius / 2-norms); ≈ 1e-16 for a backward-stable solve.
fn backward_error(m: &DMatrix<f64>, x: &[f64], b: &DVector<f64>) -> f64 {
    let x = DVector::from_column_slice(x);
    (m * &x - b).norm() / (m.norm() * x.norm() + b.norm())
}

/// The 2-norm condition number of a symmetric positive definite matrix.
fn condition(m: &DMatrix<f64>) -> f64 {
    let e = m.clone().symmetric_eigenvalues();
    e.max() / e.min()
}

/// The tolerance on the relative difference of two backward-stable solutions of one system:
/// each is within ≈ κ ε of the truth, so 1e-12 unless the condition number says more
/// (`10 κ ε`, κ printed by the tests).
fn tolerance(kappa: f64) -> f64 {
    (10.0 * kappa * f64::EPSILON).max(1e-12)
}

fn relative(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let scale: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / scale.max(1e-300)
}

/// The worst agreement of a model's solves with the `H`-based solve, over its random states.
#[derive(Debug, Default)]
struct Agreement {
    /// Worst relative difference of ν̇.
    worst: f64,
    /// Worst relative difference over its tolerance (≤ 1 passes).
    worst_excess: f64,
    /// Worst backward error of ν̇ in `H`'s equations.
    worst_backward: f64,
    kappa_max: f64,
}

impl Agreement {
    /// Compares `nu_dot` with the solve of `h ν̇ = rhs`.
    fn add(&mut self, h: &DMatrix<f64>, nu_dot: &[f64], rhs: &DVector<f64>) {
        let expected = h.clone().cholesky().unwrap().solve(rhs);
        let rel = relative(nu_dot, expected.as_slice());
        self.worst = self.worst.max(rel);
        let kappa = condition(h);
        self.kappa_max = self.kappa_max.max(kappa);
        self.worst_excess = self.worst_excess.max(rel / tolerance(kappa));
        self.worst_backward = self.worst_backward.max(backward_error(h, nu_dot, rhs));
    }

    /// Prints the figures (`what` names the comparison) and asserts the tolerances.
    fn check(&self, model: &Model, what: &str) {
        let Agreement {
            worst,
            worst_excess,
            worst_backward,
            kappa_max,
        } = *self;
        println!(
            "{}: n = {}, worst relative {what} = {worst:.2e} ({worst_excess:.2} of the \
             tolerance; κ(H) ≤ {kappa_max:.1e}), worst backward error of ν̇ in H's equations \
             {worst_backward:.1e}",
            model.name(),
            model.dof()
        );
        assert!(worst_excess <= 1.0, "{}: {worst:e}", model.name());
        assert!(
            worst_backward <= 1e-15,
            "{}: {worst_backward:e}",
            model.name()
        );
    }
}

#[test]
fn forward_dynamics_equals_the_mass_matrix_solve() {
    for model in models() {
        let n = model.dof();
        let (mut ws, mut reference_ws) = (Workspace::new(&model), Workspace::new(&model));
        let mut r = rng(1300 + n as u64);
        let mut agreement = Agreement::default();
        for case in 0..200 {
            let q = random_q(&model, &mut r);
            let nu = random_vector(6 + n, &mut r, 1.0);
            let tau = random_vector(n, &mut r, 3.0);
            let load = load(&mut r, case % 2 == 1);
            forward_dynamics(&model, &mut ws, &q, &nu, &tau, &load).unwrap();
            let (h, rhs) = reference(&model, &mut reference_ws, &q, &nu, &tau, &load);
            agreement.add(&h, ws.fd_nu_dot(), &rhs);
            // The momentum and energy it reports are H's.
            let nu_v = DVector::from_column_slice(&nu);
            let hv = reference_ws.mass_matrix() * &nu_v;
            let p = ws.fd_momentum();
            let p6 = [p.f.x, p.f.y, p.f.z, p.n.x, p.n.y, p.n.z];
            assert!(
                relative(&p6, &hv.as_slice()[..6]) < 1e-13,
                "{}",
                model.name()
            );
            let energy = 0.5 * nu_v.dot(&hv);
            assert!((ws.fd_kinetic_energy() - energy).abs() <= 1e-13 * energy);
            let a = reference_ws.a() * nu_v.rows(0, 6);
            let b = ws.fd_base_momentum();
            let b6 = [b.f.x, b.f.y, b.f.z, b.n.x, b.n.y, b.n.z];
            assert!(relative(&b6, a.as_slice()) < 1e-13);
        }
        agreement.check(&model, "|ν̇ − ν̇_H|");
    }
}

#[test]
fn a_second_load_at_the_same_state_reuses_the_articulated_inertias() {
    let model = shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    let (mut ws, mut fresh) = (Workspace::new(&model), Workspace::new(&model));
    let mut r = rng(77);
    let q = random_q(&model, &mut r);
    let nu = random_vector(6 + n, &mut r, 1.0);
    let first = load(&mut r, true);
    articulate(&model, &mut ws, &q, &nu, &first.removed_inertia_b).unwrap();
    for _ in 0..5 {
        let tau = random_vector(n, &mut r, 3.0);
        let mut l = load(&mut r, true);
        l.removed_inertia_b = first.removed_inertia_b;
        accelerations(&model, &mut ws, &tau, &l.wrench_b).unwrap();
        forward_dynamics(&model, &mut fresh, &q, &nu, &tau, &l).unwrap();
        assert_eq!(ws.fd_nu_dot(), fresh.fd_nu_dot());
    }
}

#[test]
fn hybrid_solves_at_one_q_reuse_its_prepared_inertias() {
    let model = shipped_model("dual_arm");
    let n = model.dof();
    let (mut ws, mut fresh) = (Workspace::new(&model), Workspace::new(&model));
    let mut r = rng(78);
    let q = random_q(&model, &mut r);
    let first = load(&mut r, true);
    assert_eq!(
        hybrid_solve(
            &model,
            &mut ws,
            &vec![0.0; 6 + n],
            &vec![0.0; n],
            &first.wrench_b
        ),
        Err(KernelError::NotPrepared)
    );
    hybrid_prepare(&model, &mut ws, &q, &first.removed_inertia_b).unwrap();
    for _ in 0..5 {
        let nu = random_vector(6 + n, &mut r, 1.0);
        let qdd = random_vector(n, &mut r, 2.0);
        let mut l = load(&mut r, true);
        l.removed_inertia_b = first.removed_inertia_b;
        hybrid_solve(&model, &mut ws, &nu, &qdd, &l.wrench_b).unwrap();
        inverse_dynamics(&model, &mut fresh, &q, &nu, &qdd, &l).unwrap();
        assert_eq!(ws.fd_nu_dot(), fresh.fd_nu_dot());
        assert_eq!(ws.fd_effort(), fresh.fd_effort());
        // More loads at the same motion: each as if solved afresh.
        for _ in 0..3 {
            let mut other = load(&mut r, true);
            other.removed_inertia_b = first.removed_inertia_b;
            hybrid_load(&model, &mut ws, &other.wrench_b).unwrap();
            inverse_dynamics(&model, &mut fresh, &q, &nu, &qdd, &other).unwrap();
            assert_eq!(ws.fd_nu_dot(), fresh.fd_nu_dot());
            assert_eq!(ws.fd_effort(), fresh.fd_effort());
            assert_eq!(ws.fd_momentum(), fresh.fd_momentum());
        }
    }
    // A new q drops the motion: a load needs `hybrid_motion` again.
    hybrid_prepare(&model, &mut ws, &q, &first.removed_inertia_b).unwrap();
    assert_eq!(
        hybrid_load(&model, &mut ws, &first.wrench_b),
        Err(KernelError::NoHybridMotion)
    );
    hybrid_motion(&model, &mut ws, &vec![0.0; 6 + n], &vec![0.0; n]).unwrap();
    hybrid_load(&model, &mut ws, &first.wrench_b).unwrap();
    // Articulating the workspace invalidates what was prepared.
    articulate(&model, &mut ws, &q, &vec![0.0; 6 + n], &Matrix3::zeros()).unwrap();
    assert_eq!(
        hybrid_solve(
            &model,
            &mut ws,
            &vec![0.0; 6 + n],
            &vec![0.0; n],
            &first.wrench_b
        ),
        Err(KernelError::NotPrepared)
    );
}

#[test]
fn inverse_dynamics_equals_the_mass_matrix_rows() {
    for model in models() {
        let n = model.dof();
        let (mut ws, mut reference_ws) = (Workspace::new(&model), Workspace::new(&model));
        let mut r = rng(2600 + n as u64);
        let mut agreement = Agreement::default();
        for case in 0..200 {
            let q = random_q(&model, &mut r);
            let nu = random_vector(6 + n, &mut r, 1.0);
            let qdd = random_vector(n, &mut r, 2.0);
            let load = load(&mut r, case % 2 == 0);
            inverse_dynamics(&model, &mut ws, &q, &nu, &qdd, &load).unwrap();
            assert_eq!(&ws.fd_nu_dot()[6..], &qdd[..]);
            // Round trip: the efforts found, fed to the H-based forward dynamics, give qdd
            // and the same spacecraft acceleration.
            let (h, rhs) = reference(&model, &mut reference_ws, &q, &nu, ws.fd_effort(), &load);
            agreement.add(&h, ws.fd_nu_dot(), &rhs);
        }
        agreement.check(&model, "round trip");
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let model = shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let (q, nu, tau) = (vec![0.0; n], vec![0.0; 6 + n], vec![0.0; n]);
    let l = BaseLoad::NONE;
    assert_eq!(
        accelerations(&model, &mut ws, &tau, &l.wrench_b),
        Err(KernelError::NotArticulated)
    );
    assert!(matches!(
        forward_dynamics(&model, &mut ws, &q[..n - 1], &nu, &tau, &l),
        Err(KernelError::WrongLength { .. })
    ));
    assert!(matches!(
        forward_dynamics(&model, &mut ws, &q, &nu[..n], &tau, &l),
        Err(KernelError::WrongLength { .. })
    ));
    let mut bad = tau.clone();
    bad[2] = f64::NAN;
    assert!(matches!(
        forward_dynamics(&model, &mut ws, &q, &nu, &bad, &l),
        Err(KernelError::NonFinite { .. })
    ));
    assert!(matches!(
        inverse_dynamics(&model, &mut ws, &q, &nu, &bad, &l),
        Err(KernelError::NonFinite { .. })
    ));
    // Removing more inertia than the spacecraft has is not a positive definite system.
    let too_much = BaseLoad {
        removed_inertia_b: Matrix3::identity() * 1e9,
        ..l
    };
    assert!(matches!(
        forward_dynamics(&model, &mut ws, &q, &nu, &tau, &too_much),
        Err(KernelError::ArticulatedInertiaNotPositiveDefinite { body: 0 })
    ));
    assert!(matches!(
        inverse_dynamics(&model, &mut ws, &q, &nu, &tau, &too_much),
        Err(KernelError::ArticulatedInertiaNotPositiveDefinite { body: 0 })
    ));
    let other = shipped_model("dual_arm");
    assert!(matches!(
        forward_dynamics(&other, &mut ws, &q, &nu, &tau, &l),
        Err(KernelError::WorkspaceMismatch { .. })
    ));
}
