//! The per-step path does not allocate: counted by a global allocator, in every control and
//! arm mode, with joint and wheel commands set between steps as a process would.
#![allow(clippy::unwrap_used)]

use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ArmMode, ControlMode, Feedforward, JointCommand, SimConfig, Simulator};
use edm_testkit::shipped_model;

use edm_testkit::alloc::{CountingAllocator, allocations_in};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn the_counter_sees_an_allocation() {
    let count = allocations_in(|| drop(std::hint::black_box(Vec::<u64>::with_capacity(16))));
    assert_eq!(count, 1);
}

#[test]
fn stepping_does_not_allocate_in_any_mode() {
    let model = shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    let from = vec![0.1; n];
    let to: Vec<f64> = (0..n).map(|j| 0.5 - 0.1 * j as f64).collect();
    for mode in [
        ControlMode::Free,
        ControlMode::Wheels,
        ControlMode::Jets,
        ControlMode::WheelsJets,
    ] {
        for arm in [ArmMode::Prescribed, ArmMode::Tracking] {
            let mut c = SimConfig::default();
            c.control.mode = mode;
            c.arm.mode = arm;
            c.integrator.substeps = 2;
            c.wheels.cluster = Some("pyramid4".into());
            let path = ProfiledPath::between(&from, &to, 0.5, Profile::HalfSine).unwrap();
            let mut sim = Simulator::with_trajectory(model.clone(), &c, path.into()).unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            let count = allocations_in(|| {
                for _ in 0..200 {
                    sim.step().unwrap();
                }
            });
            assert_eq!(
                count, 0,
                "{mode:?} {arm:?}: {count} allocations in 200 steps"
            );
        }
    }
}

#[test]
fn commands_between_steps_do_not_allocate() {
    let model = shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    let mut c = SimConfig::default();
    c.control.mode = ControlMode::Wheels;
    c.wheels.feedforward = Feedforward::External;
    let mut sim = Simulator::new(model, &c).unwrap();
    let (mut q, qd, qdd) = (vec![0.0; n], vec![0.01; n], vec![0.0; n]);
    sim.set_joint_command(JointCommand {
        q: &q,
        qd: &qd,
        qdd: &qdd,
    })
    .unwrap();
    sim.step().unwrap();
    let count = allocations_in(|| {
        for k in 0..200 {
            for j in 0..n {
                q[j] = 0.01 * (k + 1) as f64 * 1e-3;
            }
            sim.set_joint_command(JointCommand {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            })
            .unwrap();
            sim.set_wheel_torque_command(&[0.01, -0.02, 0.005]).unwrap();
            sim.step().unwrap();
            std::hint::black_box(sim.state());
            std::hint::black_box(sim.wheel_telemetry());
        }
    });
    assert_eq!(count, 0, "{count} allocations in 200 commanded steps");
}
