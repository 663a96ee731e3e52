//! The simulator on its O(n) dynamics (`integrator.dynamics = "articulated"`, the default)
//! against the reference that builds `H` and factors (`"mass_matrix"`): 10 s of every
//! control mode with a prescribed and a tracked arm, the published states compared at every
//! step; and momentum conservation of the articulated run without external force.
#![allow(clippy::unwrap_used)]

use edm_simulation::{ArmMode, ControlMode, Dynamics, SimState, Simulator};
use edm_testkit::shipped_model;

#[path = "../benches/shared/modes.rs"]
mod modes;

/// 2 s half-sine moves between waypoints that keep every joint moving (14 s of them).
fn simulator(model: &str, mode: ControlMode, arm: ArmMode, dynamics: Dynamics) -> Simulator {
    modes::sweeping(shipped_model(model), 7, mode, arm, dynamics)
}

/// The state's fields, each a list of numbers.
fn fields(s: &SimState) -> Vec<(&'static str, Vec<f64>)> {
    vec![
        ("attitude", s.attitude_wxyz.to_vec()),
        ("position", s.position_n_m.to_vec()),
        ("velocity", s.velocity_b_m_s.to_vec()),
        ("angular velocity", s.angular_velocity_b_rad_s.to_vec()),
        ("q", s.q.clone()),
        ("qd", s.qd.clone()),
        ("qdd", s.qdd.clone()),
        ("joint effort", s.joint_effort.clone()),
        ("wheel speed", s.wheel_speed_rad_s.clone()),
        ("fuel", vec![s.fuel.rotational_kg, s.fuel.translational_kg]),
        ("linear momentum", s.linear_momentum_n.to_vec()),
        ("angular momentum", s.angular_momentum_n.to_vec()),
        ("kinetic energy", vec![s.kinetic_energy_j]),
        (
            "work",
            vec![s.work.joints_j, s.work.wheel_motors_j, s.work.external_j],
        ),
        ("rotational disturbance", vec![s.rotational_disturbance_rad]),
    ]
}

/// Runs both for `duration` s; returns, per field, the largest difference over the run
/// relative to the field's largest magnitude over the run (the worst field first), and the
/// articulated run's momentum drift. The total momentum stays ≈ 0 in a free run, so its scale
/// is that of its parts (`Metrics::{linear,angular}_scale_max`: `|A ν_b| + |B q̇| + …`).
fn compare(
    model: &str,
    mode: ControlMode,
    arm: ArmMode,
    duration: f64,
) -> (Vec<(&'static str, f64)>, f64) {
    let mut a = simulator(model, mode, arm, Dynamics::Articulated);
    let mut h = simulator(model, mode, arm, Dynamics::MassMatrix);
    let count = fields(a.state()).len();
    let (mut diff, mut scale) = (vec![0.0_f64; count], vec![0.0_f64; count]);
    while a.time() < duration - 1e-9 {
        a.step().unwrap();
        h.step().unwrap();
        for (k, ((_, x), (_, y))) in fields(a.state()).iter().zip(fields(h.state())).enumerate() {
            for (u, v) in x.iter().zip(&y) {
                diff[k] = diff[k].max((u - v).abs());
                scale[k] = scale[k].max(v.abs());
            }
        }
    }
    let names = fields(a.state());
    let (omega, disturbance) = free_rotation(model, arm, duration);
    for (k, (name, _)) in names.iter().enumerate() {
        match *name {
            "linear momentum" => scale[k] = scale[k].max(h.metrics().linear_scale_max),
            "angular momentum" => scale[k] = scale[k].max(h.metrics().angular_scale_max),
            "angular velocity" => scale[k] = scale[k].max(omega),
            "rotational disturbance" => scale[k] = scale[k].max(disturbance),
            _ => {}
        }
    }
    let mut rel: Vec<(&'static str, f64)> = names
        .iter()
        .zip(diff.iter().zip(&scale))
        .filter(|(_, (_, s))| **s > 0.0)
        .map(|((name, _), (d, s))| (*name, d / s))
        .collect();
    rel.sort_by(|x, y| y.1.total_cmp(&x.1));
    (rel, a.metrics().momentum_drift())
}

/// With wheels or jets holding the attitude, `ω` stays near zero and is no scale for itself:
/// its scale is the rotation the same arm motion causes free floating (largest `|ω_b|`
/// component, and `∫|ω| dt` at the end; reference path).
fn free_rotation(model: &str, arm: ArmMode, duration: f64) -> (f64, f64) {
    let mut sim = simulator(model, ControlMode::Free, arm, Dynamics::MassMatrix);
    let mut omega = 0.0_f64;
    while sim.time() < duration - 1e-9 {
        sim.step().unwrap();
        for w in sim.state().angular_velocity_b_rad_s {
            omega = omega.max(w.abs());
        }
    }
    (omega, sim.state().rotational_disturbance_rad)
}

/// The solve's outputs (`q̈`, efforts) are compared to 1e-11, the integrated state to 1e-12:
/// per evaluation the two paths differ by up to ≈ κ(H) ε (κ ≤ 1.2e6 for these models,
/// measured 1.1e-12 at random states in `edm-dynamics/tests/articulated.rs`), and
/// integration averages that over a step.
fn tolerance(field: &str) -> f64 {
    match field {
        "qdd" | "joint effort" => 1e-11,
        _ => 1e-12,
    }
}

fn worst_excess(rel: &[(&'static str, f64)]) -> f64 {
    rel.iter()
        .map(|(f, r)| r / tolerance(f))
        .fold(0.0, f64::max)
}

const MODES: [ControlMode; 4] = [
    ControlMode::Free,
    ControlMode::Wheels,
    ControlMode::Jets,
    ControlMode::WheelsJets,
];

/// Every field of the published state agrees to [`tolerance`] of its scale (its largest
/// magnitude over the run, or the scales above), over 1 s and over 10 s, in every mode,
/// prescribed and tracked. (The two solve the same equations to
/// ≈ κ(H) ε per evaluation, `edm-dynamics/tests/articulated.rs`; the controllers' thresholds —
/// jet deadband and minimum impulse, wheel limits — could turn such a difference into a
/// different firing decision, which would show here as a large difference.)
#[test]
fn ten_seconds_of_every_mode_agree_with_the_mass_matrix_path() {
    for arm in [ArmMode::Prescribed, ArmMode::Tracking] {
        for mode in MODES {
            for duration in [1.0, 10.0] {
                let (rel, _) = compare("arm7_large_spacecraft", mode, arm, duration);
                let (worst_field, worst) = rel[0];
                println!(
                    "{}/{}, {duration} s: worst relative difference {worst:.1e} ({worst_field})",
                    mode.name(),
                    arm.name()
                );
                assert!(
                    worst_excess(&rel) <= 1.0,
                    "{}/{} over {duration} s: {rel:?}",
                    mode.name(),
                    arm.name()
                );
            }
        }
    }
}

/// The tree model too (two arms on one spacecraft), 10 s.
#[test]
fn the_dual_arm_tree_agrees_with_the_mass_matrix_path() {
    for arm in [ArmMode::Prescribed, ArmMode::Tracking] {
        for mode in [ControlMode::Free, ControlMode::WheelsJets] {
            let (rel, _) = compare("dual_arm", mode, arm, 10.0);
            println!(
                "dual_arm {}/{}: worst relative difference {:.1e} ({})",
                mode.name(),
                arm.name(),
                rel[0].1,
                rel[0].0
            );
            assert!(worst_excess(&rel) <= 1.0, "{rel:?}");
        }
    }
}

/// Free floating, nothing external: the articulated run conserves the system's linear and
/// angular momentum (rotors included, inertial) to the integrator's accuracy, as the
/// reference does. (The simulator's momentum is its own bookkeeping; `tests/conservation.rs`
/// checks it against the testkit's independent body-by-body momentum.)
#[test]
fn free_floating_articulated_runs_conserve_momentum() {
    for arm in [ArmMode::Prescribed, ArmMode::Tracking] {
        let (_, drift) = compare("arm7_large_spacecraft", ControlMode::Free, arm, 10.0);
        println!("free/{}: momentum drift over 10 s {drift:.1e}", arm.name());
        assert!(drift < 1e-9, "{drift:e}");
    }
}
