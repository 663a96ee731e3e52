//! One step: the controllers at the step's start (jets, wheels, computed torque), held
//! over `substeps` RK4 steps, then the evaluation at the step's end.

use edm_dynamics::JointState;
use edm_dynamics::wheel::wheel_torque;
use nalgebra::{Rotation3, Vector3};

use super::{Simulator, normalise_quaternion, quat_of};
use crate::config::{ArmMode, Feedforward};
use crate::error::SimError;
use crate::motion::ArmMotion;
use crate::plant::{ArmDrive, Layout};
use edm_numeric::Side;

impl Simulator {
    /// Advances one step of `integrator.step_s`.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let t_end = (self.steps + 1) as f64 * self.dt;
        let attitude = quat_of(&self.x);
        let att_err = (self.attitude_ref.inverse() * attitude).scaled_axis();
        let omega = self.omega_b();
        self.command_jets(&attitude.to_rotation_matrix(), &att_err, &omega);
        self.command_wheels(t, &att_err, &omega)?;
        // Computed torque: the efforts that give q̈* now, with this step's wheel and jet inputs.
        let prescribed = self.arm_mode == ArmMode::Prescribed;
        if !prescribed {
            self.command_tracking(t)?;
        }
        self.integrate(t, t_end, prescribed)?;
        self.steps += 1;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged { time_s: t_end });
        }
        self.evaluate_end(t_end)?;
        self.record_metrics();
        Ok(())
    }

    /// The jets' force and torque for the step (attitude error `att_err` in rad and `omega`
    /// in rad/s, body axes; `rot` body → inertial), and the fuel they burn over it.
    fn command_jets(&mut self, rot: &Rotation3<f64>, att_err: &Vector3<f64>, omega: &Vector3<f64>) {
        let Some(j) = &self.jets else {
            return;
        };
        let v_b = Vector3::new(
            self.x[Layout::VEL],
            self.x[Layout::VEL + 1],
            self.x[Layout::VEL + 2],
        );
        let c0 = self.spacecraft_com_b;
        let centroid_n = self.position_n() + rot * c0;
        let centroid_vel_n = rot * (v_b + omega.cross(&c0));
        let out = j.command(
            att_err,
            omega,
            &(centroid_n - self.centroid_ref_n),
            &centroid_vel_n,
            rot,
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

    /// The wheels' motor torques for the step `[t, t + Δt]`: the feedforward (the kernel's at
    /// the step's middle, from outside, or none) through the wheel controller.
    fn command_wheels(
        &mut self,
        t: f64,
        att_err: &Vector3<f64>,
        omega: &Vector3<f64>,
    ) -> Result<(), SimError> {
        let l = self.plant.layout;
        let Some(w) = &mut self.wheels else {
            return Ok(());
        };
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
                wheel_torque(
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
        let speeds = &self.x[l.speeds()..l.speeds() + l.m];
        w.command(t, self.dt, &feedforward, external, att_err, omega, speeds);
        self.inputs.wheel_torque.copy_from_slice(w.applied());
        Ok(())
    }

    /// A tracked arm's joint efforts for the step: computed torque towards the motion at `t`,
    /// clipped at the effort limits.
    fn command_tracking(&mut self, t: f64) -> Result<(), SimError> {
        let l = self.plant.layout;
        let n = l.n;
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
        Ok(())
    }

    /// `substeps` RK4 steps from `t` to `t_end` with the held inputs; a prescribed arm is
    /// reset to its exact motion after each.
    fn integrate(&mut self, t: f64, t_end: f64, prescribed: bool) -> Result<(), SimError> {
        let n = self.plant.layout.n;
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
        stage_state(stage, x, 0.5 * h, k1);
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
        stage_state(stage, x, 0.5 * h, k2);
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
        stage_state(stage, x, h, k3);
        self.plant
            .derivative(model, t0 + h, Side::Left, stage, inputs, drive, false, k4)?;
        for (((xi, a), (b, c)), d) in x
            .iter_mut()
            .zip(k1.iter())
            .zip(k2.iter().zip(k3.iter()))
            .zip(k4.iter())
        {
            *xi += h / 6.0 * (a + 2.0 * (b + c) + d);
        }
        Ok(())
    }

    /// Evaluates the dynamics at the stepping state (end of a step) and publishes the state.
    pub(super) fn evaluate_end(&mut self, t: f64) -> Result<(), SimError> {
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
}

/// `stage = x + c k`, element by element (zipped, so that it vectorises: the state has ≈ 30
/// entries and this runs three times per RK4 step).
fn stage_state(stage: &mut [f64], x: &[f64], c: f64, k: &[f64]) {
    for ((s, xi), ki) in stage.iter_mut().zip(x).zip(k) {
        *s = xi + c * ki;
    }
}
