//! The 7-DOF simulator in each control mode, as the step benchmark and the step-cost
//! example run it: one model, one hour-long path, five modes.
#![allow(clippy::unwrap_used, dead_code)]

use edm_model::Model;
use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ArmMode, ControlMode, Dynamics, SimConfig, Simulator};

pub const MODEL: &str = "arm7_large_spacecraft";

/// The benchmark's simulator: a path that keeps every joint moving for an hour.
/// `EDM_SIM_DYNAMICS=mass_matrix` times the reference path instead (the same harness).
pub fn simulator(mode: ControlMode, arm: ArmMode) -> Simulator {
    let model = edm_model::builtin::resolve(MODEL).unwrap().model;
    let dynamics = if std::env::var("EDM_SIM_DYNAMICS").as_deref() == Ok("mass_matrix") {
        Dynamics::MassMatrix
    } else {
        Dynamics::Articulated
    };
    sweeping(model, 1800, mode, arm, dynamics)
}

/// `model` in `mode` with `arm`, following `moves` 2 s half-sine moves between waypoints
/// that keep every joint moving (`edm_testkit::random::sweeping_waypoints`). Also the
/// articulated cross-check's workload (`tests/articulated_crosscheck.rs`).
pub fn sweeping(
    model: Model,
    moves: usize,
    mode: ControlMode,
    arm: ArmMode,
    dynamics: Dynamics,
) -> Simulator {
    let waypoints = edm_testkit::random::sweeping_waypoints(model.dof(), moves + 1);
    let durations = vec![2.0; moves];
    let path = ProfiledPath::through(0.0, waypoints, &durations, Profile::HalfSine).unwrap();
    let mut c = SimConfig::default();
    c.control.mode = mode;
    c.arm.mode = arm;
    c.integrator.dynamics = dynamics;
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
