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

use crate::workspace::Workspace;

/// `ω_b = Z2 q̇`, `h_w,b = −K q̇` and `τ_w,b`; forward kinematics, `A`, `B` and `Z` are current.
pub(crate) fn wheel_terms_unchecked(ws: &mut Workspace, qd: &[f64], qdd: &[f64]) {
    let n = ws.n;
    let mut omega = Vector3::zeros();
    let mut momentum = Vector3::zeros();
    for (j, &rate) in qd.iter().enumerate().take(n) {
        omega += ws.z.fixed_view::<3, 1>(3, j) * rate;
        momentum -= ws.k.fixed_view::<3, 1>(0, j) * rate;
    }
    ws.omega_b = omega;
    ws.wheel_momentum_b = momentum;

    ws.body_w[0] = Vector3::zeros();
    ws.body_wd[0] = Vector3::zeros();
    ws.origin_v[0] = Vector3::zeros();
    ws.origin_a[0] = Vector3::zeros();
    let mut angular_rate = Vector3::zeros(); // Σ Iω̇ + ω×Iω + m c×c̈
    let mut linear_accel = Vector3::zeros(); // Σ m c̈
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let (wp, wdp) = (ws.body_w[p], ws.body_wd[p]);
        let d = ws.pos_b[i] - ws.pos_b[p];
        let a = ws.axis_b[j];
        let mut ov = ws.origin_v[p] + wp.cross(&d);
        let mut oa = ws.origin_a[p] + wdp.cross(&d) + wp.cross(&wp.cross(&d));
        let (w, wd);
        if ws.rotational[j] {
            w = wp + a * qd[j];
            wd = wdp + wp.cross(&a) * qd[j] + a * qdd[j];
        } else {
            w = wp;
            wd = wdp;
            ov += a * qd[j];
            oa += wp.cross(&a) * (2.0 * qd[j]) + a * qdd[j];
        }
        ws.body_w[i] = w;
        ws.body_wd[i] = wd;
        ws.origin_v[i] = ov;
        ws.origin_a[i] = oa;

        let r = ws.com_b[i] - ws.pos_b[i];
        let com_acc = oa + wd.cross(&r) + w.cross(&w.cross(&r));
        let inertia = ws.inertia_b[i];
        let m = ws.mass[i];
        angular_rate += inertia * wd + w.cross(&(inertia * w)) + ws.com_b[i].cross(&com_acc) * m;
        linear_accel += com_acc * m;
    }
    ws.wheel_torque_b = -(angular_rate - ws.system_com_b.cross(&linear_accel));
}
