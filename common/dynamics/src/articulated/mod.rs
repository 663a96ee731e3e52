//! O(n) floating-base dynamics for simulation: forward dynamics by the articulated-body
//! algorithm ([`forward`]) and the hybrid problem with the arm's accelerations imposed
//! ([`inverse`]), both with the spacecraft's load and an inertia correction for rotors that
//! spin inside it. They solve the same equations as building `H` ([`crate::crba`]) and the
//! bias ([`crate::rnea`]) and factoring, in O(n) instead of O(n³):
//!
//! `(H − diag(0, J_removed, 0)) ν̇ + C(q, ν) ν = [w_b; τ]`
//!
//! with `ν = [v_b, ω_b, q̇]`, `ν̇`'s base part the time derivative of the body-axes twist,
//! `w_b = [f_b; n_b]` the wrench on the spacecraft at its frame origin (body axes) and
//! `J_removed` a rotational inertia taken off the spacecraft's (body axes, about its origin;
//! the reaction-wheel rotors' spin inertia `G J Gᵀ` — see `edm-simulation`'s `plant`). `H` and
//! `C` are those of the locked-rotor model. No gravity (orbit).

pub(crate) mod buffers;
pub mod forward;
pub mod inverse;
pub(crate) mod spatial6;

use nalgebra::{Matrix3, Vector6};

use crate::error::{KernelError, check_vector};
use crate::spatial::Wrench;
use crate::workspace::Workspace;

pub use forward::{accelerations, articulate, forward_dynamics};
pub use inverse::{hybrid_load, hybrid_motion, hybrid_prepare, hybrid_solve, inverse_dynamics};

/// What acts on the spacecraft body besides the joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseLoad {
    /// Wrench on the spacecraft at its frame origin, body axes (`f` N, `n` N·m).
    pub wrench_b: Wrench,
    /// Rotational inertia taken off the spacecraft's (kg·m², body axes, symmetric).
    pub removed_inertia_b: Matrix3<f64>,
}

impl BaseLoad {
    /// No wrench, no inertia removed.
    pub const NONE: BaseLoad = BaseLoad {
        wrench_b: Wrench {
            f: nalgebra::Vector3::new(0.0, 0.0, 0.0),
            n: nalgebra::Vector3::new(0.0, 0.0, 0.0),
        },
        removed_inertia_b: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
}

pub(crate) fn wrench6(w: &Wrench) -> Vector6<f64> {
    Vector6::new(w.f.x, w.f.y, w.f.z, w.n.x, w.n.y, w.n.z)
}

pub(crate) fn check_nu(nu: &[f64], n: usize) -> Result<(), KernelError> {
    if nu.len() != 6 + n {
        return Err(KernelError::WrongLength {
            what: "nu",
            expected: 6 + n,
            got: nu.len(),
        });
    }
    check_vector("nu", nu, 6 + n)
}

impl Workspace {
    /// `ν̇ = [v̇_b (m/s²); ω̇_b (rad/s²); q̈]` after [`forward_dynamics`] /
    /// [`accelerations`] or [`inverse_dynamics`].
    pub fn fd_nu_dot(&self) -> &[f64] {
        self.fd.nu_dot.as_slice()
    }
    /// Joint efforts (N·m or N): computed by [`inverse_dynamics`], the given ones after
    /// [`accelerations`].
    pub fn fd_effort(&self) -> &[f64] {
        self.fd.effort.as_slice()
    }
    /// `H_base ν = [A, B] ν`: the system's momentum about the spacecraft origin (linear N·s,
    /// angular N·m·s, body axes, locked rotors), after any of the three.
    pub fn fd_momentum(&self) -> Wrench {
        let m = &self.fd.momentum;
        Wrench {
            f: nalgebra::Vector3::new(m[0], m[1], m[2]),
            n: nalgebra::Vector3::new(m[3], m[4], m[5]),
        }
    }
    /// `A ν_b`: the part of [`Workspace::fd_momentum`] due to the spacecraft's own twist.
    pub fn fd_base_momentum(&self) -> Wrench {
        let m = &self.fd.base_momentum;
        Wrench {
            f: nalgebra::Vector3::new(m[0], m[1], m[2]),
            n: nalgebra::Vector3::new(m[3], m[4], m[5]),
        }
    }
    /// `½ νᵀ H ν` (J, locked rotors).
    pub fn fd_kinetic_energy(&self) -> f64 {
        self.fd.kinetic_energy
    }
}
