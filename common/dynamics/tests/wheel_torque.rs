//! The analytic feedforward wheel torque `τ_w = d/dt h_w` against a finite difference of
//! `h_w` along the commanded motion `q(t) = q + q̇ t + ½ q̈ t²`.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::{SHIPPED_MODELS, shipped_model};
use nalgebra::Vector3;

/// `h_w` at time `t` along the quadratic path.
fn wheel_momentum_at(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    t: f64,
) -> Vector3<f64> {
    let n = model.dof();
    let qt: Vec<f64> = (0..n)
        .map(|j| q[j] + qd[j] * t + 0.5 * qdd[j] * t * t)
        .collect();
    let qdt: Vec<f64> = (0..n).map(|j| qd[j] + qdd[j] * t).collect();
    evaluate(
        model,
        ws,
        JointState {
            q: &qt,
            qd: &qdt,
            qdd,
        },
    )
    .unwrap();
    *ws.wheel_momentum_b()
}

/// Central difference with one Richardson step: error O(δ⁴).
fn derivative(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    delta: f64,
) -> Vector3<f64> {
    let mut d = |h: f64| {
        (wheel_momentum_at(model, ws, q, qd, qdd, h) - wheel_momentum_at(model, ws, q, qd, qdd, -h))
            / (2.0 * h)
    };
    let coarse = d(delta);
    let fine = d(delta / 2.0);
    (fine * 4.0 - coarse) / 3.0
}

#[test]
fn wheel_torque_is_the_time_derivative_of_wheel_momentum() {
    let mut models: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    models.push(spatial_chain(14, 14));
    for model in models {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(21);
        let mut worst: f64 = 0.0;
        for _ in 0..20 {
            let q = random_q(&model, &mut r);
            let qd = random_vector(n, &mut r, 1.0);
            let qdd = random_vector(n, &mut r, 2.0);
            evaluate(
                &model,
                &mut ws,
                JointState {
                    q: &q,
                    qd: &qd,
                    qdd: &qdd,
                },
            )
            .unwrap();
            let analytic = *ws.wheel_torque_b();
            let numeric = derivative(&model, &mut ws, &q, &qd, &qdd, 1e-3);
            worst = worst.max((analytic - numeric).norm() / numeric.norm());
        }
        eprintln!("{}: worst relative difference {worst:e}", model.name());
        assert!(
            worst <= 1e-8,
            "{}: τ_w vs d/dt h_w: {worst:e}",
            model.name()
        );
    }
}

#[test]
fn wheel_torque_without_acceleration_is_the_velocity_product_term_alone() {
    // q̈ = 0 isolates the centrifugal/Coriolis part, q̇ = 0 the inertial part: both must match
    // the difference quotient separately (a sign error in either would cancel in a sum).
    let model = shipped_model("arm7_large_spacecraft");
    let mut ws = Workspace::new(&model);
    let mut r = rng(22);
    let q = random_q(&model, &mut r);
    let zero = vec![0.0; 7];
    let qd = random_vector(7, &mut r, 1.0);
    let qdd = random_vector(7, &mut r, 2.0);
    for (rates, accels) in [(&qd, &zero), (&zero, &qdd)] {
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: &q,
                qd: rates,
                qdd: accels,
            },
        )
        .unwrap();
        let analytic = *ws.wheel_torque_b();
        let numeric = derivative(&model, &mut ws, &q, rates, accels, 1e-3);
        assert!(analytic.norm() > 1e-6);
        assert!((analytic - numeric).norm() <= 1e-8 * numeric.norm());
    }
}

/// The feedforward-only entry point gives `evaluate`'s `τ_w,b` and centre of mass.
#[test]
fn wheel_torque_alone_equals_the_full_evaluation() {
    let mut models: Vec<edm_model::Model> = edm_testkit::SHIPPED_MODELS
        .iter()
        .map(|n| edm_testkit::shipped_model(n))
        .collect();
    models.push(edm_testkit::generate::spatial_chain(32, 32));
    for model in models {
        let n = model.dof();
        let (mut full, mut alone) = (
            edm_dynamics::Workspace::new(&model),
            edm_dynamics::Workspace::new(&model),
        );
        let mut r = edm_testkit::random::rng(4);
        for _ in 0..100 {
            let q = edm_testkit::random::random_q(&model, &mut r);
            let qd = edm_testkit::random::random_vector(n, &mut r, 1.0);
            let qdd = edm_testkit::random::random_vector(n, &mut r, 2.0);
            let state = edm_dynamics::JointState {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            };
            edm_dynamics::evaluate(&model, &mut full, state).unwrap();
            edm_dynamics::wheel::wheel_torque(&model, &mut alone, state).unwrap();
            let (a, b) = (full.wheel_torque_b(), alone.wheel_torque_b());
            assert!(
                (a - b).norm() <= 1e-13 * a.norm().max(1e-3),
                "{}",
                model.name()
            );
            let (a, b) = (full.system_com_b(), alone.system_com_b());
            assert!(
                (a - b).norm() <= 1e-14 * a.norm().max(1.0),
                "{}",
                model.name()
            );
        }
    }
}
