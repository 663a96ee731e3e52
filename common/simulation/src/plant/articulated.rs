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
//!   evaluation and the next step's first stage: two of five per step are computed).

use edm_dynamics::articulated::{accelerations, articulate, hybrid_prepare, hybrid_solve};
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
        let same = |c: &[f64], v: &[f64]| c.iter().zip(v).all(|(a, b)| a.to_bits() == b.to_bits());
        let ws = if prescribed {
            if !(self.hybrid_valid && same(&self.hybrid_of, &self.q)) {
                self.hybrid_valid = false;
                hybrid_prepare(
                    model,
                    &mut self.hybrid_ws,
                    &self.q,
                    &self.rotors.spin_inertia_b,
                )?;
                self.hybrid_of.copy_from_slice(&self.q);
                self.hybrid_valid = true;
            }
            let ws = &mut self.hybrid_ws;
            hybrid_solve(model, ws, &self.nu, &self.qdd, &wrench_b)?;
            self.effort.copy_from_slice(ws.fd_effort());
            ws
        } else {
            if !(self.aba_valid && same(&self.aba_of.0, &self.q) && same(&self.aba_of.1, &self.nu))
            {
                self.aba_valid = false;
                articulate(
                    model,
                    &mut self.ws,
                    &self.q,
                    &self.nu,
                    &self.rotors.spin_inertia_b,
                )?;
                self.aba_of.0.copy_from_slice(&self.q);
                self.aba_of.1.copy_from_slice(&self.nu);
                self.aba_valid = true;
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
