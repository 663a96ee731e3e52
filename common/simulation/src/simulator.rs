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
//! The kernel feedforward is `u = G⁺ τ_w,b` with `τ_w,b` from `edm_dynamics::evaluate` on the
//! commanded `(q, q̇, q̈)` at the middle of the step, `t + Δt/2`: the held torque's impulse
//! over the step then matches the continuous one to O(Δt³) instead of O(Δt²). With jets
//! holding the position (`wheels+jets`), the moment of their force about the system centre of
//! mass, `(c₀ − c) × F_b`, is added: the kernel's `τ_w,b` assumes no external force.
//!
//! The per-step path does not allocate (a counting-allocator test checks it).

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_wheels::WheelCluster;
use edm_wheels::monitor::Thresholds;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::config::{ArmMode, ControlMode, Feedforward, SimConfig};
use crate::control::arm::ComputedTorque;
use crate::control::jets::{JetController, JetOutput};
use crate::control::wheels::{ClipEpisode, SeverityChange, WheelController, WheelTelemetry};
use crate::error::SimError;
use crate::motion::{ArmMotion, JointCommand};
use crate::plant::{ArmDrive, HeldInputs, Layout, Plant, Rotors};
use crate::state::{Fuel, Metrics, SimState};
use crate::trajectory::Trajectory;
use edm_numeric::Side;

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

fn check(key: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::BadValue { key, rule, value })
    }
}

fn positive(key: &'static str, v: f64) -> Result<(), SimError> {
    check(key, v, v > 0.0, "positive and finite")
}

fn non_negative(key: &'static str, v: f64) -> Result<(), SimError> {
    check(key, v, v >= 0.0, "non-negative and finite")
}

fn validate(c: &SimConfig) -> Result<(), SimError> {
    positive("integrator.step_s", c.integrator.step_s)?;
    positive("integrator.substeps", f64::from(c.integrator.substeps))?;
    non_negative(
        "arm.tracking_bandwidth_rad_s",
        c.arm.tracking_bandwidth_rad_s,
    )?;
    non_negative("arm.tracking_damping_ratio", c.arm.tracking_damping_ratio)?;
    non_negative(
        "wheels.attitude_bandwidth_rad_s",
        c.wheels.attitude_bandwidth_rad_s,
    )?;
    non_negative(
        "wheels.attitude_damping_ratio",
        c.wheels.attitude_damping_ratio,
    )?;
    let j = &c.jets;
    positive("jets.isp_s", j.isp_s)?;
    positive("jets.moment_arm_m", j.moment_arm_m)?;
    positive("jets.force_max_n", j.force_max_n)?;
    positive("jets.torque_max_nm", j.torque_max_nm)?;
    non_negative("jets.min_impulse_n_s", j.min_impulse_n_s)?;
    non_negative("jets.attitude_bandwidth_rad_s", j.attitude_bandwidth_rad_s)?;
    non_negative("jets.attitude_damping_ratio", j.attitude_damping_ratio)?;
    non_negative("jets.position_bandwidth_rad_s", j.position_bandwidth_rad_s)?;
    non_negative("jets.position_damping_ratio", j.position_damping_ratio)?;
    non_negative("jets.attitude_deadband_rad", j.attitude_deadband_rad)?;
    non_negative(
        "jets.backup_attitude_deadband_rad",
        j.backup_attitude_deadband_rad,
    )?;
    let i = &c.initial;
    for (key, values) in [
        ("initial.attitude_wxyz", &i.attitude_wxyz[..]),
        ("initial.position_n_m", &i.position_n_m[..]),
        ("initial.velocity_b_m_s", &i.velocity_b_m_s[..]),
        (
            "initial.angular_velocity_b_rad_s",
            &i.angular_velocity_b_rad_s[..],
        ),
    ] {
        for v in values {
            check(key, *v, true, "finite")?;
        }
    }
    let qn: f64 = i.attitude_wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
    positive("initial.attitude_wxyz (norm)", qn)?;
    Ok(())
}

impl Simulator {
    /// Builds a simulator at rest (unless `config.initial` says otherwise) with the arm held
    /// at `q = 0`. Validates the config and the wheel cluster.
    pub fn new(model: Model, config: &SimConfig) -> Result<Simulator, SimError> {
        validate(config)?;
        let mode = config.control.mode;
        let n = model.dof();
        let (wheels, rotors) = if mode.has_wheels() {
            let cluster = WheelCluster::new(&config.wheel_cluster_config()?)?;
            let rotors = Rotors::new(
                cluster.wheels().iter().map(|w| w.axis_b).collect(),
                cluster.wheels().iter().map(|w| w.rotor_inertia).collect(),
            );
            let w = &config.wheels;
            let thresholds = Thresholds {
                caution: w.monitor_caution_fraction,
                warning: w.monitor_warning_fraction,
                saturated: w.monitor_saturated_fraction,
                hysteresis: w.monitor_hysteresis_fraction,
            };
            let ctl = WheelController::new(
                cluster,
                Matrix3::zeros(),
                Matrix3::zeros(),
                w.attitude_feedback,
                thresholds,
            );
            (Some(ctl), rotors)
        } else {
            (None, Rotors::none())
        };
        let m = rotors.len();
        let speeds0 = &config.wheels.initial_speeds_rad_s;
        if mode.has_wheels() && !speeds0.is_empty() && speeds0.len() != m {
            return Err(SimError::WrongLength {
                what: "wheels.initial_speeds_rad_s",
                expected: m,
                got: speeds0.len(),
            });
        }
        let jets = mode.has_jets().then(|| {
            let j = &config.jets;
            JetController {
                kp_att: Matrix3::zeros(),
                kd_att: Matrix3::zeros(),
                kp_pos: 0.0,
                kd_pos: 0.0,
                force_max: j.force_max_n,
                torque_max: j.torque_max_nm,
                min_impulse: j.min_impulse_n_s,
                moment_arm: j.moment_arm_m,
                isp: j.isp_s,
                deadband: if mode == ControlMode::WheelsJets {
                    j.backup_attitude_deadband_rad
                } else {
                    j.attitude_deadband_rad
                },
            }
        });
        let plant = Plant::new(&model, rotors);
        let layout = plant.layout;
        let mut x = vec![0.0; layout.len()];
        let i = &config.initial;
        let qn: f64 = i.attitude_wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
        for c in 0..4 {
            x[Layout::QUAT + c] = i.attitude_wxyz[c] / qn;
        }
        x[Layout::POS..Layout::POS + 3].copy_from_slice(&i.position_n_m);
        x[Layout::VEL..Layout::VEL + 3].copy_from_slice(&i.velocity_b_m_s);
        x[Layout::OMEGA..Layout::OMEGA + 3].copy_from_slice(&i.angular_velocity_b_rad_s);
        if mode.has_wheels() && !speeds0.is_empty() {
            if let Some(k) = speeds0.iter().position(|v| !v.is_finite()) {
                return Err(SimError::NonFinite {
                    what: "wheels.initial_speeds_rad_s",
                    index: k,
                });
            }
            x[layout.speeds()..layout.speeds() + m].copy_from_slice(speeds0);
        }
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
            motion: ArmMotion::Hold { q: vec![0.0; n] },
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

    /// Gains from the configuration at the present `q`, the references, the initial
    /// momentum; called before the first step whenever the arm is (re)placed.
    fn initialise(&mut self) -> Result<(), SimError> {
        let l = self.plant.layout;
        let n = l.n;
        self.cmd_q
            .copy_from_slice(&self.x[Layout::Q..Layout::Q + n]);
        self.cmd_qd.fill(0.0);
        self.cmd_qdd.fill(0.0);
        evaluate(
            &self.model,
            &mut self.ff_ws,
            JointState {
                q: &self.cmd_q,
                qd: &self.cmd_qd,
                qdd: &self.cmd_qdd,
            },
        )?;
        let s0 = *self.ff_ws.system_inertia_com_b();
        let mass = self.ff_ws.total_mass();
        if let Some(w) = &mut self.wheels {
            let (wn, z) = (
                self.config.wheels.attitude_bandwidth_rad_s,
                self.config.wheels.attitude_damping_ratio,
            );
            w.kp = s0 * (wn * wn);
            w.kd = s0 * (2.0 * z * wn);
        }
        if let Some(j) = &mut self.jets {
            let c = &self.config.jets;
            let (wn, z) = (c.attitude_bandwidth_rad_s, c.attitude_damping_ratio);
            j.kp_att = s0 * (wn * wn);
            j.kd_att = s0 * (2.0 * z * wn);
            let (wn, z) = (c.position_bandwidth_rad_s, c.position_damping_ratio);
            j.kp_pos = mass * wn * wn;
            j.kd_pos = mass * 2.0 * z * wn;
        }
        let rot = quat_of(&self.x).to_rotation_matrix();
        self.centroid_ref_n = self.position_n() + rot * self.spacecraft_com_b;
        self.evaluate_end(self.time())?;
        self.p0 = Vector3::from(self.state.linear_momentum_n);
        self.l0 = Vector3::from(self.state.angular_momentum_n);
        self.metrics = Metrics::default();
        self.record_metrics();
        Ok(())
    }

    fn check_joint_vector(&self, what: &'static str, v: &[f64]) -> Result<(), SimError> {
        let n = self.model.dof();
        if v.len() != n {
            return Err(SimError::WrongLength {
                what,
                expected: n,
                got: v.len(),
            });
        }
        match v.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(SimError::NonFinite { what, index }),
            None => Ok(()),
        }
    }

    /// The arm follows `trajectory` from now on (prescribed or tracked). Before the first step
    /// the arm is placed at the trajectory's present `q, q̇`; later, a prescribed motion must
    /// start within [`CONTINUITY_TOLERANCE`] of the present `q`.
    pub fn set_trajectory(&mut self, trajectory: Trajectory) -> Result<(), SimError> {
        let n = self.model.dof();
        if trajectory.dof() != n {
            return Err(SimError::WrongLength {
                what: "trajectory joints",
                expected: n,
                got: trajectory.dof(),
            });
        }
        let t = self.time();
        trajectory.sample(
            t,
            Side::Right,
            &mut self.cmd_q,
            &mut self.cmd_qd,
            &mut self.cmd_qdd,
        );
        self.motion = ArmMotion::Trajectory(trajectory);
        self.place_arm()
    }

    /// A joint command for the present time: the arm moves with `q + q̇ s + ½ q̈ s²` until the
    /// next command (prescribed) or tracks it (tracking). In prescribed mode the arm is set to
    /// the command's `q, q̇` (`q` must lie within 1e-3 of the present `q`, else the command is
    /// refused and nothing changes); a change of `q̇` is applied as an impulsive internal
    /// motion that conserves the system's momentum (the spacecraft and the rotors react, see
    /// `Plant::impulsive_rate_change`). Does not allocate once a command has been set.
    pub fn set_joint_command(&mut self, cmd: JointCommand<'_>) -> Result<(), SimError> {
        self.check_joint_vector("joint command q", cmd.q)?;
        self.check_joint_vector("joint command qd", cmd.qd)?;
        self.check_joint_vector("joint command qdd", cmd.qdd)?;
        if self.steps > 0 && self.arm_mode == ArmMode::Prescribed {
            self.check_continuity(cmd.q, 1e-3)?;
        }
        let t0 = self.time();
        match &mut self.motion {
            ArmMotion::Command { t0: t, q, qd, qdd } => {
                *t = t0;
                q.copy_from_slice(cmd.q);
                qd.copy_from_slice(cmd.qd);
                qdd.copy_from_slice(cmd.qdd);
            }
            other => {
                *other = ArmMotion::Command {
                    t0,
                    q: cmd.q.to_vec(),
                    qd: cmd.qd.to_vec(),
                    qdd: cmd.qdd.to_vec(),
                }
            }
        }
        self.cmd_q.copy_from_slice(cmd.q);
        self.cmd_qd.copy_from_slice(cmd.qd);
        if self.steps == 0 {
            return self.place_arm();
        }
        if self.arm_mode == ArmMode::Prescribed {
            self.snap_arm(1e-3)?;
        }
        Ok(())
    }

    /// After a new motion: before the first step place the arm on it; later check continuity.
    fn place_arm(&mut self) -> Result<(), SimError> {
        if self.steps == 0 {
            let (n, qd0) = (self.model.dof(), self.plant.layout.qd());
            self.x[Layout::Q..Layout::Q + n].copy_from_slice(&self.cmd_q);
            self.x[qd0..qd0 + n].copy_from_slice(&self.cmd_qd);
            if let ArmMotion::Hold { q } = &mut self.motion {
                q.copy_from_slice(&self.cmd_q);
            }
            return self.initialise();
        }
        if self.arm_mode == ArmMode::Prescribed {
            self.snap_arm(CONTINUITY_TOLERANCE)?;
        }
        Ok(())
    }

    /// The largest jump from the present `q` to `q`, or the error if one exceeds `tolerance`.
    fn check_continuity(&self, q: &[f64], tolerance: f64) -> Result<f64, SimError> {
        let mut largest = 0.0_f64;
        for (j, &qj) in q.iter().enumerate() {
            let jump = (qj - self.x[Layout::Q + j]).abs();
            if jump > tolerance {
                return Err(SimError::Discontinuous {
                    joint: self.model.joints()[j].name.clone(),
                    jump,
                });
            }
            largest = largest.max(jump);
        }
        Ok(largest)
    }

    /// Sets the arm to `cmd_q, cmd_qd` if within `tolerance` of the present `q`: the (small)
    /// position jump as such, the rate change as a momentum-conserving impulsive motion.
    fn snap_arm(&mut self, tolerance: f64) -> Result<(), SimError> {
        let n = self.model.dof();
        let largest = self.check_continuity(&self.cmd_q, tolerance)?;
        let mt = &mut self.metrics;
        mt.joint_tracking_error_max = mt.joint_tracking_error_max.max(largest);
        self.x[Layout::Q..Layout::Q + n].copy_from_slice(&self.cmd_q);
        self.plant
            .impulsive_rate_change(&self.model, &mut self.x, &self.cmd_qd)
    }

    /// Per-wheel motor torques from outside (N·m), used when `wheels.feedforward = "external"`
    /// (held until the next call; the attitude PD is added if configured).
    pub fn set_wheel_torque_command(&mut self, torque_nm: &[f64]) -> Result<(), SimError> {
        if self.wheels.is_none() {
            return Err(SimError::NoWheels(self.mode.name()));
        }
        let m = self.external_wheel.len();
        if torque_nm.len() != m {
            return Err(SimError::WrongLength {
                what: "wheel torque command",
                expected: m,
                got: torque_nm.len(),
            });
        }
        if let Some(index) = torque_nm.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                what: "wheel torque command",
                index,
            });
        }
        self.external_wheel.copy_from_slice(torque_nm);
        Ok(())
    }

    /// The attitude the wheels and jets hold and errors are measured from (unit quaternion
    /// w, x, y, z; body → inertial). Default: the initial attitude.
    pub fn set_attitude_reference(&mut self, wxyz: [f64; 4]) -> Result<(), SimError> {
        let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
        positive("attitude reference (norm)", q.norm())?;
        self.attitude_ref = UnitQuaternion::from_quaternion(q);
        Ok(())
    }

    /// Advances one step of `integrator.step_s`.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let t_end = (self.steps + 1) as f64 * self.dt;
        let l = self.plant.layout;
        let (n, m) = (l.n, l.m);
        let attitude = quat_of(&self.x);
        let rot = attitude.to_rotation_matrix();
        let att_err = (self.attitude_ref.inverse() * attitude).scaled_axis();
        let omega = self.omega_b();

        // Jets.
        if let Some(j) = &self.jets {
            let v_b = Vector3::new(
                self.x[Layout::VEL],
                self.x[Layout::VEL + 1],
                self.x[Layout::VEL + 2],
            );
            let c0 = self.spacecraft_com_b;
            let centroid_n = self.position_n() + rot * c0;
            let centroid_vel_n = rot * (v_b + omega.cross(&c0));
            let out = j.command(
                &att_err,
                &omega,
                &(centroid_n - self.centroid_ref_n),
                &centroid_vel_n,
                &rot,
                self.dt,
            );
            self.inputs.force_b = out.force_b;
            self.inputs.moment_b = out.torque_b + c0.cross(&out.force_b);
            self.fuel.rotational_kg += out.rotational_flow_kg_s * self.dt;
            self.fuel.translational_kg += out.translational_flow_kg_s * self.dt;
            self.metrics.jet_force_limited_steps += u64::from(out.force_limited);
            self.metrics.jet_torque_limited_steps += u64::from(out.torque_limited);
            self.last_jets = out;
        }

        // Wheels.
        if let Some(w) = &mut self.wheels {
            let mut feedforward = Vector3::zeros();
            let external: &[f64] = match self.feedforward {
                Feedforward::Kernel => {
                    self.motion.sample(
                        t + 0.5 * self.dt,
                        Side::Right,
                        &mut self.cmd_q,
                        &mut self.cmd_qd,
                        &mut self.cmd_qdd,
                    );
                    evaluate(
                        &self.model,
                        &mut self.ff_ws,
                        JointState {
                            q: &self.cmd_q,
                            qd: &self.cmd_qd,
                            qdd: &self.cmd_qdd,
                        },
                    )?;
                    feedforward = *self.ff_ws.wheel_torque_b();
                    // The jets' force through the spacecraft centroid has a moment about the
                    // system centre of mass that the wheels must absorb too.
                    let arm = self.spacecraft_com_b - self.ff_ws.system_com_b();
                    feedforward += arm.cross(&self.inputs.force_b);
                    &[]
                }
                Feedforward::External => &self.external_wheel,
                Feedforward::Off => &[],
            };
            let speeds = &self.x[l.speeds()..l.speeds() + m];
            w.command(t, self.dt, &feedforward, external, &att_err, &omega, speeds);
            self.inputs.wheel_torque.copy_from_slice(w.applied());
        }

        // Computed torque: the efforts that give q̈* now, with this step's wheel and jet inputs.
        let prescribed = self.arm_mode == ArmMode::Prescribed;
        if !prescribed {
            self.motion.sample(
                t,
                Side::Right,
                &mut self.cmd_q,
                &mut self.cmd_qd,
                &mut self.cmd_qdd,
            );
            self.tracking.desired_acceleration(
                (&self.cmd_q, &self.cmd_qd, &self.cmd_qdd),
                &self.x[Layout::Q..Layout::Q + n],
                &self.x[l.qd()..l.qd() + n],
                &mut self.qdd_star,
            );
            self.plant.derivative(
                &self.model,
                t,
                Side::Right,
                &self.x,
                &self.inputs,
                ArmDrive::Acceleration(&self.qdd_star),
                true,
                &mut self.k[0],
            )?;
            self.inputs.joint_effort.copy_from_slice(&self.plant.effort);
            let clipped = self.tracking.clip(&mut self.inputs.joint_effort);
            self.metrics.effort_clipped_steps += u64::from(clipped > 0);
        }

        // RK4.
        let h = self.dt / f64::from(self.substeps);
        for s in 0..self.substeps {
            let t0 = t + f64::from(s) * h;
            let t1 = if s + 1 == self.substeps {
                t_end
            } else {
                t + f64::from(s + 1) * h
            };
            self.rk4(t0, t1 - t0, prescribed)?;
            normalise_quaternion(&mut self.x);
            if prescribed {
                let (q, rest) = self.x[Layout::Q..].split_at_mut(n);
                self.motion
                    .sample(t1, Side::Left, q, &mut rest[..n], &mut self.cmd_qdd);
            }
        }
        self.steps += 1;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged { time_s: t_end });
        }
        self.evaluate_end(t_end)?;
        self.record_metrics();
        Ok(())
    }

    fn drive(motion: &ArmMotion, prescribed: bool) -> ArmDrive<'_> {
        if prescribed {
            ArmDrive::Prescribed(motion)
        } else {
            ArmDrive::Effort
        }
    }

    /// One classical RK4 step of length `h` from `t0` with the held inputs.
    fn rk4(&mut self, t0: f64, h: f64, prescribed: bool) -> Result<(), SimError> {
        let drive = Self::drive(&self.motion, prescribed);
        let [k1, k2, k3, k4] = &mut self.k;
        let (x, stage, model, inputs) = (&mut self.x, &mut self.stage, &self.model, &self.inputs);
        self.plant
            .derivative(model, t0, Side::Right, x, inputs, drive, true, k1)?;
        for i in 0..x.len() {
            stage[i] = x[i] + 0.5 * h * k1[i];
        }
        self.plant.derivative(
            model,
            t0 + 0.5 * h,
            Side::Right,
            stage,
            inputs,
            drive,
            false,
            k2,
        )?;
        for i in 0..x.len() {
            stage[i] = x[i] + 0.5 * h * k2[i];
        }
        self.plant.derivative(
            model,
            t0 + 0.5 * h,
            Side::Right,
            stage,
            inputs,
            drive,
            false,
            k3,
        )?;
        for i in 0..x.len() {
            stage[i] = x[i] + h * k3[i];
        }
        self.plant
            .derivative(model, t0 + h, Side::Left, stage, inputs, drive, false, k4)?;
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        Ok(())
    }

    /// Evaluates the dynamics at the stepping state (end of a step) and publishes the state.
    fn evaluate_end(&mut self, t: f64) -> Result<(), SimError> {
        let prescribed = self.arm_mode == ArmMode::Prescribed;
        let drive = Self::drive(&self.motion, prescribed);
        self.plant.derivative(
            &self.model,
            t,
            Side::Left,
            &self.x,
            &self.inputs,
            drive,
            true,
            &mut self.k[0],
        )?;
        self.publish(t);
        Ok(())
    }

    fn publish(&mut self, t: f64) {
        let l = self.plant.layout;
        let (n, m) = (l.n, l.m);
        let x = &self.x;
        let s = &mut self.state;
        s.time_s = t;
        s.attitude_wxyz
            .copy_from_slice(&x[Layout::QUAT..Layout::QUAT + 4]);
        s.position_n_m
            .copy_from_slice(&x[Layout::POS..Layout::POS + 3]);
        s.velocity_b_m_s
            .copy_from_slice(&x[Layout::VEL..Layout::VEL + 3]);
        s.angular_velocity_b_rad_s
            .copy_from_slice(&x[Layout::OMEGA..Layout::OMEGA + 3]);
        s.q.copy_from_slice(&x[Layout::Q..Layout::Q + n]);
        s.qd.copy_from_slice(&x[l.qd()..l.qd() + n]);
        s.qdd.copy_from_slice(&self.plant.qdd);
        s.joint_effort.copy_from_slice(&self.plant.effort);
        let speeds = &x[l.speeds()..l.speeds() + m];
        s.wheel_speed_rad_s.copy_from_slice(speeds);
        for k in 0..m {
            s.wheel_momentum_n_m_s[k] = self.plant.rotors.inertia[k] * speeds[k];
        }
        s.fuel = self.fuel;
        s.work.joints_j = x[l.work_joints()];
        s.work.wheel_motors_j = x[l.work_motors()];
        s.work.external_j = x[l.work_external()];
        s.rotational_disturbance_rad = x[l.rot_dist()];
        let (p_b, h_b, energy) = self.plant.momentum_and_energy(speeds);
        s.kinetic_energy_j = energy;
        let rot = quat_of(x).to_rotation_matrix();
        let p = rot * p_b;
        let h = rot * h_b + self.position_n().cross(&p);
        self.state.linear_momentum_n = [p.x, p.y, p.z];
        self.state.angular_momentum_n = [h.x, h.y, h.z];
    }

    fn record_metrics(&mut self) {
        let l = self.plant.layout;
        let n = l.n;
        let t = self.time();
        let err = self.attitude_error_rad();
        let mt = &mut self.metrics;
        mt.max_attitude_error_rad = mt.max_attitude_error_rad.max(err);
        // A prescribed motion sets q exactly after every RK4 step (its only error is a snap
        // to a new joint command, recorded there); a tracked one is measured here.
        if self.arm_mode == ArmMode::Tracking {
            self.motion.sample(
                t,
                Side::Left,
                &mut self.cmd_q,
                &mut self.cmd_qd,
                &mut self.cmd_qdd,
            );
            for j in 0..n {
                let e = (self.x[Layout::Q + j] - self.cmd_q[j]).abs();
                mt.joint_tracking_error_max = mt.joint_tracking_error_max.max(e);
            }
        }
        let s = &self.state;
        let p = Vector3::from(s.linear_momentum_n);
        let h = Vector3::from(s.angular_momentum_n);
        let imp_lin = Vector3::from_column_slice(&self.x[l.impulse_lin()..l.impulse_lin() + 3]);
        let imp_ang = Vector3::from_column_slice(&self.x[l.impulse_ang()..l.impulse_ang() + 3]);
        let speeds = &self.x[l.speeds()..l.speeds() + l.m];
        let (lin_scale, ang_scale) = self.plant.momentum_scales(speeds);
        let r = Vector3::from(s.position_n_m).norm();
        mt.linear_residual_max = mt.linear_residual_max.max((p - self.p0 - imp_lin).norm());
        mt.angular_residual_max = mt.angular_residual_max.max((h - self.l0 - imp_ang).norm());
        mt.linear_scale_max = mt.linear_scale_max.max(lin_scale + imp_lin.norm());
        mt.angular_scale_max = mt
            .angular_scale_max
            .max(ang_scale + r * lin_scale + imp_ang.norm());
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
            .map(|w| w.cluster.wheels().iter().map(|s| s.name.as_str()).collect())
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
