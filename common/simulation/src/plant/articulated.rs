//! The plant's equations solved in O(n) (`edm_dynamics::articulated`): the rotors enter as
//! the kernel's base load — the wrench `[f_b; n_b − ω × h_r − G u]` and the removed spin
//! inertia `G J Gᵀ` — so the equations are exactly those of [`super::mass_matrix`] (step 5 of
//! the derivation in [`super`]), without building `H`.
//!
//! - Given efforts: the articulated-body algorithm. Its `(q, ν)` part is kept and reused when
//!   the next evaluation has bit-identical `(q, ν)` (the end-of-step evaluation and the next
//!   step's first RK4 stage, whose held inputs differ), so that stage costs only the solve.
//! - Prescribed arm (or computed torque's imposed `q̈*`): the hybrid inverse dynamics, on a
//!   second workspace so the articulated inertias stay cached; its `q` part (forward
//!   kinematics, composite inertias, the 6×6 factor) is reused while `q` is bit-identical
//!   (a prescribed step's two mid-point stages, its last stage and the end evaluation, the end
//!   evaluation and the next step's first stage: two of five per step are computed). Its
//!   `(ν, q̈)` part (velocities, accelerations and forces with the spacecraft held) is reused
//!   while `(q, ν, q̈)` are bit-identical (the end evaluation and the next step's first
//!   stage, away from a waypoint), so that stage costs only the load's 6×6 solve.

use edm_dynamics::articulated::{
    accelerations, articulate, hybrid_load, hybrid_motion, hybrid_prepare,
};
use edm_dynamics::spatial::Wrench;
use edm_model::Model;
use nalgebra::{Vector3, Vector6};

use super::{HeldInputs, Plant};
use crate::error::SimError;

/// Momentum and energy of the last articulated evaluation (locked rotors, about the
/// spacecraft origin, body axes).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LastEvaluation {
    /// `H_base ν` (N·s, N·m·s)
    pub momentum: Vector6<f64>,
    /// `A ν_b` (N·s, N·m·s)
    pub base_momentum: Vector6<f64>,
    /// `½ νᵀ H ν` (J)
    pub energy: f64,
}

fn six(w: &Wrench) -> Vector6<f64> {
    Vector6::new(w.f.x, w.f.y, w.f.z, w.n.x, w.n.y, w.n.z)
}

impl Plant {
    /// `[v̇_b; ω̇_b]`, and `q̈` (given efforts) or the efforts (prescribed) into the plant;
    /// `gyro` = `ω × h_r + G u` (N·m, body axes).
    pub(super) fn solve_articulated(
        &mut self,
        model: &Model,
        inputs: &HeldInputs,
        prescribed: bool,
        gyro: &Vector3<f64>,
    ) -> Result<Vector6<f64>, SimError> {
        let n = self.layout.n;
        let wrench_b = Wrench {
            f: inputs.force_b,
            n: inputs.moment_b - gyro,
        };
        let ws = if prescribed {
            if !self.hybrid_kept.holds(&[&self.q]) {
                self.hybrid_kept.clear();
                // Preparing drops the workspace's motion too.
                self.motion_kept.clear();
                hybrid_prepare(
                    model,
                    &mut self.hybrid_ws,
                    &self.q,
                    &self.rotors.spin_inertia_b,
                )?;
                self.hybrid_kept.set(&[&self.q]);
            }
            let ws = &mut self.hybrid_ws;
            if !self.motion_kept.holds(&[&self.nu, &self.qdd]) {
                self.motion_kept.clear();
                hybrid_motion(model, ws, &self.nu, &self.qdd)?;
                self.motion_kept.set(&[&self.nu, &self.qdd]);
            }
            hybrid_load(model, ws, &wrench_b)?;
            self.effort.copy_from_slice(ws.fd_effort());
            ws
        } else {
            if !self.aba_kept.holds(&[&self.q, &self.nu]) {
                self.aba_kept.clear();
                articulate(
                    model,
                    &mut self.ws,
                    &self.q,
                    &self.nu,
                    &self.rotors.spin_inertia_b,
                )?;
                self.aba_kept.set(&[&self.q, &self.nu]);
            }
            accelerations(model, &mut self.ws, &inputs.joint_effort, &wrench_b)?;
            self.effort.copy_from_slice(&inputs.joint_effort);
            self.qdd.copy_from_slice(&self.ws.fd_nu_dot()[6..6 + n]);
            &self.ws
        };
        self.last = LastEvaluation {
            momentum: six(&ws.fd_momentum()),
            base_momentum: six(&ws.fd_base_momentum()),
            energy: ws.fd_kinetic_energy(),
        };
        Ok(Vector6::from_column_slice(&ws.fd_nu_dot()[..6]))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::super::{ArmDrive, HeldInputs, Layout, Plant, Rotors};
    use crate::config::Dynamics;
    use crate::motion::{ArmMotion, MotionSource};
    use edm_numeric::Side;
    use nalgebra::Vector3;

    /// A prescribed arm's state: attitude, a spacecraft twist, joints and rotor speeds.
    fn setup() -> (edm_model::Model, Rotors, Vec<f64>, ArmMotion) {
        let model = edm_model::builtin::resolve("arm7_large_spacecraft")
            .unwrap()
            .model;
        let n = model.dof();
        let rotors = Rotors::new(
            vec![Vector3::x(), Vector3::y(), Vector3::z()],
            vec![0.05, 0.06, 0.07],
        );
        let layout = Layout { n, m: 3 };
        let mut x = vec![0.0; layout.len()];
        x[Layout::QUAT] = 1.0;
        let q: Vec<f64> = (0..n).map(|j| 0.3 * (j as f64 + 1.0).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|j| 0.2 * (j as f64 * 0.7).cos()).collect();
        let qdd: Vec<f64> = (0..n).map(|j| -0.4 + 0.1 * j as f64).collect();
        for (k, v) in [0.01, -0.02, 0.005, 0.002, -0.001, 0.003]
            .iter()
            .enumerate()
        {
            x[Layout::VEL + k] = *v;
        }
        x[Layout::Q..Layout::Q + n].copy_from_slice(&q);
        x[layout.qd()..layout.qd() + n].copy_from_slice(&qd);
        x[layout.speeds()..layout.speeds() + 3].copy_from_slice(&[10.0, -5.0, 2.0]);
        let motion = ArmMotion::new(
            MotionSource::Command {
                t0: 0.0,
                q,
                qd,
                qdd,
            },
            n,
        );
        (model, rotors, x, motion)
    }

    fn inputs(n: usize, s: f64) -> HeldInputs {
        let mut i = HeldInputs::zero(n, 3);
        i.wheel_torque.copy_from_slice(&[0.1 * s, -0.2 * s, 0.05]);
        i.force_b = Vector3::new(1.0, s, -0.5);
        i.moment_b = Vector3::new(-0.3 * s, 0.2, 0.1);
        i
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The kept held-spacecraft forces (the end-of-step evaluation, then the next step's first
    /// stage with new inputs) give exactly what a plant evaluating afresh gives, and are not
    /// reused once the state moves.
    #[test]
    fn a_reused_prescribed_motion_gives_the_fresh_evaluation_bit_for_bit() {
        let (model, rotors, mut x, motion) = setup();
        let n = model.dof();
        let mut kept = Plant::new(&model, rotors.clone(), Dynamics::Articulated);
        let mut xdot = vec![0.0; x.len()];
        let mut fresh_xdot = vec![0.0; x.len()];
        let drive = ArmDrive::Prescribed(&motion);
        for (state_change, s) in [(0.0, 1.0), (0.0, 2.0), (1e-3, 2.0), (1e-3, -1.0)] {
            x[Layout::OMEGA] += state_change;
            let held = inputs(n, s);
            kept.derivative(&model, 0.0, Side::Left, &x, &held, drive, true, &mut xdot)
                .unwrap();
            let mut fresh = Plant::new(&model, rotors.clone(), Dynamics::Articulated);
            fresh
                .derivative(
                    &model,
                    0.0,
                    Side::Left,
                    &x,
                    &held,
                    drive,
                    true,
                    &mut fresh_xdot,
                )
                .unwrap();
            assert_eq!(
                bits(&xdot),
                bits(&fresh_xdot),
                "inputs {s}, moved {state_change}"
            );
            assert_eq!(bits(&kept.effort), bits(&fresh.effort));
        }
        // The inputs do change the answer (the reuse is not of the whole evaluation).
        let mut other = vec![0.0; x.len()];
        kept.derivative(
            &model,
            0.0,
            Side::Left,
            &x,
            &inputs(n, 5.0),
            drive,
            true,
            &mut other,
        )
        .unwrap();
        assert_ne!(bits(&other), bits(&xdot));
    }
}
