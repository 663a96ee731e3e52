//! Forward kinematics in the spacecraft frame.

use edm_model::Model;
use nalgebra::{Matrix3, Vector3};

use crate::error::{KernelError, check_vector};
use crate::spatial::{Placement, Twist};
use crate::workspace::Workspace;

/// `Rot(axis, angle)` for a unit axis (Rodrigues).
#[inline]
pub(crate) fn axis_angle(a: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    Matrix3::new(
        c + t * a.x * a.x,
        t * a.x * a.y - s * a.z,
        t * a.x * a.z + s * a.y,
        t * a.x * a.y + s * a.z,
        c + t * a.y * a.y,
        t * a.y * a.z - s * a.x,
        t * a.x * a.z - s * a.y,
        t * a.y * a.z + s * a.x,
        c + t * a.z * a.z,
    )
}

/// Places every body in the spacecraft frame for joint positions `q` (rad or m).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    forward_kinematics_unchecked(ws, q);
    Ok(())
}

/// The pass itself; `q` has been checked.
pub(crate) fn forward_kinematics_unchecked(ws: &mut Workspace, q: &[f64]) {
    ws.rot_b[0] = Matrix3::identity();
    ws.pos_b[0] = Vector3::zeros();
    for (j, &qj) in q.iter().enumerate().take(ws.n) {
        let i = j + 1;
        let p = ws.parent[i];
        let rp = ws.rot_b[p];
        let ro = ws.origin_rot[j];
        let a = ws.axis_local[j];
        let frame = rp * ro; // joint frame at q = 0, spacecraft axes
        let axis_b = frame * a;
        if ws.rotational[j] {
            let rq = axis_angle(&a, qj);
            let local_rot = ro * rq;
            ws.joint_placement[j] = Placement {
                rot: local_rot,
                pos: ws.origin_pos[j],
            };
            ws.rot_b[i] = frame * rq;
            ws.pos_b[i] = ws.pos_b[p] + rp * ws.origin_pos[j];
            ws.joint_twist_b[j] = Twist {
                v: ws.pos_b[i].cross(&axis_b),
                w: axis_b,
            };
        } else {
            let local_pos = ws.origin_pos[j] + ro * a * qj;
            ws.joint_placement[j] = Placement {
                rot: ro,
                pos: local_pos,
            };
            ws.rot_b[i] = frame;
            ws.pos_b[i] = ws.pos_b[p] + rp * local_pos;
            ws.joint_twist_b[j] = Twist {
                v: axis_b,
                w: Vector3::zeros(),
            };
        }
        ws.axis_b[j] = axis_b;
    }
    for i in 0..=ws.n {
        let r = ws.rot_b[i];
        ws.com_b[i] = ws.pos_b[i] + r * ws.com_local[i];
        ws.inertia_b[i] = r * ws.inertia_local[i] * r.transpose();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn rodrigues_matches_nalgebra() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for angle in [-2.5, -0.1, 0.0, 0.7, 3.0] {
            let expected = Rotation3::from_axis_angle(&axis, angle);
            assert!((axis_angle(&axis, angle) - expected.matrix()).norm() < 1e-15);
        }
    }
}
