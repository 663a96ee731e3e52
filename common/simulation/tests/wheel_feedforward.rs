//! Acceptance (b): on the paper's Table 2 arm, a 2 s maneuver with a half-sine velocity
//! profile. `wheels` mode with the kernel feedforward `u = G⁺ τ_w,b` and no feedback holds the
//! attitude to < 1e-4 rad; `free` mode drifts by tens of degrees. Both numbers are printed
//! (`cargo test -p edm-simulation --test wheel_feedforward -- --nocapture`).
#![allow(clippy::unwrap_used)]

use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ControlMode, Feedforward, SimConfig, Simulator, Trajectory};
use edm_testkit::shipped_model;

/// A sizeable rest-to-rest move of all three joints in 2 s (rad).
pub const FROM: [f64; 3] = [0.3, 0.8, -0.6];
pub const TO: [f64; 3] = [1.6, -0.6, 1.2];

fn maneuver() -> Trajectory {
    ProfiledPath::between(&FROM, &TO, 2.0, Profile::HalfSine)
        .unwrap()
        .into()
}

/// Runs the maneuver (plus 0.5 s at rest) and returns the largest attitude error (rad).
fn run(mode: ControlMode, cluster: &str) -> (f64, Simulator) {
    let mut config = SimConfig::default();
    config.control.mode = mode;
    config.wheels.cluster = Some(cluster.to_owned());
    config.wheels.feedforward = Feedforward::Kernel;
    config.wheels.attitude_feedback = false;
    let model = shipped_model("table2_three_link");
    let mut sim = Simulator::with_trajectory(model, &config, maneuver()).unwrap();
    while sim.time() < 2.5 - 1e-9 {
        sim.step().unwrap();
    }
    (sim.metrics().max_attitude_error_rad, sim)
}

#[test]
fn the_kernel_feedforward_holds_the_attitude_where_free_floating_drifts() {
    let (free, _) = run(ControlMode::Free, "three_orthogonal");
    println!(
        "table2_three_link, 2 s half-sine {FROM:?} -> {TO:?}: free mode max attitude error \
         {free:.6e} rad ({:.2} deg)",
        free.to_degrees()
    );
    for cluster in ["three_orthogonal", "pyramid4"] {
        let (held, sim) = run(ControlMode::Wheels, cluster);
        let peak_momentum = sim
            .state()
            .wheel_momentum_n_m_s
            .iter()
            .fold(0.0_f64, |a, h| a.max(h.abs()));
        println!(
            "table2_three_link, same maneuver: wheels mode ({cluster}, kernel feedforward, no \
             feedback) max attitude error {held:.6e} rad; final rotor momenta {:?} N·m·s \
             (largest {peak_momentum:.3}); clip episodes {}",
            sim.state().wheel_momentum_n_m_s,
            sim.clip_episodes().len()
        );
        assert!(
            sim.clip_episodes().is_empty(),
            "{cluster}: the wheels must not clip: {:?}",
            sim.clip_episodes()
        );
        assert!(held < 1e-4, "{cluster}: wheels mode error {held:e} rad");
        // The arm ends at rest, so the wheels end holding no momentum.
        assert!(
            peak_momentum < 1e-6,
            "{cluster}: rotors keep {peak_momentum:e} N·m·s"
        );
    }
    assert!(
        free > 10f64.to_radians(),
        "free mode drifts only {free:e} rad"
    );
}
