//! The paper's planar systems: x and y rows of Z2 vanish, rank 1, nullity n − 1, and the
//! two-link Z2 equals a closed form derived by hand.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::shipped_model;

#[test]
fn planar_models_disturb_only_about_the_plane_normal() {
    for name in ["table1_two_link", "table2_three_link"] {
        let model = shipped_model(name);
        assert!(model.is_planar_about_z(), "{name} is planar");
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(11);
        for _ in 0..50 {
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
            let z2 = ws.z2();
            let scale = z2.norm();
            for j in 0..n {
                assert!(
                    z2[(0, j)].abs() <= 1e-15 * scale && z2[(1, j)].abs() <= 1e-15 * scale,
                    "{name}: x/y rows"
                );
            }
            assert_eq!(ws.rank(), 1, "{name}");
            assert_eq!(ws.nullity(), n - 1, "{name}");
            // The linear rows have no z component either: the spacecraft stays in the plane.
            for j in 0..n {
                assert!(ws.z()[(2, j)].abs() <= 1e-15 * ws.z().norm(), "{name}: vz");
            }
        }
    }
}

/// The Table 1 arm's Z2 (z row) in closed form.
///
/// Planar, about the system centre of mass c (base frame, base held still):
/// bodies 0 (base, m0, I0, centre at the origin), 1 (m1, I1, centre on joint 1 at p1 since
/// S1 = 0) and 2 (m2, I2, centre S2 beyond joint 2, which sits L1 beyond joint 1).
/// `c2 = p1 + L1 e(q1) + S2 e(q1+q2)`, `e(θ) = (cos θ, sin θ)`, `c = (m1 p1 + m2 c2) / M`.
/// Angular momentum about c per joint rate: `K1 = I1 + I2 + m2 (c2 − c) × ∂c2/∂q1`,
/// `K2 = I2 + m2 (c2 − c) × ∂c2/∂q2` (link 1's centre does not move; the base does not move).
/// System inertia about c: `S = I0 + I1 + I2 + Σ mᵢ |cᵢ − c|²`. Then `Z2_z = −K / S`.
fn table1_closed_form(q1: f64, q2: f64) -> [f64; 2] {
    let (m0, m1, m2) = (500.0, 10.0, 10.0);
    let (i0, i1, i2) = (30.0, 3.0, 5.0);
    let (l1, s2) = (5.0, 5.0);
    let p1 = [1.0, 0.0];
    let e = |t: f64| [t.cos(), t.sin()];
    let (e1, e12) = (e(q1), e(q1 + q2));
    let c2 = [
        p1[0] + l1 * e1[0] + s2 * e12[0],
        p1[1] + l1 * e1[1] + s2 * e12[1],
    ];
    let mass = m0 + m1 + m2;
    let c = [
        (m1 * p1[0] + m2 * c2[0]) / mass,
        (m1 * p1[1] + m2 * c2[1]) / mass,
    ];
    let d2 = |a: [f64; 2]| (a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2);
    let s = i0 + i1 + i2 + m0 * d2([0.0, 0.0]) + m1 * d2(p1) + m2 * d2(c2);
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let r2 = [c2[0] - c[0], c2[1] - c[1]];
    let dc2_dq1 = [-l1 * e1[1] - s2 * e12[1], l1 * e1[0] + s2 * e12[0]];
    let dc2_dq2 = [-s2 * e12[1], s2 * e12[0]];
    let k1 = i1 + i2 + m2 * cross(r2, dc2_dq1);
    let k2 = i2 + m2 * cross(r2, dc2_dq2);
    [-k1 / s, -k2 / s]
}

#[test]
fn table1_z2_equals_the_closed_form() {
    let model = shipped_model("table1_two_link");
    let mut ws = Workspace::new(&model);
    let mut r = rng(12);
    for _ in 0..200 {
        let q = random_q(&model, &mut r);
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: &q,
                qd: &[0.0; 2],
                qdd: &[0.0; 2],
            },
        )
        .unwrap();
        let expected = table1_closed_form(q[0], q[1]);
        // Relative to the row's size: K2 is a difference of terms of order one.
        let scale = expected[0].hypot(expected[1]);
        for j in 0..2 {
            let got = ws.z2()[(2, j)];
            assert!(
                (got - expected[j]).abs() <= 1e-13 * scale,
                "q {q:?} col {j}: {got} vs {}",
                expected[j]
            );
        }
        // Null direction of the 2-link arm: orthogonal to the Z2 row.
        let nb = ws.null_basis();
        let dot = nb[(0, 0)] * expected[0] + nb[(1, 0)] * expected[1];
        assert!(dot.abs() <= 1e-13 * scale);
    }
}
