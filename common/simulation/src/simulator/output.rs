//! What a step leaves behind: the published [`crate::SimState`] and the running metrics.

use nalgebra::Vector3;

use super::{Simulator, quat_of};
use crate::config::ArmMode;
use crate::plant::Layout;
use edm_numeric::Side;

impl Simulator {
    pub(super) fn publish(&mut self, t: f64) {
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

    pub(super) fn record_metrics(&mut self) {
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
}
