//! End-effector kinematics in inertial space, for a spacecraft held in place or free floating.

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::{frame_jacobian_fixed_base, frame_placement_b, generalized_jacobian};
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::{FrameIndex, Model};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

use crate::error::PlanError;
use crate::pose::SpacecraftPose;

/// What the spacecraft does while the arm moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseMode {
    /// Held in place by its control system (jets): the spacecraft-held Jacobian applies.
    Held,
    /// Free floating at zero momentum: the system centre of mass stays fixed in inertial
    /// space and the generalized Jacobian applies (the attitude is untouched in `Ker(Z2)`).
    FreeFloating,
}

/// An end-effector position task: frame, spacecraft pose at the start, how many inertial
/// axes are controlled (2: x, y for planar arms; 3: x, y, z) and the base mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EeTask {
    pub frame: FrameIndex,
    pub pose: SpacecraftPose,
    pub dims: usize,
    pub mode: BaseMode,
}

/// Inertial end-effector positions of a task, given the configuration at the start (which
/// fixes the centre of mass for the free-floating mode).
#[derive(Debug, Clone)]
pub struct EeKinematics<'m> {
    model: &'m Model,
    pub task: EeTask,
    ws: Workspace,
    /// The system centre of mass in inertial space (free-floating mode), m.
    com_n: Vector3<f64>,
    jac: DMatrix<f64>,
    zeros: Vec<f64>,
}

impl<'m> EeKinematics<'m> {
    pub fn new(model: &'m Model, task: EeTask, q_start: &[f64]) -> Result<Self, PlanError> {
        if model.frames().get(task.frame).is_none() {
            return Err(PlanError::UnknownFrame(task.frame));
        }
        if !(2..=3).contains(&task.dims) {
            return Err(PlanError::WrongLength {
                what: "end-effector goal",
                expected: 3,
                got: task.dims,
            });
        }
        let mut ws = Workspace::new(model);
        disturbance_matrix(model, &mut ws, q_start)?;
        let com_n = task.pose.to_inertial(ws.system_com_b());
        Ok(EeKinematics {
            model,
            task,
            ws,
            com_n,
            jac: DMatrix::zeros(6, model.dof()),
            zeros: vec![0.0; model.dof()],
        })
    }

    /// The spacecraft pose with the arm at `q` (held: the start pose; free floating: translated
    /// so that the centre of mass stays put, attitude unchanged).
    pub fn spacecraft_pose(&mut self, q: &[f64]) -> Result<SpacecraftPose, PlanError> {
        match self.task.mode {
            BaseMode::Held => Ok(self.task.pose),
            BaseMode::FreeFloating => {
                disturbance_matrix(self.model, &mut self.ws, q)?;
                let c = self.task.pose.attitude * self.ws.system_com_b();
                Ok(SpacecraftPose {
                    position_n: self.com_n - c,
                    attitude: self.task.pose.attitude,
                })
            }
        }
    }

    /// The end effector's inertial position (m) at `q`.
    pub fn position_n(&mut self, q: &[f64]) -> Result<Vector3<f64>, PlanError> {
        let pose = self.spacecraft_pose(q)?;
        disturbance_matrix(self.model, &mut self.ws, q)?;
        let p = frame_placement_b(self.model, &self.ws, self.task.frame)?.pos;
        Ok(pose.to_inertial(&p))
    }

    /// At `q`: the task Jacobian (dims×n, inertial axes) and an orthonormal basis of
    /// `Ker(Z2)` (n×k). Runs the full kernel evaluation.
    pub fn task_and_null(&mut self, q: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), PlanError> {
        evaluate(
            self.model,
            &mut self.ws,
            JointState {
                q,
                qd: &self.zeros,
                qdd: &self.zeros,
            },
        )?;
        match self.task.mode {
            BaseMode::Held => {
                frame_jacobian_fixed_base(self.model, &self.ws, self.task.frame, &mut self.jac)?
            }
            BaseMode::FreeFloating => {
                generalized_jacobian(self.model, &self.ws, self.task.frame, &mut self.jac)?
            }
        }
        let r = self.task.pose.attitude.to_rotation_matrix();
        let n = self.model.dof();
        let lin = r.matrix() * self.jac.fixed_rows::<3>(0);
        let task = lin.rows(0, self.task.dims).into_owned();
        let _ = n;
        Ok((task, self.ws.null_basis().into_owned()))
    }

    /// The task Jacobian alone (no null space), spacecraft held — for inverse kinematics.
    pub fn task_jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>, PlanError> {
        Ok(self.task_and_null(q)?.0)
    }
}

/// Minimum-norm solution `x` of `M x = b` by SVD, with the smallest singular value of `M`.
pub(crate) fn min_norm_solve(m: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, f64) {
    let svd = m.clone().svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let smin = svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let x = svd
        .solve(b, 1e-12 * smax.max(1e-300))
        .unwrap_or_else(|_| DVector::zeros(m.ncols()));
    (x, smin)
}

/// Position inverse kinematics with the spacecraft held at `pose` (damped Newton, least-norm
/// steps from `q0`): a configuration whose end effector is at `target_n` (first `dims` axes)
/// to 1e-12 m.
pub fn solve_position_ik(
    model: &Model,
    frame: FrameIndex,
    pose: SpacecraftPose,
    dims: usize,
    target_n: &Vector3<f64>,
    q0: &[f64],
) -> Result<Vec<f64>, PlanError> {
    let task = EeTask {
        frame,
        pose,
        dims,
        mode: BaseMode::Held,
    };
    let mut kin = EeKinematics::new(model, task, q0)?;
    let mut q = q0.to_vec();
    let mut err_norm = f64::INFINITY;
    for _ in 0..200 {
        let x = kin.position_n(&q)?;
        let e = DVector::from_iterator(dims, (0..dims).map(|i| target_n[i] - x[i]));
        err_norm = e.norm();
        if err_norm < 1e-12 {
            return Ok(q);
        }
        let j = kin.task_jacobian(&q)?;
        // Damped least squares: (JᵀJ + λ²I) Δq = Jᵀ e, with λ shrinking near the goal.
        let lambda = (1e-2 * err_norm).min(1e-1);
        let jt = j.transpose();
        let a = &jt * &j + DMatrix::identity(q.len(), q.len()) * (lambda * lambda);
        let rhs = &jt * e;
        let dq = a
            .cholesky()
            .map(|c| c.solve(&rhs))
            .unwrap_or_else(|| rhs.clone());
        let step = dq.norm();
        let scale = if step > 0.5 { 0.5 / step } else { 1.0 };
        for i in 0..q.len() {
            q[i] += scale * dq[i];
        }
    }
    Err(PlanError::IkFailed {
        target: target_n.iter().take(dims).copied().collect(),
        error_m: err_norm,
    })
}

/// `det [J_xy; Z2_z]` of a planar arm with three joints at `q` (spacecraft held, the
/// model's end effector): zero on the surface where the stacked task "end-effector velocity
/// in the plane, no spacecraft rotation" is singular — the straight-line zero-disturbance
/// method cannot cross it, the path-space planner can. Its sign tells the two sides apart.
pub fn planar_task_determinant(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
) -> Result<f64, PlanError> {
    if model.dof() != 3 {
        return Err(PlanError::Unsupported {
            method: "planar task determinant",
            needs: format!("a planar arm with 3 joints, this one has {}", model.dof()),
        });
    }
    let z = [0.0; 3];
    evaluate(model, ws, JointState { q, qd: &z, qdd: &z })?;
    let mut j = DMatrix::zeros(6, 3);
    frame_jacobian_fixed_base(model, ws, model.end_effector(), &mut j)?;
    let z2 = ws.z2();
    let task = nalgebra::Matrix3::from_fn(|r, c| if r < 2 { j[(r, c)] } else { z2[(2, c)] });
    Ok(task.determinant())
}
