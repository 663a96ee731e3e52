//! The wheel-augmented dynamics against the balance laws, measured independently of the
//! simulator's bookkeeping: momentum and kinetic energy from the testkit's naive body-by-body
//! reference plus the rotors' `h_r = Σ J_k Ω_k g_k` and `ω·h_r + ½ Σ J_k Ω_k²`.
//! - Without external force, total linear and angular momentum (inertial, rotors included)
//!   are conserved: free, wheels only (tumbling, spinning rotors, arbitrary motor torques),
//!   wheels with arm motion, tracking.
//! - The kinetic energy changes by exactly the work of the motors, joint efforts and jets.
#![allow(clippy::unwrap_used)]

use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ArmMode, ControlMode, Feedforward, SimConfig, SimState, Simulator};
use edm_testkit::random::{random_vector, rng};
use edm_testkit::reference::{body_motions, kinetic_energy, momentum};
use edm_testkit::shipped_model;
use edm_wheels::WheelCluster;
use nalgebra::{UnitQuaternion, Vector3};

/// Rotor axes and inertias of the simulator's cluster, read from the config on their own.
fn rotors(config: &SimConfig) -> Vec<(Vector3<f64>, f64)> {
    if !config.control.mode.has_wheels() {
        return Vec::new();
    }
    let cluster = WheelCluster::new(&config.wheel_cluster_config().unwrap()).unwrap();
    cluster
        .wheels()
        .iter()
        .map(|w| (w.axis_b, w.rotor_inertia))
        .collect()
}

/// Inertial linear momentum, angular momentum about the inertial origin, kinetic energy, and
/// the momentum scales (Σ m|v|, Σ(|Iω| + |c × mv| + m|v|) + Σ J|Ω| + |r| Σ m|v|).
struct Balance {
    p: Vector3<f64>,
    l: Vector3<f64>,
    energy: f64,
    lin_scale: f64,
    ang_scale: f64,
}

fn balance(model: &edm_model::Model, s: &SimState, rotors: &[(Vector3<f64>, f64)]) -> Balance {
    let w = Vector3::from(s.angular_velocity_b_rad_s);
    let motions = body_motions(model, &s.q, &Vector3::from(s.velocity_b_m_s), &w, &s.qd);
    let (p_b, mut l_b, scale) = momentum(&motions);
    let mut energy = kinetic_energy(&motions);
    let mut rotor_scale = 0.0;
    for (k, (g, j)) in rotors.iter().enumerate() {
        let omega = s.wheel_speed_rad_s[k];
        let h = g * (j * omega);
        l_b += h;
        energy += w.dot(&h) + 0.5 * j * omega * omega;
        rotor_scale += (j * omega).abs();
    }
    let [qw, qx, qy, qz] = s.attitude_wxyz;
    let rot = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz))
        .to_rotation_matrix();
    let r = Vector3::from(s.position_n_m);
    let p = rot * p_b;
    let linear: f64 = motions.iter().map(|b| b.mass * b.com_velocity.norm()).sum();
    Balance {
        p,
        l: rot * l_b + r.cross(&p),
        energy,
        lin_scale: linear,
        ang_scale: scale + rotor_scale + r.norm() * linear,
    }
}

/// Steps `sim` for `duration` s, calling `each` before every step; returns the largest
/// relative momentum drifts (linear, angular) and energy-balance error
/// `|T − T₀ − W| / max T` with `W` the work of `work(state)`.
fn run(
    model: &edm_model::Model,
    sim: &mut Simulator,
    config: &SimConfig,
    duration: f64,
    mut each: impl FnMut(&mut Simulator),
    work: impl Fn(&SimState) -> f64,
) -> (f64, f64, f64) {
    let rot = rotors(config);
    let b0 = balance(model, sim.state(), &rot);
    let (mut dp, mut dl, mut de) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut ps, mut ls, mut es) = (b0.lin_scale, b0.ang_scale, b0.energy);
    while sim.time() < duration - 1e-9 {
        each(sim);
        sim.step().unwrap();
        let b = balance(model, sim.state(), &rot);
        dp = dp.max((b.p - b0.p).norm());
        dl = dl.max((b.l - b0.l).norm());
        de = de.max((b.energy - b0.energy - work(sim.state())).abs());
        ps = ps.max(b.lin_scale);
        ls = ls.max(b.ang_scale);
        es = es.max(b.energy);
    }
    (dp / ps, dl / ls, de / es)
}

fn tumbling(mut c: SimConfig) -> SimConfig {
    c.initial.angular_velocity_b_rad_s = [0.05, -0.03, 0.02];
    c.initial.velocity_b_m_s = [0.1, 0.0, -0.05];
    c.initial.position_n_m = [3.0, -2.0, 1.0];
    c
}

#[test]
fn wheels_alone_conserve_momentum_with_arbitrary_motor_torques() {
    let model = shipped_model("spatial_three_link");
    let mut c = tumbling(SimConfig::default());
    c.control.mode = ControlMode::Wheels;
    c.wheels.cluster = Some("pyramid4".into());
    c.wheels.feedforward = Feedforward::External;
    c.wheels.initial_speeds_rad_s = vec![120.0, -80.0, 40.0, 200.0];
    let mut sim = Simulator::new(model.clone(), &c).unwrap();
    let mut r = rng(7);
    let mut k = 0usize;
    let (dp, dl, de) = run(
        &model,
        &mut sim,
        &c,
        3.0,
        |sim| {
            // A new random command every 50 steps (N·m).
            if k.is_multiple_of(50) {
                sim.set_wheel_torque_command(&random_vector(4, &mut r, 2.0))
                    .unwrap();
            }
            k += 1;
        },
        |s| s.work.wheel_motors_j,
    );
    println!("wheels alone: momentum drift linear {dp:.3e}, angular {dl:.3e}; energy {de:.3e}");
    assert!(
        dp < 1e-10 && dl < 1e-10 && de < 1e-10,
        "{dp:e} {dl:e} {de:e}"
    );
    assert!(
        sim.state().work.wheel_motors_j.abs() > 1.0,
        "the motors did work"
    );
}

#[test]
fn wheels_with_arm_motion_conserve_momentum_and_energy() {
    for name in ["spatial_three_link", "arm7_large_spacecraft"] {
        let model = shipped_model(name);
        let n = model.dof();
        let mut c = tumbling(SimConfig::default());
        c.control.mode = ControlMode::Wheels;
        c.wheels.cluster = Some("pyramid4".into());
        c.wheels.attitude_feedback = true;
        c.wheels.initial_speeds_rad_s = vec![-50.0, 90.0, 10.0, -120.0];
        let from: Vec<f64> = (0..n).map(|j| 0.2 + 0.1 * j as f64).collect();
        let to: Vec<f64> = (0..n).map(|j| -0.6 + 0.25 * j as f64).collect();
        let path = ProfiledPath::between(&from, &to, 2.0, Profile::HalfSine).unwrap();
        let mut sim = Simulator::with_trajectory(model.clone(), &c, path.into()).unwrap();
        let (dp, dl, de) = run(
            &model,
            &mut sim,
            &c,
            2.5,
            |_| {},
            |s| s.work.wheel_motors_j + s.work.joints_j,
        );
        println!(
            "{name}, wheels (feedforward + PD) with arm motion: momentum drift linear {dp:.3e}, \
             angular {dl:.3e}; energy {de:.3e}"
        );
        assert!(
            dp < 1e-9 && dl < 1e-9 && de < 1e-9,
            "{name}: {dp:e} {dl:e} {de:e}"
        );
    }
}

#[test]
fn tracking_arm_on_a_free_spacecraft_conserves_momentum_and_energy() {
    let model = shipped_model("spatial_three_link");
    let mut c = tumbling(SimConfig::default());
    c.arm.mode = ArmMode::Tracking;
    let path = ProfiledPath::between(
        &[0.1, 0.4, -0.3],
        &[1.0, -0.5, 0.6],
        2.0,
        Profile::MinimumJerk,
    )
    .unwrap();
    let mut sim = Simulator::with_trajectory(model.clone(), &c, path.into()).unwrap();
    let (dp, dl, de) = run(&model, &mut sim, &c, 2.5, |_| {}, |s| s.work.joints_j);
    let tracking = sim.metrics().joint_tracking_error_max;
    println!(
        "tracking, free: momentum drift linear {dp:.3e}, angular {dl:.3e}; energy {de:.3e}; \
         joint tracking error {tracking:.3e} rad"
    );
    assert!(dp < 1e-9 && dl < 1e-9 && de < 1e-9, "{dp:e} {dl:e} {de:e}");
    assert!(tracking < 1e-3, "computed torque tracks: {tracking:e}");
}

/// The jets' wrench changes the momentum recomputed from the state (the naive reference, not
/// the simulator's `momentum_drift`) by exactly its impulse: each step's jet command (force
/// `F_b` through the spacecraft's centre of mass `c₀`, couple `τ_b`, body axes, held over the
/// step) is `f = F_b`, `n = τ_b + c₀ × F_b` at the spacecraft origin, integrated here in
/// inertial axes with the step's mid-point attitude and position. Tolerance 1e-6 of the
/// summed impulse magnitude: the mid-point rule's error is O((ω Δt)²) ≈ 1e-10 per step here;
/// a wrong lever arm, frame or sign is O(1).
#[test]
fn jets_change_momentum_by_their_impulse_and_energy_by_their_work() {
    let model = shipped_model("table2_three_link");
    let mut c = SimConfig::default();
    c.control.mode = ControlMode::Jets;
    let path = ProfiledPath::between(&[0.3, 0.8, -0.6], &[1.6, -0.6, 1.2], 2.0, Profile::HalfSine)
        .unwrap();
    let mut sim = Simulator::with_trajectory(model.clone(), &c, path.into()).unwrap();
    let c0 = model.bodies()[0].inertia.com;
    let pose = |s: &SimState| {
        let [w, x, y, z] = s.attitude_wxyz;
        (
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
            Vector3::from(s.position_n_m),
        )
    };
    let b0 = balance(&model, sim.state(), &[]);
    let (mut impulse_p, mut impulse_l) = (Vector3::zeros(), Vector3::zeros());
    let (mut p_scale, mut l_scale) = (0.0, 0.0);
    let (mut worst_p, mut worst_l) = (0.0_f64, 0.0_f64);
    let dt = sim.step_s();
    while sim.time() < 2.5 - 1e-9 {
        let (rot_a, r_a) = pose(sim.state());
        sim.step().unwrap();
        let (rot_b, r_b) = pose(sim.state());
        let jets = *sim.last_jets();
        let rot = rot_a.slerp(&rot_b, 0.5);
        let r = 0.5 * (r_a + r_b);
        let f_n = rot * jets.force_b;
        let n_n = rot * (jets.torque_b + c0.cross(&jets.force_b)) + r.cross(&f_n);
        impulse_p += f_n * dt;
        impulse_l += n_n * dt;
        p_scale += f_n.norm() * dt;
        l_scale += n_n.norm() * dt;
        let b = balance(&model, sim.state(), &[]);
        worst_p = worst_p.max((b.p - b0.p - impulse_p).norm());
        worst_l = worst_l.max((b.l - b0.l - impulse_l).norm());
    }
    let (_, _, de) = run(
        &model,
        &mut Simulator::with_trajectory(
            model.clone(),
            &c,
            ProfiledPath::between(&[0.3, 0.8, -0.6], &[1.6, -0.6, 1.2], 2.0, Profile::HalfSine)
                .unwrap()
                .into(),
        )
        .unwrap(),
        &c,
        2.5,
        |_| {},
        |s| s.work.external_j + s.work.joints_j,
    );
    println!(
        "jets: momentum − impulse, linear {worst_p:.3e} of {p_scale:.3e} N·s, angular \
         {worst_l:.3e} of {l_scale:.3e} N·m·s; energy {de:.3e}"
    );
    assert!(p_scale > 1e-2 && l_scale > 1e-2, "the jets fired");
    assert!(
        worst_p <= 1e-6 * p_scale,
        "linear: {worst_p:e} of {p_scale:e}"
    );
    assert!(
        worst_l <= 1e-6 * l_scale,
        "angular: {worst_l:e} of {l_scale:e}"
    );
    assert!(de < 1e-9, "{de:e}");
    assert!(sim.state().work.external_j.abs() > 1e-3);
}
