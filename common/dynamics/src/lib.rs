//! The dynamics kernel of the Enhanced Disturbance Map (Torres & Dubowsky).
//!
//! For a validated [`edm_model::Model`] and a [`Workspace`] sized once from it, the free
//! functions here compute, for joint positions `q`, rates `q̇` and accelerations `q̈`:
//!
//! - the spacecraft rows of the floating-base inertia matrix, `A` (6×6) and `B` (6×n), by one
//!   composite-body pass ([`momentum`]);
//! - `Z = −A⁻¹B` and its angular rows `Z2` ([`disturbance`]);
//! - the singular values of `Z2`, its rank, nullity and an orthonormal basis of `Ker(Z2)`
//!   ([`svd`]);
//! - the disturbance rate `ω_b = Z2 q̇`, the reaction-wheel momentum `h_w,b = S Z2 q̇` and the
//!   feedforward wheel torque `τ_w,b = d/dt h_w,b` ([`wheel`]);
//! - for simulation and planning: the full `H` ([`crba`]), the Coriolis/centrifugal bias
//!   ([`rnea`]), frame poses and Jacobians ([`jacobian`]);
//! - O(n) forward dynamics (articulated-body algorithm) and the hybrid problem with the arm's
//!   accelerations imposed, for the simulator ([`articulated`]).
//!
//! [`evaluate`] runs the per-cycle part (everything but `H`, bias and Jacobians) and performs no
//! heap allocation. Nothing here does IPC or logging.
//!
//! # Conventions
//! Generalized velocity `ν = [v, ω, q̇]`: `v` is the linear velocity of the spacecraft frame
//! origin and `ω` the angular velocity, both in spacecraft body axes (linear first). Spatial
//! vectors are linear-first everywhere: twists `[v; ω]`, momenta and wrenches `[f; n]`.
//! Unless a name says otherwise (`_n` inertial), vectors are in spacecraft body axes (`_b`).

mod arith;
pub mod articulated;
pub mod crba;
pub mod disturbance;
pub mod error;
pub mod evaluate;
pub mod jacobian;
pub mod kinematics;
pub mod momentum;
pub mod rnea;
pub mod spatial;
pub mod svd;
pub mod wheel;
pub mod workspace;

pub use error::KernelError;
pub use evaluate::{JointState, evaluate, evaluate_baseline};
pub use svd::RANK_RELATIVE_TOLERANCE;
pub use workspace::Workspace;

use std::ops::Range;

/// Rows of the linear part of a spacecraft twist `[v; ω]` (and of `Z`).
pub const LINEAR: Range<usize> = 0..3;
/// Rows of the angular part of a spacecraft twist `[v; ω]`: `Z2 = Z[ANGULAR, :]`.
pub const ANGULAR: Range<usize> = 3..6;
