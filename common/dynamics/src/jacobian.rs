//! Frame poses and end-effector Jacobians.
//!
//! Jacobian rows are linear-first `[v; ω]` of the frame: `v` the velocity of the frame
//! origin, both in spacecraft axes. Rotate with the spacecraft attitude for inertial axes.

use edm_model::{FrameIndex, Model};
use nalgebra::{DMatrix, Vector3};

use crate::error::KernelError;
use crate::spatial::Placement;
use crate::workspace::Workspace;

/// A frame's pose in the spacecraft frame; forward kinematics (or any function that runs it)
/// has been called for the current `q`.
pub fn frame_placement_b(
    model: &Model,
    ws: &Workspace,
    frame: FrameIndex,
) -> Result<Placement, KernelError> {
    ws.check_model(model)?;
    let f = model
        .frames()
        .get(frame)
        .ok_or(KernelError::UnknownFrame(frame))?;
    let (r, p) = (ws.rot_b[f.body], ws.pos_b[f.body]);
    let local_rot = f.placement.rotation.to_rotation_matrix();
    Ok(Placement {
        rot: r * local_rot.matrix(),
        pos: p + r * f.placement.translation.vector,
    })
}

/// The spacecraft-held Jacobian (6×n) of `frame`: frame twist per unit joint rate with the
/// spacecraft not moving. Forward kinematics is current. `out` must be 6×n.
pub fn frame_jacobian_fixed_base(
    model: &Model,
    ws: &Workspace,
    frame: FrameIndex,
    out: &mut DMatrix<f64>,
) -> Result<(), KernelError> {
    let placement = frame_placement_b(model, ws, frame)?;
    let body = model.frames()[frame].body;
    out.fill(0.0);
    let mut b = body;
    while b != 0 {
        let j = b - 1;
        let a = ws.axis_b[j];
        let mut col = out.column_mut(j);
        if ws.rotational[j] {
            let lin: Vector3<f64> = a.cross(&(placement.pos - ws.pos_b[b]));
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&a);
        } else {
            col.fixed_rows_mut::<3>(0).copy_from(&a);
        }
        b = ws.parent[b];
    }
    Ok(())
}

/// The generalized Jacobian (Umetani & Yoshida) of a free-floating spacecraft at zero
/// momentum (6×n): `J* = J_m + J_s Z`, where `J_s` maps the spacecraft twist to the frame
/// twist (`v_f = v + ω × p_f`, `ω_f = ω`). `Z` and forward kinematics are current (after
/// [`crate::evaluate`] or [`crate::disturbance::disturbance_matrix`]). `out` must be 6×n.
pub fn generalized_jacobian(
    model: &Model,
    ws: &Workspace,
    frame: FrameIndex,
    out: &mut DMatrix<f64>,
) -> Result<(), KernelError> {
    frame_jacobian_fixed_base(model, ws, frame, out)?;
    let p = frame_placement_b(model, ws, frame)?.pos;
    for j in 0..ws.n {
        let v: Vector3<f64> = ws.z.fixed_view::<3, 1>(0, j).into_owned();
        let w: Vector3<f64> = ws.z.fixed_view::<3, 1>(3, j).into_owned();
        let lin = v + w.cross(&p);
        let mut col = out.column_mut(j);
        let l0: Vector3<f64> = col.fixed_rows::<3>(0).into_owned();
        let a0: Vector3<f64> = col.fixed_rows::<3>(3).into_owned();
        col.fixed_rows_mut::<3>(0).copy_from(&(l0 + lin));
        col.fixed_rows_mut::<3>(3).copy_from(&(a0 + w));
    }
    Ok(())
}
