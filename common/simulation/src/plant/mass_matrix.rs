//! The reference solve of the plant's equations: build `H` (composite-rigid-body) and the
//! bias (Newton–Euler), then factor — a 6×6 Cholesky for a prescribed arm, the whole
//! `(6+n)` system for given efforts. `O(n³)`; kept to cross-check [`super::articulated`]
//! (`integrator.dynamics = "mass_matrix"`).

use edm_dynamics::{crba::mass_matrix, rnea::bias_forces};
use edm_model::Model;
use nalgebra::{Cholesky, DMatrix, Matrix6, Vector3, Vector6};

use super::{HeldInputs, Plant};
use crate::error::SimError;

impl Plant {
    /// `H(q)` and the bias `C(q, ν) ν` into the workspace, skipping what is already there
    /// for exactly these `q` (and `ν`): a prescribed step's two mid-point stages share `q`, its
    /// last stage and the end evaluation share `q`, and the end evaluation and the next step's
    /// first stage share `(q, ν)`.
    pub(super) fn update_kernel(&mut self, model: &Model) -> Result<(), SimError> {
        if !self.h_kept.holds(&[&self.q]) {
            self.h_kept.clear();
            mass_matrix(model, &mut self.ws, &self.q)?;
            self.h_kept.set(&[&self.q]);
        }
        if !self.bias_kept.holds(&[&self.q, &self.nu]) {
            self.bias_kept.clear();
            bias_forces(model, &mut self.ws, &self.q, &self.nu)?;
            self.bias_kept.set(&[&self.q, &self.nu]);
        }
        Ok(())
    }

    /// `[v̇_b; ω̇_b]`, and `q̈` (given efforts) or the efforts (prescribed) into the plant,
    /// from `H` and the bias; `gyro` = `ω × h_r + G u` (N·m, body axes).
    pub(super) fn solve_mass_matrix(
        &mut self,
        model: &Model,
        inputs: &HeldInputs,
        prescribed: bool,
        gyro: &Vector3<f64>,
    ) -> Result<Vector6<f64>, SimError> {
        let n = self.layout.n;
        self.update_kernel(model)?;
        let h = self.ws.mass_matrix();
        let c = self.ws.bias();
        let mut base = Vector6::zeros();
        for i in 0..3 {
            base[i] = inputs.force_b[i] - c[i];
            base[3 + i] = inputs.moment_b[i] - c[3 + i] - gyro[i];
        }
        let accel_b: Vector6<f64> = if prescribed {
            let mut a = Matrix6::zeros();
            for r in 0..6 {
                for col in 0..6 {
                    a[(r, col)] = h[(r, col)];
                }
                for j in 0..n {
                    base[r] -= h[(r, 6 + j)] * self.qdd[j];
                }
            }
            for r in 0..3 {
                for col in 0..3 {
                    a[(3 + r, 3 + col)] -= self.rotors.spin_inertia_b[(r, col)];
                }
            }
            let chol = a.cholesky().ok_or(SimError::SingularDynamics)?;
            let acc = chol.solve(&base);
            for j in 0..n {
                let mut tau = c[6 + j];
                for i in 0..6 {
                    tau += h[(6 + j, i)] * acc[i];
                }
                for k in 0..n {
                    tau += h[(6 + j, 6 + k)] * self.qdd[k];
                }
                self.effort[j] = tau;
            }
            acc
        } else {
            self.full.copy_from(h);
            for r in 0..3 {
                for col in 0..3 {
                    self.full[(3 + r, 3 + col)] -= self.rotors.spin_inertia_b[(r, col)];
                }
            }
            for i in 0..6 {
                self.full_rhs[i] = base[i];
            }
            for j in 0..n {
                self.full_rhs[6 + j] = inputs.joint_effort[j] - c[6 + j];
                self.effort[j] = inputs.joint_effort[j];
            }
            // Factor in place: the matrix storage moves into the factor and back, no allocation.
            let matrix = std::mem::replace(&mut self.full, DMatrix::zeros(0, 0));
            let chol = Cholesky::new(matrix).ok_or(SimError::SingularDynamics)?;
            chol.solve_mut(&mut self.full_rhs);
            self.full = chol.unpack();
            for j in 0..n {
                self.qdd[j] = self.full_rhs[6 + j];
            }
            Vector6::from_fn(|i, _| self.full_rhs[i])
        };
        Ok(accel_b)
    }

    /// `H_base ν` and `½ νᵀ H ν` from `H` (the state last evaluated).
    pub(super) fn momentum_and_energy_mass_matrix(&self) -> (Vector6<f64>, f64) {
        let h = self.ws.mass_matrix();
        let dim = self.nu.len();
        let mut p = Vector6::zeros();
        let mut energy = 0.0;
        for r in 0..dim {
            let mut hv = 0.0;
            for col in 0..dim {
                hv += h[(r, col)] * self.nu[col];
            }
            if r < 6 {
                p[r] = hv;
            }
            energy += 0.5 * self.nu[r] * hv;
        }
        (p, energy)
    }

    /// `A ν_b` and `B q̇` from `H` (the state last evaluated).
    pub(super) fn momentum_parts_mass_matrix(&self) -> (Vector6<f64>, Vector6<f64>) {
        let h = self.ws.mass_matrix();
        let n = self.layout.n;
        let mut base = Vector6::<f64>::zeros();
        let mut arm = Vector6::<f64>::zeros();
        for r in 0..6 {
            for col in 0..6 {
                base[r] += h[(r, col)] * self.nu[col];
            }
            for j in 0..n {
                arm[r] += h[(r, 6 + j)] * self.nu[6 + j];
            }
        }
        (base, arm)
    }
}
