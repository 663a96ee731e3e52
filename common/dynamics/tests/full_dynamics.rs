//! The full inertia matrix, the bias forces and the Jacobians, checked by balance laws and a
//! second kinematics implementation.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::jacobian::{frame_jacobian_fixed_base, frame_placement_b, generalized_jacobian};
use edm_dynamics::spatial::{Twist, Wrench};
use edm_dynamics::{JointState, Workspace, crba::mass_matrix, evaluate, rnea::bias_forces};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::reference::{body_motions, kinetic_energy, momentum, point_velocity};
use edm_testkit::{SHIPPED_MODELS, shipped_model};
use nalgebra::{DMatrix, DVector, Vector3};

fn models() -> Vec<Model> {
    let mut m: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    m.push(spatial_chain(14, 14));
    m
}

/// `H`, `A` and `B` entry by entry against the naive body-by-body reference: the momentum
/// rows of `H` (and `[A B]`) are the reference momentum `(p, l)` at the spacecraft origin for a
/// unit generalized velocity `eᵢ`, and every entry is the polarization
/// `Hᵢⱼ = T(eᵢ + eⱼ) − T(eᵢ) − T(eⱼ)` of the reference kinetic energy. Tolerance: 1e-10 of
/// the largest entry — the polarization differences energies of that size, so its rounding
/// is a few ulps of it; a wrong entry (a missing parallel-axis term, a transposed block) is
/// off by O(1) of its own size.
#[test]
fn mass_matrix_a_and_b_match_the_naive_reference_energy_and_momentum() {
    for model in models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let q = random_q(&model, &mut rng(51));
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: &q,
                qd: &vec![0.0; n],
                qdd: &vec![0.0; n],
            },
        )
        .unwrap();
        let (a, b) = (*ws.a(), ws.b().clone());
        mass_matrix(&model, &mut ws, &q).unwrap();
        let h = ws.mass_matrix().clone();
        let unit = |i: usize, j: usize| {
            let mut nu = vec![0.0; 6 + n];
            nu[i] += 1.0;
            nu[j] += 1.0;
            nu
        };
        let motions = |nu: &[f64]| {
            let v = Vector3::new(nu[0], nu[1], nu[2]);
            let w = Vector3::new(nu[3], nu[4], nu[5]);
            body_motions(&model, &q, &v, &w, &nu[6..])
        };
        // T(eᵢ) = ½ Hᵢᵢ: `unit(i, i)` is 2eᵢ, T(2eᵢ) = 2 Hᵢᵢ.
        let diagonal: Vec<f64> = (0..6 + n)
            .map(|i| 0.5 * kinetic_energy(&motions(&unit(i, i))))
            .collect();
        let scale = diagonal.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let tol = 1e-10 * scale;
        for i in 0..6 + n {
            for j in 0..6 + n {
                let reference = if i == j {
                    diagonal[i]
                } else {
                    kinetic_energy(&motions(&unit(i, j))) - 0.5 * (diagonal[i] + diagonal[j])
                };
                assert!(
                    (h[(i, j)] - reference).abs() <= tol,
                    "{}: H[{i},{j}] = {} vs reference {reference}",
                    model.name(),
                    h[(i, j)]
                );
            }
            // The momentum at the spacecraft origin of a unit velocity is column i of [A B].
            let mut nu = vec![0.0; 6 + n];
            nu[i] = 1.0;
            let (p, l, _) = momentum(&motions(&nu));
            for r in 0..6 {
                let reference = if r < 3 { p[r] } else { l[r - 3] };
                let kernel = if i < 6 { a[(r, i)] } else { b[(r, i - 6)] };
                assert!(
                    (kernel - reference).abs() <= tol,
                    "{}: [A B][{r},{i}] = {kernel} vs reference momentum {reference}",
                    model.name()
                );
            }
        }
        assert!(
            h.clone().cholesky().is_some(),
            "{}: H is positive definite",
            model.name()
        );
    }
}

/// State along `q(t) = q + q̇t + ½q̈t²`, `ν(t) = ν + ν̇t`.
struct Path {
    q: Vec<f64>,
    nu: Vec<f64>,
    nu_dot: Vec<f64>,
}

impl Path {
    fn at(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.q.len();
        let q = (0..n)
            .map(|j| self.q[j] + self.nu[6 + j] * t + 0.5 * self.nu_dot[6 + j] * t * t)
            .collect();
        let nu = (0..6 + n)
            .map(|k| self.nu[k] + self.nu_dot[k] * t)
            .collect();
        (q, nu)
    }
}

/// `h_b = [A B] ν`, the system momentum at the spacecraft origin (body axes), and `½νᵀHν`.
fn momentum_and_energy(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
) -> (DVector<f64>, f64) {
    mass_matrix(model, ws, q).unwrap();
    let nu = DVector::from_column_slice(nu);
    let hnu = ws.mass_matrix() * &nu;
    (hnu.rows(0, 6).into_owned(), 0.5 * nu.dot(&hnu))
}

#[test]
fn forward_dynamics_obeys_the_momentum_and_energy_balance() {
    // With a wrench w_b on the spacecraft (at its origin, body axes) and joint efforts τ:
    // d/dt h_b + V ×* h_b = w_b (Euler's law in the moving body frame) and dT/dt = ν·[w_b; τ].
    for model in models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(52);
        for _ in 0..10 {
            let q = random_q(&model, &mut r);
            let nu = random_vector(6 + n, &mut r, 0.5);
            let force = DVector::from_vec(random_vector(6 + n, &mut r, 5.0));
            mass_matrix(&model, &mut ws, &q).unwrap();
            let h = ws.mass_matrix().clone();
            bias_forces(&model, &mut ws, &q, &nu).unwrap();
            let nu_dot = h.cholesky().unwrap().solve(&(&force - ws.bias()));
            let path = Path {
                q,
                nu: nu.clone(),
                nu_dot: nu_dot.iter().copied().collect(),
            };
            // Central differences with one Richardson step (truncation O(δ⁴); what is left,
            // ~1e-9, is the rounding of differencing energies of order 1e2 J over δ = 1e-4 s).
            let mut difference = |delta: f64| {
                let (qp, np) = path.at(delta);
                let (qm, nm) = path.at(-delta);
                let (hp, tp) = momentum_and_energy(&model, &mut ws, &qp, &np);
                let (hm, tm) = momentum_and_energy(&model, &mut ws, &qm, &nm);
                ((hp - hm) / (2.0 * delta), (tp - tm) / (2.0 * delta))
            };
            let (dh1, dt1) = difference(2e-4);
            let (dh2, dt2) = difference(1e-4);
            let dh = (dh2 * 4.0 - dh1) / 3.0;
            let dt = (4.0 * dt2 - dt1) / 3.0;
            let (h0, _) = momentum_and_energy(&model, &mut ws, &path.q, &nu);
            let twist = Twist {
                v: Vector3::new(nu[0], nu[1], nu[2]),
                w: Vector3::new(nu[3], nu[4], nu[5]),
            };
            let h0w = Wrench {
                f: Vector3::new(h0[0], h0[1], h0[2]),
                n: Vector3::new(h0[3], h0[4], h0[5]),
            };
            let coriolis = twist.cross_force(&h0w);
            let balance: Vec<f64> = (0..3)
                .map(|k| dh[k] + coriolis.f[k] - force[k])
                .chain((0..3).map(|k| dh[3 + k] + coriolis.n[k] - force[3 + k]))
                .collect();
            let scale = force.rows(0, 6).norm() + dh.norm();
            let err = balance.iter().map(|x| x * x).sum::<f64>().sqrt() / scale;
            assert!(
                err <= 1e-8,
                "{}: momentum balance off by {err:e}",
                model.name()
            );
            let power = DVector::from_column_slice(&nu).dot(&force);
            let err = (dt - power).abs() / (power.abs() + dt.abs());
            assert!(
                err <= 1e-8,
                "{}: energy balance off by {err:e}",
                model.name()
            );
        }
    }
}

#[test]
fn kinetic_energy_of_the_bias_test_state_matches_the_reference() {
    // Ties the H used above to the naive reference for the same random states.
    for model in models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(53);
        let q = random_q(&model, &mut r);
        let nu = random_vector(6 + n, &mut r, 0.5);
        let (_, energy) = momentum_and_energy(&model, &mut ws, &q, &nu);
        let v = Vector3::new(nu[0], nu[1], nu[2]);
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        let reference = kinetic_energy(&body_motions(&model, &q, &v, &w, &nu[6..]));
        assert!((energy - reference).abs() <= 1e-12 * reference);
    }
}

#[test]
fn jacobians_give_the_frame_velocity_of_a_second_kinematics() {
    for model in models() {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(54);
        let mut jm = DMatrix::zeros(6, n);
        let mut jg = DMatrix::zeros(6, n);
        for _ in 0..10 {
            let q = random_q(&model, &mut r);
            let qd = random_vector(n, &mut r, 1.0);
            evaluate(
                &model,
                &mut ws,
                JointState {
                    q: &q,
                    qd: &qd,
                    qdd: &vec![0.0; n],
                },
            )
            .unwrap();
            for frame in [model.end_effector(), model.frames().len() - 1] {
                let f = &model.frames()[frame];
                frame_jacobian_fixed_base(&model, &ws, frame, &mut jm).unwrap();
                generalized_jacobian(&model, &ws, frame, &mut jg).unwrap();
                let point = f.placement.translation.vector;
                let qd_v = DVector::from_column_slice(&qd);
                // Spacecraft held.
                let (lin, ang) = point_velocity(
                    &model,
                    &q,
                    &Vector3::zeros(),
                    &Vector3::zeros(),
                    &qd,
                    f.body,
                    &point,
                );
                let got = &jm * &qd_v;
                assert!(
                    (got.rows(0, 3) - lin).norm() <= 1e-12 * (1.0 + lin.norm()),
                    "{}",
                    model.name()
                );
                assert!(
                    (got.rows(3, 3) - ang).norm() <= 1e-12 * (1.0 + ang.norm()),
                    "{}",
                    model.name()
                );
                // Free floating at zero momentum: the spacecraft moves with Z q̇.
                let twist = ws.z() * &qd_v;
                let v = Vector3::new(twist[0], twist[1], twist[2]);
                let w = Vector3::new(twist[3], twist[4], twist[5]);
                let (lin, ang) = point_velocity(&model, &q, &v, &w, &qd, f.body, &point);
                let got = &jg * &qd_v;
                assert!(
                    (got.rows(0, 3) - lin).norm() <= 1e-12 * (1.0 + lin.norm()),
                    "{}",
                    model.name()
                );
                assert!(
                    (got.rows(3, 3) - ang).norm() <= 1e-12 * (1.0 + ang.norm()),
                    "{}",
                    model.name()
                );
                // The pose agrees with the reference poses.
                let pose = frame_placement_b(&model, &ws, frame).unwrap();
                let reference =
                    edm_testkit::reference::body_poses(&model, &q)[f.body] * f.placement;
                assert!((pose.pos - reference.translation.vector).norm() <= 1e-12);
            }
        }
    }
}
