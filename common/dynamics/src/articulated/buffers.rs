//! The articulated passes' buffers: sized once from the model, inside the [`crate::Workspace`].

use nalgebra::{DVector, Matrix6, Vector6};

use crate::spatial::SpatialInertia;

/// Per-body (index 0 = spacecraft) and per-joint buffers; all spatial quantities in the
/// spacecraft frame at the instant of evaluation, about its origin, linear first.
#[derive(Debug, Clone)]
pub(crate) struct ArticulatedBuffers {
    /// joint j's motion subspace `S_j` (unit-rate twist)
    pub(crate) s: Vec<Vector6<f64>>,
    /// body i's twist `v_i`
    pub(crate) v: Vec<Vector6<f64>>,
    /// body i's velocity-product acceleration `c_i = v_parent × S_j q̇_j`
    pub(crate) c: Vec<Vector6<f64>>,
    /// body i's velocity-product force `v_i ×* I_i v_i` (the spacecraft: minus nothing else)
    pub(crate) p: Vec<Vector6<f64>>,
    /// articulated inertia of body i's subtree
    pub(crate) ia: Vec<Matrix6<f64>>,
    /// `Ia_i c_i` with `Ia_i = IA_i − U_i U_iᵀ / D_i` (what body i passes to its parent)
    pub(crate) iac: Vec<Vector6<f64>>,
    /// `U_j = IA_i S_j`
    pub(crate) u: Vec<Vector6<f64>>,
    /// `1 / D_j`, `D_j = S_jᵀ U_j`
    pub(crate) d_inv: Vec<f64>,
    /// `u_j = τ_j − S_jᵀ pA_i`
    pub(crate) u_force: Vec<f64>,
    /// articulated bias force of body i's subtree (accumulated per solve)
    pub(crate) pa: Vec<Vector6<f64>>,
    /// body i's spatial acceleration
    pub(crate) a: Vec<Vector6<f64>>,
    /// composite rigid inertia of body i's subtree (hybrid dynamics; `[0]` also in `articulate`)
    pub(crate) composite: Vec<SpatialInertia>,
    /// body i's own inertia (hybrid dynamics)
    pub(crate) body: Vec<SpatialInertia>,
    /// `Iᶜ_i S_j`: joint j's column of `B` with its subtree's composite inertia (hybrid)
    pub(crate) coupling: Vec<Vector6<f64>>,
    /// `S_jᵀ F_i`: joint j's effort with the spacecraft held (hybrid, per motion)
    pub(crate) held_effort: Vec<f64>,
    /// Cholesky factor of `Iᶜ_0 − diag(0, J_removed)` (hybrid dynamics, reciprocal diagonal)
    pub(crate) hybrid_factor: Matrix6<f64>,
    /// `hybrid_prepare` ran and its results are current
    pub(crate) hybrid_prepared: bool,
    /// `hybrid_motion` ran after the last `hybrid_prepare` and `pa` holds its forces
    pub(crate) hybrid_moved: bool,
    /// Cholesky factor of the spacecraft's articulated inertia (reciprocal diagonal)
    pub(crate) base_factor: Matrix6<f64>,
    /// `articulate` ran and its results are current
    pub(crate) articulated: bool,
    // ---- results ----
    /// `ν̇ = [v̇_b; ω̇_b; q̈]`
    pub(crate) nu_dot: DVector<f64>,
    /// joint efforts (given or computed)
    pub(crate) effort: DVector<f64>,
    /// `H_base ν`: the system's momentum about the spacecraft origin, body axes
    pub(crate) momentum: Vector6<f64>,
    /// `A ν_b`: the part of it due to the spacecraft's own twist
    pub(crate) base_momentum: Vector6<f64>,
    /// `½ νᵀ H ν`
    pub(crate) kinetic_energy: f64,
}

impl ArticulatedBuffers {
    pub(crate) fn new(n: usize) -> ArticulatedBuffers {
        let nb = n + 1;
        let zero_inertia = SpatialInertia {
            mass: 0.0,
            first_moment: nalgebra::Vector3::zeros(),
            rot_origin: nalgebra::Matrix3::zeros(),
        };
        ArticulatedBuffers {
            s: vec![Vector6::zeros(); n],
            v: vec![Vector6::zeros(); nb],
            c: vec![Vector6::zeros(); nb],
            p: vec![Vector6::zeros(); nb],
            ia: vec![Matrix6::zeros(); nb],
            iac: vec![Vector6::zeros(); nb],
            u: vec![Vector6::zeros(); n],
            d_inv: vec![0.0; n],
            u_force: vec![0.0; n],
            pa: vec![Vector6::zeros(); nb],
            a: vec![Vector6::zeros(); nb],
            composite: vec![zero_inertia; nb],
            body: vec![zero_inertia; nb],
            coupling: vec![Vector6::zeros(); n],
            held_effort: vec![0.0; n],
            hybrid_factor: Matrix6::identity(),
            hybrid_prepared: false,
            hybrid_moved: false,
            base_factor: Matrix6::identity(),
            articulated: false,
            nu_dot: DVector::zeros(6 + n),
            effort: DVector::zeros(n),
            momentum: Vector6::zeros(),
            base_momentum: Vector6::zeros(),
            kinetic_energy: 0.0,
        }
    }
}
