//! The 7-DOF simulator in each control mode, as the step benchmark and the step-cost
//! example run it: one model, one hour-long path, five modes.
#![allow(clippy::unwrap_used, dead_code)]

use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ArmMode, ControlMode, Dynamics, SimConfig, Simulator};

pub const MODEL: &str = "arm7_large_spacecraft";

/// A path that keeps every joint moving for an hour: 2 s half-sine moves between waypoints.
pub fn simulator(mode: ControlMode, arm: ArmMode) -> Simulator {
    let model = edm_model::builtin::resolve(MODEL).unwrap().model;
    let n = model.dof();
    let waypoints = edm_testkit::random::sweeping_waypoints(n, 1801);
    let durations = vec![2.0; waypoints.len() - 1];
    let path = ProfiledPath::through(0.0, waypoints, &durations, Profile::HalfSine).unwrap();
    let mut c = SimConfig::default();
    c.control.mode = mode;
    c.arm.mode = arm;
    // `EDM_SIM_DYNAMICS=mass_matrix` times the reference path instead (the same harness).
    if std::env::var("EDM_SIM_DYNAMICS").as_deref() == Ok("mass_matrix") {
        c.integrator.dynamics = Dynamics::MassMatrix;
    }
    Simulator::with_trajectory(model, &c, path.into()).unwrap()
}

pub const CASES: [(&str, ControlMode, ArmMode); 5] = [
    ("free/prescribed", ControlMode::Free, ArmMode::Prescribed),
    (
        "wheels/prescribed",
        ControlMode::Wheels,
        ArmMode::Prescribed,
    ),
    ("jets/prescribed", ControlMode::Jets, ArmMode::Prescribed),
    (
        "wheels+jets/prescribed",
        ControlMode::WheelsJets,
        ArmMode::Prescribed,
    ),
    (
        "wheels+jets/tracking",
        ControlMode::WheelsJets,
        ArmMode::Tracking,
    ),
];
