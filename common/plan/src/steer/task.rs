//! The task map of the planner: the inertial end-effector position and its Jacobian.

use edm_model::Model;
use nalgebra::{DMatrix, DVector, Vector3};

use crate::ee::{EeKinematics, EeTask};
use crate::error::PlanError;
use crate::locus::TaskMap;

/// Inertial end-effector position (first `dims` axes) and its Jacobian by central
/// differences (dims × n).
pub(super) struct Task<'m> {
    pub(super) kin: EeKinematics<'m>,
    pub(super) dims: usize,
}

impl TaskMap for Task<'_> {
    fn dims(&self) -> usize {
        self.dims
    }
    fn position(&mut self, q: &[f64]) -> Result<DVector<f64>, PlanError> {
        Task::position(self, q)
    }
    fn jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError> {
        Task::jacobian(self, q)
    }
}

impl Task<'_> {
    pub(super) fn position(&mut self, q: &[f64]) -> Result<DVector<f64>, PlanError> {
        let x = self.kin.position_n(q)?;
        Ok(DVector::from_iterator(
            self.dims,
            (0..self.dims).map(|i| x[i]),
        ))
    }
    pub(super) fn jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError> {
        let n = q.len();
        let eps = 1e-6;
        let mut j = DMatrix::zeros(self.dims, n);
        let mut p = q.to_vec();
        for c in 0..n {
            p[c] = q[c] + eps;
            let a = self.position(&p)?;
            p[c] = q[c] - eps;
            let b = self.position(&p)?;
            p[c] = q[c];
            j.set_column(c, &((a - b) / (2.0 * eps)));
        }
        Ok(j)
    }
}

/// The inertial position (m, spacecraft at the task's start pose) of the first joint on the
/// chain from the spacecraft to the task's frame: the arm's shoulder.
pub(super) fn shoulder_n(model: &Model, task: &EeTask) -> Vector3<f64> {
    let mut body = model.frames().get(task.frame).map_or(0, |f| f.body);
    while body > 0 && model.joints()[body - 1].parent != 0 {
        body = model.joints()[body - 1].parent;
    }
    let p_b = if body > 0 {
        model.joints()[body - 1].origin.translation.vector
    } else {
        Vector3::zeros()
    };
    task.pose.to_inertial(&p_b)
}
