//! Jet fuel and position hold against numbers this test derives itself, not the simulator's
//! bookkeeping: a spacecraft the jets hold still must receive, from the jets, the rate of
//! change of the momentum the arm's motion has — `F = dp/dt`, `τ = dl/dt − c₀ × F` with
//! `(p, l)` the arm's momentum about the spacecraft origin with the spacecraft at rest (the
//! testkit's naive body-by-body reference), differentiated along the commanded maneuver. The
//! idealised throttled jets then burn `∫|F| dt / (Isp g₀)` for the position and
//! `∫|τ| dt / (arm · Isp g₀)` for the attitude (the paper's split, `DESIGN.md`).
#![allow(clippy::unwrap_used)]

use edm_numeric::{Profile, ProfiledPath, Side};
use edm_simulation::{ControlMode, SimConfig, Simulator};
use edm_testkit::reference::{body_motions, momentum};
use edm_testkit::shipped_model;
use nalgebra::{UnitQuaternion, Vector3};

const FROM: [f64; 3] = [0.3, 0.8, -0.6];
const TO: [f64; 3] = [1.6, -0.6, 1.2];
const DURATION_S: f64 = 2.0;
/// Standard gravity (m/s²), written here on its own.
const G0: f64 = 9.80665;

/// `(F, τ)` the jets must apply at `t` to hold the spacecraft still: the force through the
/// spacecraft's centre of mass `c0` and the couple torque (N, N·m; spacecraft = inertial axes).
fn required_wrench(
    model: &edm_model::Model,
    path: &ProfiledPath,
    c0: &Vector3<f64>,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let arm_momentum = |t: f64| {
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        path.sample(t, Side::Right, &mut q, &mut qd, &mut qdd);
        let (p, l, _) = momentum(&body_motions(
            model,
            &q,
            &Vector3::zeros(),
            &Vector3::zeros(),
            &qd,
        ));
        (p, l)
    };
    // Central difference, h = 1e-4 s: truncation O(h² d³p/dt³) ≈ 1e-8 of the force.
    let h = 1e-4;
    let (pp, lp) = arm_momentum(t + h);
    let (pm, lm) = arm_momentum(t - h);
    let force = (pp - pm) / (2.0 * h);
    let torque_origin = (lp - lm) / (2.0 * h);
    (force, torque_origin - c0.cross(&force))
}

#[test]
fn jet_fuel_is_the_momentum_the_arm_transfers_and_the_position_is_held() {
    let model = shipped_model("table2_three_link");
    let mut config = SimConfig::default();
    config.control.mode = ControlMode::Jets;
    let path = ProfiledPath::between(&FROM, &TO, DURATION_S, Profile::HalfSine).unwrap();
    let mut sim = Simulator::with_trajectory(model.clone(), &config, path.clone().into()).unwrap();
    let c0 = model.bodies()[0].inertia.com;
    let mass: f64 = model.bodies().iter().map(|b| b.inertia.mass).sum();

    // The test's own integral (trapezoid at 1 ms over the maneuver) of |F| and |τ|.
    let dt = 1e-3;
    let n = (DURATION_S / dt).round() as usize;
    let (mut force_integral, mut torque_integral, mut peak_force) = (0.0, 0.0, 0.0_f64);
    for k in 0..=n {
        let t = (k as f64 * dt).clamp(1e-4, DURATION_S - 1e-4);
        let (f, tau) = required_wrench(&model, &path, &c0, t);
        let w = if k == 0 || k == n { 0.5 } else { 1.0 };
        force_integral += w * f.norm() * dt;
        torque_integral += w * tau.norm() * dt;
        peak_force = peak_force.max(f.norm());
    }
    let isp = config.jets.isp_s;
    let arm = config.jets.moment_arm_m;
    let expected_translational = force_integral / (isp * G0);
    let expected_rotational = torque_integral / (arm * isp * G0);

    // Run the maneuver and 1 s at rest (the PD laws settle the small errors left).
    let mut max_offset = 0.0_f64;
    while sim.time() < DURATION_S + 1.0 - 1e-9 {
        sim.step().unwrap();
        let s = sim.state();
        let [w, x, y, z] = s.attitude_wxyz;
        let rot = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        let centroid = Vector3::from(s.position_n_m) + rot * c0;
        max_offset = max_offset.max((centroid - c0).norm());
    }
    let fuel = sim.state().fuel;
    let ratio_t = fuel.translational_kg / expected_translational;
    let ratio_r = fuel.rotational_kg / expected_rotational;
    // A critically damped PD loop of natural frequency ωₙ with gain K_p = ωₙ² M turns a
    // disturbance force F(t) into an offset of at most max|F| / (M ωₙ²) (its impulse
    // response t·e^(−ωₙt) is non-negative with integral 1/ωₙ²): the bound for the centroid.
    let wn = config.jets.position_bandwidth_rad_s;
    let offset_bound = peak_force / (mass * wn * wn);
    println!(
        "jets: fuel translational {:.6e} kg (derived {expected_translational:.6e}, ratio \
         {ratio_t:.4}), rotational {:.6e} kg (derived {expected_rotational:.6e}, ratio \
         {ratio_r:.4}); peak force {peak_force:.3} N; centroid offset max {max_offset:.3e} m \
         (bound {offset_bound:.3e} m)",
        fuel.translational_kg, fuel.rotational_kg
    );
    // The PD laws lag the disturbance and overshoot it a little, then correct what is left
    // after the move, so they burn somewhat more than the exact |F|, |τ| (1.21 and 1.09 times
    // here; the run is deterministic): within 25 %. A jet model off by a factor of two (Isp,
    // g₀, the arm, a doubled force or torque) is 100 % or 50 % off.
    assert!(
        (ratio_t - 1.0).abs() < 0.25,
        "translational fuel ratio {ratio_t}"
    );
    assert!(
        (ratio_r - 1.0).abs() < 0.25,
        "rotational fuel ratio {ratio_r}"
    );
    // Held to about a centimetre (1.1 cm here), within the linear PD bound above (1.5 cm)
    // — not "millimetres", as an earlier printout claimed without asserting it.
    assert!(
        max_offset <= offset_bound,
        "centroid offset {max_offset} m, bound {offset_bound} m"
    );
}
