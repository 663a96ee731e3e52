//! Acceptance (a): a free-floating system from rest, no control, 10 s of 7-DOF arm motion.
//! 1. Total linear and angular momentum (inertial) stay zero to ≤ 1e-9 relative — measured
//!    with the testkit's naive body-by-body reference on the simulator's state, not with the
//!    simulator's own bookkeeping.
//! 2. The final attitude equals the integral of the kinematic relation `ω_b = Z2(q) q̇` along
//!    the same joint path to ≤ 1e-6 rad — a second computation with its own integrator
//!    (quaternion RK4 at half the step, ω from `edm_dynamics::evaluate`).
#![allow(clippy::unwrap_used)]

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_numeric::Side;
use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{SimConfig, Simulator, Trajectory};
use edm_testkit::reference::{body_motions, momentum};
use edm_testkit::shipped_model;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Three 7-joint configurations, 5 s per segment, minimum-jerk: a sizeable motion of every joint.
fn arm7_path() -> Trajectory {
    ProfiledPath::through(
        0.0,
        vec![
            vec![0.3, -0.5, 0.2, 1.0, -0.3, 0.6, 0.1],
            vec![-0.9, 0.7, -0.6, -0.5, 1.0, -0.8, 1.4],
            vec![0.5, 0.2, 1.1, 0.8, -0.9, 0.4, -1.0],
        ],
        &[5.0, 5.0],
        Profile::MinimumJerk,
    )
    .unwrap()
    .into()
}

/// The paper's planar three-link arm (Table 2): four 2.5 s half-sine moves, large rotations.
fn table2_path() -> Trajectory {
    ProfiledPath::through(
        0.0,
        vec![
            vec![0.3, 0.8, -0.6],
            vec![1.6, -0.6, 1.2],
            vec![-0.4, 1.0, 0.5],
            vec![0.9, 0.2, -1.3],
            vec![0.0, -0.9, 0.7],
        ],
        &[2.5, 2.5, 2.5, 2.5],
        Profile::HalfSine,
    )
    .unwrap()
    .into()
}

/// `q̇_nb = ½ q ⊗ (0, ω_b)` with `ω_b = Z2(q(t)) q̇(t)`, classical RK4 with step `h`.
fn integrate_z2(model: &Model, path: &Trajectory, duration: f64, h: f64) -> UnitQuaternion<f64> {
    let n = model.dof();
    let mut ws = Workspace::new(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut omega = |t: f64, side: Side| -> Vector3<f64> {
        path.sample(t, side, &mut q, &mut qd, &mut qdd);
        let zeros = vec![0.0; n];
        evaluate(
            model,
            &mut ws,
            JointState {
                q: &q,
                qd: &qd,
                qdd: &zeros,
            },
        )
        .unwrap();
        *ws.omega_b()
    };
    let rate =
        |att: &Quaternion<f64>, w: &Vector3<f64>| att * Quaternion::from_parts(0.0, *w) * 0.5;
    let mut att = Quaternion::identity();
    let steps = (duration / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let w1 = omega(t, Side::Right);
        let wm = omega(t + 0.5 * h, Side::Right);
        let w4 = omega(t + h, Side::Left);
        let k1 = rate(&att, &w1);
        let k2 = rate(&(att + k1 * (0.5 * h)), &wm);
        let k3 = rate(&(att + k2 * (0.5 * h)), &wm);
        let k4 = rate(&(att + k3 * h), &w4);
        att += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        att = att.normalize();
    }
    UnitQuaternion::from_quaternion(att)
}

#[test]
fn free_floating_momentum_is_conserved_and_the_attitude_is_the_z2_integral() {
    check("arm7_large_spacecraft", arm7_path(), 1e-3);
    check("table2_three_link", table2_path(), 0.3);
}

/// Runs 10 s free floating along `path`; the attitude must change by more than `min_angle`.
fn check(name: &str, path: Trajectory, min_angle: f64) {
    let model = shipped_model(name);
    let config = SimConfig::default();
    let mut sim = Simulator::with_trajectory(model.clone(), &config, path.clone()).unwrap();
    let duration = 10.0;
    let steps = (duration / sim.step_s()).round() as u64;
    let (mut lin_scale, mut ang_scale) = (0.0_f64, 0.0_f64);
    let (mut lin_max, mut ang_max) = (0.0_f64, 0.0_f64);
    for k in 0..steps {
        sim.step().unwrap();
        if k % 10 != 9 {
            continue;
        }
        let s = sim.state();
        let motions = body_motions(
            &model,
            &s.q,
            &Vector3::from(s.velocity_b_m_s),
            &Vector3::from(s.angular_velocity_b_rad_s),
            &s.qd,
        );
        let (p_b, l_b, scale) = momentum(&motions);
        let linear: f64 = motions.iter().map(|b| b.mass * b.com_velocity.norm()).sum();
        let rot = sim.attitude().to_rotation_matrix();
        let r = Vector3::from(s.position_n_m);
        let p_n = rot * p_b;
        let l_n = rot * l_b + r.cross(&p_n);
        lin_scale = lin_scale.max(linear);
        ang_scale = ang_scale.max(scale + r.norm() * linear);
        lin_max = lin_max.max(p_n.norm());
        ang_max = ang_max.max(l_n.norm());
    }
    let (lin_rel, ang_rel) = (lin_max / lin_scale, ang_max / ang_scale);
    let own = sim.metrics().momentum_drift();
    let reference = integrate_z2(&model, &path, duration, 0.5 * sim.step_s());
    let difference = (reference.inverse() * sim.attitude()).angle();
    println!(
        "free floating, {name}, 10 s: attitude change {:.6e} rad; \
         |simulator − ∫Z2 q̇| = {difference:.3e} rad; momentum drift (reference) linear \
         {lin_rel:.3e}, angular {ang_rel:.3e}; simulator's own drift {own:.3e}",
        sim.attitude().angle()
    );
    assert!(
        sim.attitude().angle() > min_angle,
        "the arm must disturb the attitude"
    );
    assert!(lin_rel <= 1e-9, "linear momentum drift {lin_rel:e}");
    assert!(ang_rel <= 1e-9, "angular momentum drift {ang_rel:e}");
    assert!(own <= 1e-9, "simulator's momentum drift {own:e}");
    assert!(difference <= 1e-6, "attitude differs by {difference:e} rad");
    assert!(sim.metrics().joint_tracking_error_max < 1e-12);
}
