//! Reaction-wheel terms for an attitude held still while the spacecraft may translate
//! (linear momentum zero), DESIGN.md §2.
//!
//! With the spacecraft not rotating, the angular momentum about the system centre of mass is
//! `L = Σᵢ (Iᵢ ωᵢ + mᵢ cᵢ × ċᵢ) − c × Σᵢ mᵢ ċᵢ = K q̇` (body i's inertia `Iᵢ`, angular velocity
//! `ωᵢ`, centre of mass `cᵢ`, all relative to the spacecraft frame; `c` the system centre of
//! mass; the spacecraft's translation drops out about `c`). The wheels must hold
//! `h_w = −L = S Z2 q̇`, and the torque their motors apply is its time derivative, exactly:
//! `τ_w = −(Σᵢ (Iᵢ ω̇ᵢ + ωᵢ × Iᵢ ωᵢ + mᵢ cᵢ × c̈ᵢ) − c × Σᵢ mᵢ c̈ᵢ)`
//! (`d/dt (c × Σ mᵢ ċᵢ) = c × Σ mᵢ c̈ᵢ` because `ċ ∥ Σ mᵢ ċᵢ`). One outward pass gives
//! `ωᵢ, ω̇ᵢ, ċᵢ, c̈ᵢ` from `q, q̇, q̈` — an analytic derivative, no differencing.

use nalgebra::Vector3;

use crate::arith::{Fma, axpy, cross};
use crate::kinematics::RateSums;
use crate::workspace::Workspace;

/// `ω_b = Z2 q̇`, `h_w,b = −K q̇` and `τ_w,b` from the rate sums of
/// [`crate::kinematics::forward_pass_with_rates`]; `Z`, `K` and the system centre of mass are
/// current.
#[inline(always)]
pub(crate) fn wheel_terms_unchecked<F: Fma>(ws: &mut Workspace, qd: &[f64], sums: &RateSums) {
    let mut omega = Vector3::zeros();
    let mut momentum = Vector3::zeros();
    let (z, k) = (ws.z.as_slice(), ws.k.as_slice());
    for (j, &rate) in qd.iter().enumerate().take(ws.n) {
        let zc = Vector3::new(z[6 * j + 3], z[6 * j + 4], z[6 * j + 5]);
        let kc = Vector3::new(k[3 * j], k[3 * j + 1], k[3 * j + 2]);
        omega = axpy::<F>(rate, &zc, &omega);
        momentum = axpy::<F>(-rate, &kc, &momentum);
    }
    ws.omega_b = omega;
    ws.wheel_momentum_b = momentum;
    ws.wheel_torque_b = -(sums.angular - cross::<F>(&ws.system_com_b, &sums.linear));
}
