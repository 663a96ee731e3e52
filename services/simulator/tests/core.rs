//! The process's core in-process: command checks leave the simulation untouched, wheel
//! commands are matched by sequence, lockstep runs are deterministic, and the per-step path
//! does not allocate (counted by a global allocator).
#![allow(clippy::unwrap_used)]

use edm_msgs::{JointCommand, OutputMode, WheelCommand};
use edm_simulation::{ControlMode, Feedforward, SimConfig};
use edm_simulator::core::{CoreOptions, Rejection, SimCore, WheelAnswer, WheelSource};
use edm_testkit::shipped_model;

use edm_testkit::alloc::{CountingAllocator, allocations_in};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const DT: f64 = 1e-3;

/// The wheels take the service's torque (pyramid4, no feedback).
fn wheels_external(model: &str) -> SimCore {
    let mut c = SimConfig::default();
    c.control.mode = ControlMode::Wheels;
    c.wheels.cluster = Some("pyramid4".into());
    c.wheels.feedforward = Feedforward::External;
    c.wheels.attitude_feedback = false;
    SimCore::new(shipped_model(model), &c, CoreOptions::default()).unwrap()
}

/// A smooth command for step `k` (1-based) of an n-joint arm.
fn command(k: u64, n: usize) -> JointCommand {
    let t = (k - 1) as f64 * DT;
    let (mut q, mut qd, mut qdd) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    for j in 0..n {
        let (s, c) = (t + j as f64).sin_cos();
        (q[j], qd[j], qdd[j]) = (0.3 * s, 0.3 * c, -0.3 * s);
    }
    JointCommand::new(k, 0, &q[..n], &qd[..n], &qdd[..n]).unwrap()
}

fn wheel_command(seq: u64, applied: &[f64]) -> WheelCommand {
    let mut wc = WheelCommand::ZERO;
    wc.command_sequence = seq;
    wc.wheel_count = applied.len() as u32;
    wc.output_mode = OutputMode::Feedforward.code();
    wc.applied_nm[..applied.len()].copy_from_slice(applied);
    wc
}

/// One lockstep step as the loop does it.
fn lockstep_step(core: &mut SimCore, k: u64, torque: f64) {
    let n = core.dof();
    core.offer_joint_command(&command(k, n), k, 0.0).unwrap();
    core.offer_wheel_command(&wheel_command(k, &[torque, -torque, 0.5 * torque, 0.0]), k);
    assert_eq!(core.use_wheel_answer(k, k, 0.0), WheelSource::Exact);
    core.step(k).unwrap();
    let _ = core.telemetry_message(k);
    let _ = core.state_message(k, 0);
    core.clear_events();
}

#[test]
fn the_per_step_path_does_not_allocate() {
    for model in ["table2_three_link", "arm7_large_spacecraft"] {
        let mut core = wheels_external(model);
        lockstep_step(&mut core, 1, 0.1); // the first command places the arm (allocates)
        let lockstep = allocations_in(|| {
            for k in 2..200 {
                lockstep_step(&mut core, k, 0.1 * (k as f64 * 0.01).sin());
            }
        });
        assert_eq!(lockstep, 0, "{model}: lockstep allocated {lockstep} times");
        // Real time: newest wheel command, rejections, a stale hold, a missing command.
        let n = core.dof();
        let realtime = allocations_in(|| {
            for k in 200..400 {
                core.offer_joint_command(&command(k, n), k, 0.0).unwrap();
                let mut bad = command(k, n);
                bad.qdd[0] = f64::NAN;
                assert!(core.offer_joint_command(&bad, k, 0.0).is_err());
                core.offer_wheel_command(&wheel_command(k, &[0.01; 4]), k);
                core.use_latest_wheel_command(k, 100);
                core.step(k).unwrap();
                let _ = core.state_message(k, 5);
            }
            core.hold_arm(1_000).unwrap();
            core.use_latest_wheel_command(1_000_000, 100);
            core.step(1_000_000).unwrap();
            core.clear_events();
        });
        assert_eq!(realtime, 0, "{model}: real time allocated {realtime} times");
    }
}

#[test]
fn a_refused_command_leaves_the_simulation_untouched() {
    let mut a = wheels_external("table2_three_link");
    let mut b = wheels_external("table2_three_link");
    for k in 1..=50 {
        lockstep_step(&mut a, k, 0.2);
        lockstep_step(&mut b, k, 0.2);
    }
    // b also gets a jump, a NaN, a wrong joint count, a repeated sequence.
    let mut jump = command(51, 3);
    jump.q[1] += 0.01;
    assert!(matches!(
        b.offer_joint_command(&jump, 0, 0.0),
        Err(Rejection::Discontinuous { joint: 1, .. })
    ));
    let mut nan = command(51, 3);
    nan.q[0] = f64::INFINITY;
    assert!(b.offer_joint_command(&nan, 0, 0.0).is_err());
    let short = JointCommand::new(51, 0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap();
    assert!(b.offer_joint_command(&short, 0, 0.0).is_err());
    assert!(b.offer_joint_command(&command(50, 3), 0, 0.0).is_err());
    for k in 51..=100 {
        lockstep_step(&mut a, k, 0.2);
        lockstep_step(&mut b, k, 0.2);
    }
    let (sa, sb) = (a.state_message(0, 0), *b.state_message(0, 0));
    assert_eq!(*sa, sb, "rejections changed the simulation");
    assert_eq!(b.counters().rejected(), 4);
    assert_eq!(b.counters().rejected_by_reason, [1, 1, 0, 0, 0, 1, 0, 1]);
    assert_eq!(b.counters().steps, 100);
}

#[test]
fn wheel_commands_are_matched_by_sequence() {
    let mut core = wheels_external("table2_three_link");
    core.offer_joint_command(&command(1, 3), 0, 0.0).unwrap();
    assert_eq!(core.wheel_answer(1), WheelAnswer::Pending);
    // The service's output before its first command, and a safe output, never answer.
    let mut safe = wheel_command(1, &[1.0; 4]);
    safe.output_mode = OutputMode::SafeZero.code();
    core.offer_wheel_command(&safe, 0);
    core.offer_wheel_command(&wheel_command(0, &[1.0; 4]), 0);
    assert_eq!(core.wheel_answer(1), WheelAnswer::Pending);
    core.offer_wheel_command(&wheel_command(1, &[0.5, 0.0, 0.0, 0.0]), 0);
    assert_eq!(core.wheel_answer(1), WheelAnswer::Exact);
    // A later one means the service skipped a command.
    core.offer_wheel_command(&wheel_command(4, &[0.0; 4]), 0);
    assert_eq!(core.wheel_answer(2), WheelAnswer::Newer);
    assert_eq!(core.wheel_answer(1), WheelAnswer::Exact);
    assert_eq!(core.wheel_answer(5), WheelAnswer::Pending);
    // A new commander: forgotten.
    core.reset_sequence();
    assert_eq!(core.wheel_answer(1), WheelAnswer::Pending);
    assert_eq!(core.wheel_answer(2), WheelAnswer::Pending);
    // Missing: the timeout action (zero) and an event.
    assert_eq!(core.use_wheel_answer(2, 0, 0.2), WheelSource::Missing);
    assert_eq!(core.counters().wheel_missing, 1);
    assert!(
        core.events()
            .iter()
            .any(|e| e.code == edm_msgs::EventCode::CommandsStale.code()
                && e.detail == 1
                && e.sequence == 2)
    );
}

#[test]
fn lockstep_runs_are_deterministic() {
    let run = || {
        let mut core = wheels_external("arm7_large_spacecraft");
        for k in 1..=300 {
            lockstep_step(&mut core, k, 0.05 * (k as f64 * 0.03).cos());
        }
        *core.state_message(0, 0)
    };
    assert_eq!(run(), run());
}
