//! Acceptance (d): lockstep determinism of the stepping API — two simulators fed the same
//! inputs step by step (a joint-command stream, wheel commands from outside, tracking arm,
//! wheels and jets) produce bit-identical states at every step.
#![allow(clippy::unwrap_used)]

use edm_numeric::Side;
use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{
    ArmMode, ControlMode, Feedforward, JointCommand, SimConfig, SimState, Simulator, Trajectory,
};
use edm_testkit::random::{random_vector, rng};
use edm_testkit::shipped_model;

/// Every number of a state, as bits.
fn bits(s: &SimState) -> Vec<u64> {
    let mut v = vec![s.time_s];
    v.extend(s.attitude_wxyz);
    v.extend(s.position_n_m);
    v.extend(s.velocity_b_m_s);
    v.extend(s.angular_velocity_b_rad_s);
    for x in [
        &s.q,
        &s.qd,
        &s.qdd,
        &s.joint_effort,
        &s.wheel_speed_rad_s,
        &s.wheel_momentum_n_m_s,
    ] {
        v.extend(x.iter().copied());
    }
    v.extend([
        s.fuel.rotational_kg,
        s.fuel.translational_kg,
        s.kinetic_energy_j,
    ]);
    v.extend(s.linear_momentum_n);
    v.extend(s.angular_momentum_n);
    v.extend([
        s.work.joints_j,
        s.work.wheel_motors_j,
        s.work.external_j,
        s.rotational_disturbance_rad,
    ]);
    v.into_iter().map(f64::to_bits).collect()
}

#[test]
fn same_inputs_give_bit_identical_states() {
    let model = shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    let mut c = SimConfig::default();
    c.control.mode = ControlMode::WheelsJets;
    c.arm.mode = ArmMode::Tracking;
    c.wheels.feedforward = Feedforward::External;
    c.integrator.substeps = 2;
    let plan: Trajectory = ProfiledPath::between(
        &vec![0.0; n],
        &random_vector(n, &mut rng(3), 1.0),
        1.0,
        Profile::MinimumJerk,
    )
    .unwrap()
    .into();
    let mut a = Simulator::new(model.clone(), &c).unwrap();
    let mut b = Simulator::new(model, &c).unwrap();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut noise = rng(11);
    let mut compared = 0;
    for k in 0..1200 {
        let t = k as f64 * 1e-3;
        plan.sample(t, Side::Right, &mut q, &mut qd, &mut qdd);
        let u = random_vector(3, &mut noise, 0.5);
        for sim in [&mut a, &mut b] {
            sim.set_joint_command(JointCommand {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            })
            .unwrap();
            sim.set_wheel_torque_command(&u).unwrap();
            sim.step().unwrap();
        }
        assert_eq!(bits(a.state()), bits(b.state()), "step {k}");
        assert_eq!(a.wheel_telemetry(), b.wheel_telemetry(), "step {k}");
        compared += 1;
    }
    assert_eq!(compared, 1200);
    assert!(a.state().fuel.total_kg() > 0.0 && a.state().work.wheel_motors_j != 0.0);
    assert!(a.metrics().joint_tracking_error_max < 1e-2);
}
