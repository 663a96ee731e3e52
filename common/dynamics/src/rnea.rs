//! Coriolis and centrifugal bias `C(q, ν) ν` of the free-floating system (no gravity in
//! orbit), by the recursive Newton–Euler algorithm in body coordinates with zero
//! acceleration: the generalized force that would be needed for `ν̇ = 0`.
//!
//! `ν̇`'s spacecraft part is the time derivative of the body-axes twist `[v; ω]` (the spatial
//! acceleration in body coordinates), matching `ν`'s convention. The equations of motion are
//! `H ν̇ + C ν = [f_b; n_b; τ]` with `f_b, n_b` the external force and moment on the
//! spacecraft at its frame origin in body axes and `τ` the joint efforts.

use edm_model::Model;

use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_dispatch;
use crate::spatial::Twist;
use crate::workspace::Workspace;

/// Computes the bias at `q` for `nu = [v_b (m/s), ω_b (rad/s), q̇]` (length 6 + n).
pub fn bias_forces(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    nu: &[f64],
) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    if nu.len() != 6 + ws.n {
        return Err(KernelError::WrongLength {
            what: "nu",
            expected: 6 + ws.n,
            got: nu.len(),
        });
    }
    check_vector("nu", nu, 6 + ws.n)?;
    forward_kinematics_dispatch(ws, q);
    let n = ws.n;
    let base = Twist {
        v: nalgebra::Vector3::new(nu[0], nu[1], nu[2]),
        w: nalgebra::Vector3::new(nu[3], nu[4], nu[5]),
    };
    ws.twists[0] = base;
    ws.accels[0] = Twist::ZERO;
    ws.wrenches[0] = base.cross_force(&ws.spatial_local[0].momentum(&base));
    for i in 1..=n {
        let j = i - 1;
        let p = ws.parent[i];
        let x = ws.joint_placement[j];
        let a = ws.axis_local[j];
        let s = if ws.rotational[j] {
            Twist {
                v: nalgebra::Vector3::zeros(),
                w: a,
            }
        } else {
            Twist {
                v: a,
                w: nalgebra::Vector3::zeros(),
            }
        };
        let sq = s.scaled(nu[6 + j]);
        let v = x.twist_to_child(&ws.twists[p]) + sq;
        let acc = x.twist_to_child(&ws.accels[p]) + v.cross_motion(&sq);
        let inertia = &ws.spatial_local[i];
        let momentum = inertia.momentum(&v);
        let mut f = inertia.momentum(&acc);
        f += v.cross_force(&momentum);
        ws.twists[i] = v;
        ws.accels[i] = acc;
        ws.wrenches[i] = f;
    }
    for i in (1..=n).rev() {
        let j = i - 1;
        let p = ws.parent[i];
        let f = ws.wrenches[i];
        let a = ws.axis_local[j];
        ws.bias[6 + j] = if ws.rotational[j] {
            a.dot(&f.n)
        } else {
            a.dot(&f.f)
        };
        let fp = ws.joint_placement[j].wrench_to_parent(&f);
        ws.wrenches[p] += fp;
    }
    let f0 = ws.wrenches[0];
    ws.bias.fixed_rows_mut::<3>(0).copy_from(&f0.f);
    ws.bias.fixed_rows_mut::<3>(3).copy_from(&f0.n);
    Ok(())
}
