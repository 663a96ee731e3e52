//! Acceptance (c): the Table 2 maneuver of `wheel_feedforward.rs` with undersized wheels
//! (see `UNDERSIZED_SPEED_RAD_S`): the saturation is reported — which wheel, which limit,
//! when — and the attitude, held until then, drifts afterwards. `jets` mode holds the attitude through the same maneuver and reports its fuel;
//! `wheels+jets` lets the jets back the saturated wheels up.
#![allow(clippy::unwrap_used)]

use edm_numeric::{Profile, ProfiledPath};
use edm_simulation::{ControlMode, Feedforward, LimitKind, SimConfig, Simulator, Trajectory};
use edm_testkit::shipped_model;

const FROM: [f64; 3] = [0.3, 0.8, -0.6];
const TO: [f64; 3] = [1.6, -0.6, 1.2];
/// Rotor speed limit of the undersized wheels (rad/s): with 0.05 kg·m² rotors, 1.5 N·m·s of
/// capacity, well below the momentum the maneuver needs about z.
const UNDERSIZED_SPEED_RAD_S: f64 = 30.0;

fn maneuver() -> Trajectory {
    ProfiledPath::between(&FROM, &TO, 2.0, Profile::HalfSine)
        .unwrap()
        .into()
}

fn config(mode: ControlMode, undersized: bool) -> SimConfig {
    let mut c = SimConfig::default();
    c.control.mode = mode;
    c.wheels.feedforward = Feedforward::Kernel;
    c.wheels.attitude_feedback = false;
    if undersized {
        let mut cluster = c.wheel_cluster_config().unwrap();
        for w in &mut cluster.wheels {
            w.speed_max_rad_s = UNDERSIZED_SPEED_RAD_S;
        }
        c.wheels.wheel = Some(cluster.wheels);
    }
    c
}

/// Runs 2.5 s; returns the attitude error (rad) after every step.
fn run(sim: &mut Simulator) -> Vec<(f64, f64)> {
    let mut errors = Vec::new();
    while sim.time() < 2.5 - 1e-9 {
        sim.step().unwrap();
        errors.push((sim.time(), sim.attitude_error_rad()));
    }
    errors
}

#[test]
fn undersized_wheels_saturate_visibly_and_the_attitude_then_drifts() {
    let model = shipped_model("table2_three_link");
    let mut sim =
        Simulator::with_trajectory(model, &config(ControlMode::Wheels, true), maneuver()).unwrap();
    let errors = run(&mut sim);
    let names = sim.wheel_names();
    for e in sim.clip_episodes() {
        println!(
            "clip: wheel {} ({}), limit {}, from {:.3} s to {:.3} s ({} steps, up to {:.3} N·m clipped)",
            e.wheel,
            names[e.wheel],
            e.limit.name(),
            e.start_s,
            e.end_s,
            e.steps,
            e.max_clipped_nm
        );
    }
    for c in sim.severity_changes() {
        println!(
            "monitor: t = {:.3} s, wheel {} ({}), {} {} -> {}, margin {:.3}, time to saturation {:.3} s",
            c.time_s,
            c.wheel,
            names[c.wheel],
            c.kind,
            c.from,
            c.to,
            c.margin,
            c.time_to_saturation_s
        );
    }
    let first = sim
        .clip_episodes()
        .iter()
        .find(|e| e.limit == LimitKind::Speed)
        .expect("the speed limit must be reported");
    assert_eq!(
        names[first.wheel], "rw_z",
        "the planar arm loads the z wheel"
    );
    assert!(
        sim.severity_changes()
            .iter()
            .any(|c| c.wheel == first.wheel && c.kind == "momentum" && c.to == "saturated"),
        "the monitor must report the momentum saturation"
    );
    let t_sat = first.start_s;
    let before = errors
        .iter()
        .filter(|(t, _)| *t <= t_sat)
        .fold(0.0_f64, |a, (_, e)| a.max(*e));
    let end = errors.last().unwrap().1;
    println!(
        "undersized wheels: first speed clip at {t_sat:.3} s; attitude error until then \
         {before:.3e} rad, at the end {end:.3e} rad ({:.2} deg)",
        end.to_degrees()
    );
    assert!(t_sat > 0.05 && t_sat < 2.0, "saturation at {t_sat} s");
    assert!(before < 1e-4, "held until saturation: {before:e} rad");
    assert!(
        end > 1e-2,
        "the attitude must drift after saturation: {end:e} rad"
    );
}

#[test]
fn jets_hold_the_attitude_and_report_fuel() {
    let model = shipped_model("table2_three_link");
    let mut free =
        Simulator::with_trajectory(model.clone(), &config(ControlMode::Free, false), maneuver())
            .unwrap();
    run(&mut free);
    let free_error = free.metrics().max_attitude_error_rad;
    let mut jets =
        Simulator::with_trajectory(model.clone(), &config(ControlMode::Jets, false), maneuver())
            .unwrap();
    run(&mut jets);
    let held = jets.metrics().max_attitude_error_rad;
    let fuel = jets.state().fuel;
    println!(
        "jets mode: max attitude error {held:.3e} rad (free: {free_error:.3e} rad); fuel \
         rotational {:.6e} kg, translational {:.6e} kg, total {:.6e} kg (Isp {} s, arm {} m)",
        fuel.rotational_kg,
        fuel.translational_kg,
        fuel.total_kg(),
        SimConfig::default().jets.isp_s,
        SimConfig::default().jets.moment_arm_m
    );
    assert!(held < 0.02, "jets hold the attitude: {held:e} rad");
    assert!(held < free_error / 20.0);
    // The fuel amounts and the position hold against numbers derived independently:
    // `jet_fuel.rs`. Here only that both parts fired.
    assert!(fuel.rotational_kg > 0.0 && fuel.translational_kg > 0.0);
    assert!(jets.state().work.external_j != 0.0);

    let mut backup =
        Simulator::with_trajectory(model, &config(ControlMode::WheelsJets, true), maneuver())
            .unwrap();
    run(&mut backup);
    let bfuel = backup.state().fuel;
    println!(
        "wheels+jets, undersized wheels: max attitude error {:.3e} rad; fuel rotational {:.6e} \
         kg, translational {:.6e} kg; clip episodes {}",
        backup.metrics().max_attitude_error_rad,
        bfuel.rotational_kg,
        bfuel.translational_kg,
        backup.clip_episodes().len()
    );
    assert!(!backup.clip_episodes().is_empty());
    assert!(backup.metrics().max_attitude_error_rad < 0.05);
    assert!(
        bfuel.rotational_kg < fuel.rotational_kg,
        "the wheels save attitude fuel"
    );
}
