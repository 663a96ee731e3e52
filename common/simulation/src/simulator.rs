//! The stepping API: build once, set inputs, `step()`, read the state.
//!
//! One step spans `[t, t + Δt]` (`integrator.step_s`). At its start the controllers run on
//! the state at `t` and their outputs are held over the step: jet force and torque, wheel
//! motor torques (after the limits), tracking joint efforts. Then `substeps` RK4 steps
//! integrate the dynamics ([`crate::plant`]); a prescribed arm motion is sampled at every RK4
//! stage and `q, q̇` are reset to their exact values after each RK4 step; the quaternion is
//! renormalised. A final evaluation at `t + Δt` gives the momentum, energy and joint efforts
//! reported. `H` and the bias are recomputed only when `q` (and `ν`) change: the next step's
//! first stage reuses the end evaluation's, and a prescribed step's mid-point stages share
//! one `H`, as do its last stage and the end evaluation.
//!
//! The kernel feedforward is `u = G⁺ τ_w,b` with `τ_w,b` from `edm_dynamics::wheel::wheel_torque` on the
//! commanded `(q, q̇, q̈)` at the middle of the step, `t + Δt/2`: the held torque's impulse
//! over the step then matches the continuous one to O(Δt³) instead of O(Δt²). With jets
//! holding the position (`wheels+jets`), the moment of their force about the system centre of
//! mass, `(c₀ − c) × F_b`, is added: the kernel's `τ_w,b` assumes no external force.
//!
//! The per-step path does not allocate (a counting-allocator test checks it).
//!
//! By job: [`Simulator`] and its accessors here; building and (re)initialising in `setup`;
//! inputs (trajectories, joint and wheel commands) in `commands`; the step itself in
//! `stepping`; the published state and the running metrics in `output`.

mod commands;
mod output;
mod setup;
mod stepping;

use edm_dynamics::Workspace;
use edm_model::Model;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::config::{ArmMode, ControlMode, Feedforward, SimConfig};
use crate::control::arm::ComputedTorque;
use crate::control::jets::{JetController, JetOutput};
use crate::control::wheels::{ClipEpisode, SeverityChange, WheelController, WheelTelemetry};
use crate::error::SimError;
use crate::motion::{ArmMotion, MotionSource};
use crate::plant::{HeldInputs, Layout, Plant};
use crate::state::{Fuel, Metrics, SimState};
use crate::trajectory::Trajectory;

/// Largest jump (rad or m) a new prescribed motion may make from the present joint positions.
pub const CONTINUITY_TOLERANCE: f64 = 1e-6;

/// A spacecraft + arm + wheels simulation.
#[derive(Debug)]
pub struct Simulator {
    model: Model,
    mode: ControlMode,
    arm_mode: ArmMode,
    feedforward: Feedforward,
    dt: f64,
    substeps: u32,
    steps: u64,
    plant: Plant,
    x: Vec<f64>,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    inputs: HeldInputs,
    motion: ArmMotion,
    wheels: Option<WheelController>,
    jets: Option<JetController>,
    config: SimConfig,
    tracking: ComputedTorque,
    ff_ws: Workspace,
    cmd_q: Vec<f64>,
    cmd_qd: Vec<f64>,
    cmd_qdd: Vec<f64>,
    qdd_star: Vec<f64>,
    external_wheel: Vec<f64>,
    attitude_ref: UnitQuaternion<f64>,
    centroid_ref_n: Vector3<f64>,
    spacecraft_com_b: Vector3<f64>,
    fuel: Fuel,
    p0: Vector3<f64>,
    l0: Vector3<f64>,
    state: SimState,
    metrics: Metrics,
    last_jets: JetOutput,
}

impl Simulator {
    /// Builds a simulator at rest (unless `config.initial` says otherwise) with the arm held
    /// at `q = 0`. Validates the config and the wheel cluster.
    pub fn new(model: Model, config: &SimConfig) -> Result<Simulator, SimError> {
        setup::validate(config)?;
        let mode = config.control.mode;
        let n = model.dof();
        let (wheels, rotors) = setup::wheels(config)?;
        let m = rotors.len();
        let jets = setup::jets(config);
        let plant = Plant::new(&model, rotors, config.integrator.dynamics);
        let x = setup::initial_state(config, plant.layout)?;
        let attitude_ref = quat_of(&x);
        let len = x.len();
        let mut sim = Simulator {
            spacecraft_com_b: model.bodies()[0].inertia.com,
            tracking: ComputedTorque::new(
                &model,
                config.arm.tracking_bandwidth_rad_s,
                config.arm.tracking_damping_ratio,
                config.arm.limit_efforts,
            ),
            ff_ws: Workspace::new(&model),
            mode,
            arm_mode: config.arm.mode,
            feedforward: config.wheels.feedforward,
            dt: config.integrator.step_s,
            substeps: config.integrator.substeps,
            steps: 0,
            plant,
            x,
            k: [
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
            ],
            stage: vec![0.0; len],
            inputs: HeldInputs::zero(n, m),
            motion: ArmMotion::new(MotionSource::Hold { q: vec![0.0; n] }, n),
            wheels,
            jets,
            config: config.clone(),
            cmd_q: vec![0.0; n],
            cmd_qd: vec![0.0; n],
            cmd_qdd: vec![0.0; n],
            qdd_star: vec![0.0; n],
            external_wheel: vec![0.0; m],
            attitude_ref,
            centroid_ref_n: Vector3::zeros(),
            fuel: Fuel::default(),
            p0: Vector3::zeros(),
            l0: Vector3::zeros(),
            state: SimState::new(n, m),
            metrics: Metrics::default(),
            last_jets: JetOutput::default(),
            model,
        };
        sim.initialise()?;
        Ok(sim)
    }

    /// [`Simulator::new`] with the arm placed at the trajectory's start and following it.
    pub fn with_trajectory(
        model: Model,
        config: &SimConfig,
        trajectory: Trajectory,
    ) -> Result<Simulator, SimError> {
        let mut sim = Simulator::new(model, config)?;
        sim.set_trajectory(trajectory)?;
        Ok(sim)
    }

    fn position_n(&self) -> Vector3<f64> {
        Vector3::new(
            self.x[Layout::POS],
            self.x[Layout::POS + 1],
            self.x[Layout::POS + 2],
        )
    }

    fn omega_b(&self) -> Vector3<f64> {
        Vector3::new(
            self.x[Layout::OMEGA],
            self.x[Layout::OMEGA + 1],
            self.x[Layout::OMEGA + 2],
        )
    }

    /// Simulation time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The step (s).
    pub fn step_s(&self) -> f64 {
        self.dt
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn mode(&self) -> ControlMode {
        self.mode
    }
    pub fn arm_mode(&self) -> ArmMode {
        self.arm_mode
    }
    /// The state at the end of the last step.
    pub fn state(&self) -> &SimState {
        &self.state
    }
    /// Running figures of merit.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }
    /// The attitude as a unit quaternion (body → inertial).
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        quat_of(&self.x)
    }
    /// The attitude's rotation angle from the reference (rad).
    pub fn attitude_error_rad(&self) -> f64 {
        (self.attitude_ref.inverse() * quat_of(&self.x)).angle()
    }
    /// Wheel telemetry of the last step (`None` without wheels).
    pub fn wheel_telemetry(&self) -> Option<&WheelTelemetry> {
        self.wheels.as_ref().map(|w| &w.telemetry)
    }
    /// Wheel names in cluster order (empty without wheels).
    pub fn wheel_names(&self) -> Vec<&str> {
        self.wheels
            .as_ref()
            .map(|w| {
                w.pipeline
                    .cluster()
                    .wheels()
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect()
            })
            .unwrap_or_default()
    }
    /// Every run of steps in which a limit clipped a wheel torque.
    pub fn clip_episodes(&self) -> &[ClipEpisode] {
        self.wheels.as_ref().map_or(&[], |w| &w.episodes)
    }
    /// Every saturation-severity change the monitor reported.
    pub fn severity_changes(&self) -> &[SeverityChange] {
        self.wheels.as_ref().map_or(&[], |w| &w.changes)
    }
    /// Clip episodes and severity changes not stored because the logs were full.
    pub fn dropped_events(&self) -> u64 {
        self.wheels.as_ref().map_or(0, |w| w.dropped_events)
    }
    /// The jet command of the last step.
    pub fn last_jets(&self) -> &JetOutput {
        &self.last_jets
    }
}

fn quat_of(x: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(x[0], x[1], x[2], x[3]))
}

fn normalise_quaternion(x: &mut [f64]) {
    let norm = x[..4].iter().map(|v| v * v).sum::<f64>().sqrt();
    for v in &mut x[..4] {
        *v /= norm;
    }
}
