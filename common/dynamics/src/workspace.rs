//! The preallocated workspace: sized once from a model, reused every cycle.

use edm_model::Model;
use nalgebra::{DMatrix, DMatrixView, DVector, Matrix3, Matrix6, Vector3};

use crate::articulated::buffers::ArticulatedBuffers;
use crate::error::KernelError;
use crate::spatial::{Placement, SpatialInertia, Twist, Wrench};
use crate::svd::SvdWorkspace;

/// Per-joint constants of the forward-kinematics pass. With `R_o` the origin rotation and `a`
/// the unit axis, Rodrigues' formula gives the moved body's rotation in its parent as
/// `R_o Rot(a, q) = cos q · (R_o − (R_o a) aᵀ) + sin q · R_o [a]× + (R_o a) aᵀ`: three
/// precomputed matrices and one sin/cos per joint and cycle.
#[derive(Debug, Clone)]
pub(crate) struct JointConstants {
    pub(crate) origin_pos: Vector3<f64>,
    /// `R_o a`: the axis in the parent body's frame.
    pub(crate) axis_parent: Vector3<f64>,
    pub(crate) origin_rot: Matrix3<f64>,
    /// `R_o − (R_o a) aᵀ`
    pub(crate) cos_term: Matrix3<f64>,
    /// `R_o [a]×`
    pub(crate) sin_term: Matrix3<f64>,
    /// `(R_o a) aᵀ`
    pub(crate) const_term: Matrix3<f64>,
}

impl JointConstants {
    pub(crate) fn new(joint: &edm_model::Joint) -> JointConstants {
        let r = *joint.origin.rotation.to_rotation_matrix().matrix();
        let a = joint.axis.into_inner();
        let ra = r * a;
        let const_term = ra * a.transpose();
        JointConstants {
            origin_pos: joint.origin.translation.vector,
            axis_parent: ra,
            origin_rot: r,
            cos_term: r - const_term,
            sin_term: r * edm_model::geometry::skew(&a),
            const_term,
        }
    }
}

/// Buffers and results of the kernel for one model. Create it once with [`Workspace::new`];
/// no kernel function allocates afterwards. Results are valid after the function that
/// computes them ([`crate::evaluate`], [`crate::crba::mass_matrix`], …) returned `Ok`.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) n: usize,
    // ---- constants derived from the model (per joint j, per body i) ----
    pub(crate) joint_consts: Vec<JointConstants>,
    pub(crate) axis_local: Vec<Vector3<f64>>,
    pub(crate) rotational: Vec<bool>,
    /// parent body of body i (body 0 points at itself)
    pub(crate) parent: Vec<usize>,
    pub(crate) mass: Vec<f64>,
    pub(crate) com_local: Vec<Vector3<f64>>,
    pub(crate) inertia_local: Vec<Matrix3<f64>>,
    pub(crate) spatial_local: Vec<SpatialInertia>,
    // ---- forward kinematics, spacecraft frame ----
    /// body i axes in spacecraft axes
    pub(crate) rot_b: Vec<Matrix3<f64>>,
    /// body i origin in the spacecraft frame (m)
    pub(crate) pos_b: Vec<Vector3<f64>>,
    /// joint j axis in spacecraft axes
    pub(crate) axis_b: Vec<Vector3<f64>>,
    /// joint j motion (unit rate) as a twist at the spacecraft origin, spacecraft axes
    pub(crate) joint_twist_b: Vec<Twist>,
    /// joint j: the moved body's frame in its parent body's frame
    pub(crate) joint_placement: Vec<Placement>,
    // ---- each body's inertia after forward kinematics, then (after the momentum pass) the
    // composite of its subtree; about the spacecraft origin, spacecraft axes ----
    pub(crate) composite: Vec<SpatialInertia>,
    // ---- per-cycle results ----
    pub(crate) a: Matrix6<f64>,
    pub(crate) b: DMatrix<f64>,
    pub(crate) z: DMatrix<f64>,
    /// arm angular momentum about the system centre of mass per unit joint rate (3×n)
    pub(crate) k: DMatrix<f64>,
    pub(crate) schur: Matrix3<f64>,
    pub(crate) system_com_b: Vector3<f64>,
    pub(crate) svd: SvdWorkspace,
    pub(crate) omega_b: Vector3<f64>,
    pub(crate) wheel_momentum_b: Vector3<f64>,
    pub(crate) wheel_torque_b: Vector3<f64>,
    // ---- scratch for the rate passes ----
    pub(crate) body_w: Vec<Vector3<f64>>,
    pub(crate) body_wd: Vec<Vector3<f64>>,
    pub(crate) origin_a: Vec<Vector3<f64>>,
    pub(crate) twists: Vec<Twist>,
    pub(crate) accels: Vec<Twist>,
    pub(crate) wrenches: Vec<Wrench>,
    // ---- full dynamics ----
    pub(crate) h: DMatrix<f64>,
    pub(crate) bias: DVector<f64>,
    // ---- O(n) forward / hybrid dynamics ----
    pub(crate) fd: ArticulatedBuffers,
}

impl Workspace {
    /// Allocates every buffer the kernel needs for `model`.
    pub fn new(model: &Model) -> Workspace {
        let n = model.dof();
        let nb = n + 1;
        let joints = model.joints();
        let bodies = model.bodies();
        let mut parent = vec![0; nb];
        for (j, joint) in joints.iter().enumerate() {
            parent[j + 1] = joint.parent;
        }
        let com_local: Vec<Vector3<f64>> = bodies.iter().map(|b| b.inertia.com).collect();
        let inertia_local: Vec<Matrix3<f64>> =
            bodies.iter().map(|b| b.inertia.inertia_com).collect();
        let spatial_local = bodies
            .iter()
            .map(|b| {
                SpatialInertia::from_com(b.inertia.mass, &b.inertia.com, &b.inertia.inertia_com)
            })
            .collect();
        Workspace {
            n,
            joint_consts: joints.iter().map(JointConstants::new).collect(),
            axis_local: joints.iter().map(|j| j.axis.into_inner()).collect(),
            rotational: joints.iter().map(|j| j.kind.is_rotational()).collect(),
            parent,
            mass: bodies.iter().map(|b| b.inertia.mass).collect(),
            com_local,
            inertia_local,
            spatial_local,
            rot_b: vec![Matrix3::identity(); nb],
            pos_b: vec![Vector3::zeros(); nb],
            axis_b: vec![Vector3::zeros(); n],
            joint_twist_b: vec![Twist::ZERO; n],
            joint_placement: vec![Placement::IDENTITY; n],
            composite: vec![
                SpatialInertia {
                    mass: 0.0,
                    first_moment: Vector3::zeros(),
                    rot_origin: Matrix3::zeros()
                };
                nb
            ],
            a: Matrix6::zeros(),
            b: DMatrix::zeros(6, n),
            z: DMatrix::zeros(6, n),
            k: DMatrix::zeros(3, n),
            schur: Matrix3::zeros(),
            system_com_b: Vector3::zeros(),
            svd: SvdWorkspace::new(n),
            omega_b: Vector3::zeros(),
            wheel_momentum_b: Vector3::zeros(),
            wheel_torque_b: Vector3::zeros(),
            body_w: vec![Vector3::zeros(); nb],
            body_wd: vec![Vector3::zeros(); nb],
            origin_a: vec![Vector3::zeros(); nb],
            twists: vec![Twist::ZERO; nb],
            accels: vec![Twist::ZERO; nb],
            wrenches: vec![Wrench::default(); nb],
            h: DMatrix::zeros(6 + n, 6 + n),
            bias: DVector::zeros(6 + n),
            fd: ArticulatedBuffers::new(n),
        }
    }

    /// Number of joints the workspace was sized for.
    pub fn dof(&self) -> usize {
        self.n
    }

    pub(crate) fn check_model(&self, model: &Model) -> Result<(), KernelError> {
        if model.dof() != self.n || model.bodies().len() != self.n + 1 {
            return Err(KernelError::WorkspaceMismatch {
                workspace: self.n,
                model: model.dof(),
            });
        }
        Ok(())
    }

    /// `A`: the 6×6 spacecraft block of `H` (momentum of the whole system per unit spacecraft
    /// twist, at the spacecraft origin, body axes).
    pub fn a(&self) -> &Matrix6<f64> {
        &self.a
    }
    /// `B`: the 6×n coupling block of `H` (system momentum per unit joint rate, spacecraft held).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// `Z = −A⁻¹B` (6×n): spacecraft twist `[v; ω]` per unit joint rate at zero momentum.
    pub fn z(&self) -> &DMatrix<f64> {
        &self.z
    }
    /// `Z2` (3×n, rad per rad of joint motion): the angular rows of `Z`.
    pub fn z2(&self) -> DMatrixView<'_, f64> {
        self.z.rows(3, 3)
    }
    /// `Z1` (3×n, m per rad): the linear rows of `Z` (velocity of the spacecraft frame origin).
    pub fn z1(&self) -> DMatrixView<'_, f64> {
        self.z.rows(0, 3)
    }
    /// `S = A_ωω − A_ωv A_vv⁻¹ A_vω`: the system inertia about its centre of mass (kg·m², body axes).
    pub fn system_inertia_com_b(&self) -> &Matrix3<f64> {
        &self.schur
    }
    /// The system centre of mass in the spacecraft frame (m).
    pub fn system_com_b(&self) -> &Vector3<f64> {
        &self.system_com_b
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.composite[0].mass
    }
    /// Singular values of `Z2`, descending (`min(n, 3)` of them).
    pub fn singular_values(&self) -> &[f64] {
        self.svd.singular_values()
    }
    /// Numerical rank of `Z2` (see [`crate::RANK_RELATIVE_TOLERANCE`]).
    pub fn rank(&self) -> usize {
        self.svd.rank
    }
    /// `dim Ker(Z2) = n − rank`.
    pub fn nullity(&self) -> usize {
        self.n - self.svd.rank
    }
    /// Orthonormal basis of `Ker(Z2)`, n×nullity: joint motions that leave the attitude untouched.
    pub fn null_basis(&self) -> DMatrixView<'_, f64> {
        self.svd.null.columns(0, self.nullity())
    }
    /// Joint-space directions of the singular values (n×rank, orthonormal): the first is the
    /// joint motion that disturbs the attitude most. Computed on demand and allocated (they
    /// are not part of the per-cycle evaluation).
    pub fn disturbance_directions(&self) -> DMatrix<f64> {
        self.svd.joint_directions()
    }
    /// Attitude-space directions (3×3, orthonormal columns, body axes) matching the singular values.
    pub fn attitude_directions_b(&self) -> &Matrix3<f64> {
        &self.svd.left
    }
    /// `ω_b = Z2 q̇` (rad/s): the spacecraft angular velocity the motion causes when free floating.
    pub fn omega_b(&self) -> &Vector3<f64> {
        &self.omega_b
    }
    /// `h_w,b = S Z2 q̇` (N·m·s): wheel momentum that holds the attitude still.
    pub fn wheel_momentum_b(&self) -> &Vector3<f64> {
        &self.wheel_momentum_b
    }
    /// `τ_w,b = d/dt h_w,b` (N·m): torque the wheel motors apply to their rotors; the
    /// spacecraft feels `−τ_w,b`.
    pub fn wheel_torque_b(&self) -> &Vector3<f64> {
        &self.wheel_torque_b
    }
    /// The full (6+n)×(6+n) inertia matrix after [`crate::crba::mass_matrix`].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.h
    }
    /// The Coriolis/centrifugal bias `C(q, ν) ν` (6+n) after [`crate::rnea::bias_forces`].
    pub fn bias(&self) -> &DVector<f64> {
        &self.bias
    }
    /// Body `i`'s frame in the spacecraft frame after forward kinematics.
    pub fn body_placement_b(&self, i: usize) -> Placement {
        Placement {
            rot: self.rot_b[i],
            pos: self.pos_b[i],
        }
    }
    /// Joint `j`'s axis in spacecraft axes after forward kinematics.
    pub fn joint_axis_b(&self, j: usize) -> &Vector3<f64> {
        &self.axis_b[j]
    }
}
