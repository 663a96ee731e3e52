//! Simulated fuel of a planned trajectory: the simulator stepped in-process exactly as the
//! `edm-sim` lockstep mode does — one joint command per step (`set_joint_command` with the
//! planned sample `(q, q̇, q̈)` at `t_k`, then `step()`), the step equal to the trajectory's
//! sample period — followed by a settling time with the arm held at its last sample.
//!
//! Jets mode (they hold position and attitude) with stiff PD gains
//! ([`HOLD_BANDWIDTH_RAD_S`]) and limits raised out of the way (1e7 N, 1e7 N·m: the jets
//! always produce what the PD asks), as the paper's "hold the spacecraft completely
//! stationary" assumes. Fuel in kg of propellant
//! (edm-simulation: rotational `∫|τ|/(arm·Isp·g₀) dt`, translational `∫|F|/(Isp·g₀) dt`).
//!
//! Two independent checks come with it: a free-floating run whose `∫|ω_b| dt` must equal
//! the planner's `∫|Z2 q̇| dt`, and the fuel of a spacecraft held rigidly, from the kernel
//! alone: with the spacecraft still, the system momentum is `B q̇` (`B` the coupling block of
//! `H`), so the jets must apply `F = d/dt(B_v q̇)` and, about the spacecraft centroid `c₀`,
//! `τ = d/dt(B_ω q̇ − c₀ × B_v q̇)` (central differences between samples); the estimates are
//! `∫|τ| dt / (arm·Isp·g₀)` and `∫|F| dt / (Isp·g₀)`. The PD jets hold the spacecraft only
//! nearly still, so they agree to a few per cent, not exactly.

use anyhow::{Context, ensure};
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_plan::Trajectory;
use edm_plan::metrics::simpson;
use edm_simulation::control::jets::G0_M_S2;
use edm_simulation::{ControlMode, JointCommand, SimConfig, Simulator};
use nalgebra::Vector3;
use serde::Serialize;

/// Settling time after the motion (s): the jets null what is left.
pub const SETTLE_S: f64 = 1.0;

/// Natural frequency of the jets' attitude and position PD (rad/s, damping ratio 1): stiff,
/// so that the spacecraft is held nearly still as the paper's simulations assume (the
/// built-in 10 and 5 rad/s let it drift during fast motions and use less translational
/// fuel; see docs/EXPERIMENTS.md for the sensitivity).
pub const HOLD_BANDWIDTH_RAD_S: f64 = 30.0;

/// Fuel and rates of one simulated trajectory.
#[derive(Debug, Clone, Serialize)]
pub struct FuelRun {
    /// Propellant for attitude and for position over motion + settling (kg).
    pub rotational_kg: f64,
    pub translational_kg: f64,
    /// Sample times (s) and the mass flows at them (kg/s).
    #[serde(skip)]
    pub t_s: Vec<f64>,
    #[serde(skip)]
    pub rotational_rate_kg_s: Vec<f64>,
    #[serde(skip)]
    pub translational_rate_kg_s: Vec<f64>,
    /// Largest attitude error while the jets hold (rad).
    pub max_attitude_error_rad: f64,
    /// Free-floating check: `∫|ω_b| dt` of the simulator (rad).
    pub free_rotation_rad: f64,
    /// Rigidly held estimates from the kernel (kg), see the module docs.
    pub rotational_estimate_kg: f64,
    pub translational_estimate_kg: f64,
}

/// The jets configuration of the experiments.
pub fn jets_config() -> SimConfig {
    let mut c = SimConfig::default();
    c.control.mode = ControlMode::Jets;
    c.jets.force_max_n = 1e7;
    c.jets.torque_max_nm = 1e7;
    c.jets.min_impulse_n_s = 0.0;
    c.jets.attitude_deadband_rad = 0.0;
    c.jets.attitude_bandwidth_rad_s = HOLD_BANDWIDTH_RAD_S;
    c.jets.position_bandwidth_rad_s = HOLD_BANDWIDTH_RAD_S;
    c
}

/// Steps `sim` through `traj` one command per step, then `settle_steps` holding the end;
/// calls `each` after every step.
fn lockstep(
    sim: &mut Simulator,
    traj: &Trajectory,
    settle_steps: usize,
    mut each: impl FnMut(&Simulator),
) -> anyhow::Result<()> {
    let n = traj.q.first().map_or(0, Vec::len);
    let zeros = vec![0.0; n];
    for k in 0..traj.len() {
        sim.set_joint_command(JointCommand {
            q: &traj.q[k],
            qd: &traj.qd[k],
            qdd: &traj.qdd[k],
        })
        .with_context(|| format!("joint command {k}"))?;
        sim.step().with_context(|| format!("step {k}"))?;
        each(sim);
    }
    let last = traj.q.last().context("empty trajectory")?;
    for k in 0..settle_steps {
        sim.set_joint_command(JointCommand {
            q: last,
            qd: &zeros,
            qdd: &zeros,
        })
        .with_context(|| format!("settling command {k}"))?;
        sim.step().with_context(|| format!("settling step {k}"))?;
        each(sim);
    }
    Ok(())
}

/// Simulates `traj` (evenly spaced samples) with the jets holding the spacecraft, and the
/// free-floating check.
pub fn simulate(model: &Model, traj: &Trajectory) -> anyhow::Result<FuelRun> {
    ensure!(traj.len() >= 2, "a trajectory needs two samples");
    let dt = traj.t[1] - traj.t[0];
    let mut config = jets_config();
    config.integrator.step_s = dt;
    let settle = (SETTLE_S / dt).round() as usize;
    let mut sim = Simulator::new(model.clone(), &config).context("the jets simulator")?;
    let mut run = FuelRun {
        rotational_kg: 0.0,
        translational_kg: 0.0,
        t_s: Vec::new(),
        rotational_rate_kg_s: Vec::new(),
        translational_rate_kg_s: Vec::new(),
        max_attitude_error_rad: 0.0,
        free_rotation_rad: 0.0,
        rotational_estimate_kg: 0.0,
        translational_estimate_kg: 0.0,
    };
    lockstep(&mut sim, traj, settle, |s| {
        let j = s.last_jets();
        // The flow of the step that just ended, at its start time.
        run.t_s.push(s.time() - dt);
        run.rotational_rate_kg_s.push(j.rotational_flow_kg_s);
        run.translational_rate_kg_s.push(j.translational_flow_kg_s);
        run.max_attitude_error_rad = run.max_attitude_error_rad.max(s.attitude_error_rad());
    })?;
    let fuel = sim.state().fuel;
    run.rotational_kg = fuel.rotational_kg;
    run.translational_kg = fuel.translational_kg;

    let mut free = jets_config();
    free.control.mode = ControlMode::Free;
    free.integrator.step_s = dt;
    let mut sim = Simulator::new(model.clone(), &free).context("the free-floating simulator")?;
    lockstep(&mut sim, traj, 0, |_| {})?;
    run.free_rotation_rad = sim.state().rotational_disturbance_rad;

    let (torque, force) = held_wrench(model, traj)?;
    let j = &config.jets;
    run.rotational_estimate_kg = simpson(&traj.t, &torque) / (j.moment_arm_m * j.isp_s * G0_M_S2);
    run.translational_estimate_kg = simpson(&traj.t, &force) / (j.isp_s * G0_M_S2);
    Ok(run)
}

/// `|τ|` (N·m) and `|F|` (N) at every sample that hold the spacecraft rigidly still: the
/// rates of change of the system's angular momentum about the spacecraft centroid and of its
/// linear momentum, `B q̇` with the spacecraft at rest (central differences; one-sided at
/// the ends).
fn held_wrench(model: &Model, traj: &Trajectory) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let mut ws = Workspace::new(model);
    let c0 = model.bodies()[0].inertia.com;
    let zeros = vec![0.0; model.dof()];
    let mut momentum: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(traj.len());
    for k in 0..traj.len() {
        evaluate(
            model,
            &mut ws,
            JointState {
                q: &traj.q[k],
                qd: &zeros,
                qdd: &zeros,
            },
        )?;
        let h = ws.b() * nalgebra::DVector::from_column_slice(&traj.qd[k]);
        let p = Vector3::new(h[0], h[1], h[2]);
        let l = Vector3::new(h[3], h[4], h[5]) - c0.cross(&p);
        momentum.push((p, l));
    }
    let n = momentum.len();
    let mut torque = Vec::with_capacity(n);
    let mut force = Vec::with_capacity(n);
    for k in 0..n {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let dt = traj.t[b] - traj.t[a];
        force.push(((momentum[b].0 - momentum[a].0) / dt).norm());
        torque.push(((momentum[b].1 - momentum[a].1) / dt).norm());
    }
    Ok((torque, force))
}
