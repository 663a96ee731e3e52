//! The two compiled paths of the per-cycle kernel: the AVX2 + FMA one `evaluate` picks on a
//! machine that has them, and the baseline one (separate multiply and add) other machines
//! run — selected explicitly here with `evaluate_baseline`, so an FMA machine tests it too.
//! The baseline results are checked against the naive body-by-body reference on their own,
//! and against the dispatched path to round-off.
#![allow(clippy::unwrap_used)]

use edm_dynamics::{JointState, Workspace, evaluate, evaluate_baseline};
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::reference::{body_motions, momentum};
use edm_testkit::{SHIPPED_MODELS, shipped_model};
use nalgebra::{DMatrix, Vector3};

#[test]
fn the_baseline_path_is_right_and_agrees_with_the_dispatched_one() {
    let mut models: Vec<_> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    models.push(spatial_chain(14, 14));
    let mut bits_differ = false;
    for model in &models {
        let n = model.dof();
        let (mut base, mut fast) = (Workspace::new(model), Workspace::new(model));
        let mut r = rng(61);
        for _ in 0..10 {
            let q = random_q(model, &mut r);
            let qd = random_vector(n, &mut r, 1.0);
            let qdd = random_vector(n, &mut r, 1.0);
            let state = JointState {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            };
            evaluate_baseline(model, &mut base, state).unwrap();
            evaluate(model, &mut fast, state).unwrap();
            // The baseline's Z gives zero total momentum, summed body by body (1e-12 of the
            // momentum scale: round-off; a wrong term is O(1)).
            let twist = base.z() * DMatrix::from_column_slice(n, 1, &qd);
            let v = Vector3::new(twist[0], twist[1], twist[2]);
            let w = Vector3::new(twist[3], twist[4], twist[5]);
            let (p, l, scale) = momentum(&body_motions(model, &q, &v, &w, &qd));
            assert!(
                (p.norm() + l.norm()) / scale <= 1e-12,
                "{}: baseline momentum {:e}",
                model.name(),
                (p.norm() + l.norm()) / scale
            );
            // The two paths differ only by rounding (1e-10 relative: a few hundred ulps of
            // the conditioning of A's solve; a different formula is O(1)).
            let close =
                |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).norm() <= 1e-10 * a.norm().max(1e-300);
            assert!(close(base.z(), fast.z()), "{}: Z", model.name());
            assert_eq!(base.singular_values().len(), fast.singular_values().len());
            for k in 0..base.singular_values().len() {
                let (a, b) = (base.singular_values()[k], fast.singular_values()[k]);
                assert!(
                    (a - b).abs() <= 1e-10 * base.singular_values()[0],
                    "{}: σ{k}",
                    model.name()
                );
            }
            assert_eq!(base.rank(), fast.rank());
            for (a, b) in [
                (base.omega_b(), fast.omega_b()),
                (base.wheel_momentum_b(), fast.wheel_momentum_b()),
                (base.wheel_torque_b(), fast.wheel_torque_b()),
            ] {
                assert!(
                    (a - b).norm() <= 1e-10 * a.norm().max(1e-300),
                    "{}",
                    model.name()
                );
            }
            bits_differ |= base.z() != fast.z();
        }
    }
    // On an FMA machine the dispatched path is the fused one: somewhere its last bits differ,
    // which shows the two runs above took different paths (without FMA both are the baseline).
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2") {
        assert!(
            bits_differ,
            "the dispatched path gave bit-identical results: not the fused one?"
        );
    }
}
