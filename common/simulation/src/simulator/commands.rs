//! The simulator's inputs: a trajectory, joint commands (placing or snapping the arm), wheel
//! torques from outside, the attitude reference.

use nalgebra::{Quaternion, UnitQuaternion};

use super::setup::positive;
use super::{CONTINUITY_TOLERANCE, Simulator};
use crate::config::ArmMode;
use crate::error::SimError;
use crate::motion::{JointCommand, MotionSource};
use crate::plant::Layout;
use crate::trajectory::Trajectory;
use edm_numeric::Side;

impl Simulator {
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
        self.motion.set(MotionSource::Trajectory(trajectory));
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
        match self.motion.source_mut() {
            MotionSource::Command { t0: t, q, qd, qdd } => {
                *t = t0;
                q.copy_from_slice(cmd.q);
                qd.copy_from_slice(cmd.qd);
                qdd.copy_from_slice(cmd.qdd);
            }
            other => {
                *other = MotionSource::Command {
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
            if let MotionSource::Hold { q } = self.motion.source_mut() {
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
}
