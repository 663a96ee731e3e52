//! Forward kinematics in the spacecraft frame.

use edm_model::Model;
use multiversion::multiversion;
use multiversion::target::match_target;
use nalgebra::{Matrix3, Vector3};

use crate::arith::{Fma, Fused, Separate, axpy, cross, dot, lin2, mm, mv, sin_cos};
use crate::error::{KernelError, check_vector};
use crate::spatial::{Placement, SpatialInertia, Twist};
use crate::workspace::{JointConstants, Workspace};

/// Places every body in the spacecraft frame for joint positions `q` (rad or m).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    forward_kinematics_dispatch(ws, q);
    Ok(())
}

/// [`forward_kinematics_unchecked`] with fused multiply-adds where the CPU has them.
#[multiversion(targets("x86_64+avx2+fma"))]
pub(crate) fn forward_kinematics_dispatch(ws: &mut Workspace, q: &[f64]) {
    match_target! {
        "x86_64+fma" => forward_kinematics_unchecked::<Fused>(ws, q),
        _ => forward_kinematics_unchecked::<Separate>(ws, q),
    }
}

/// Joint j's body placed from its parent's pose (spacecraft frame): the body frame in its
/// parent, the body's rotation and origin in the spacecraft frame, the joint axis there.
#[inline(always)]
fn place<F: Fma>(
    c: &JointConstants,
    rotational: bool,
    rp: &Matrix3<f64>,
    pp: &Vector3<f64>,
    qj: f64,
) -> (Placement, Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let local = if rotational {
        let (s, co) = sin_cos::<F>(qj);
        Placement {
            rot: lin2::<F>(co, &c.cos_term, s, &c.sin_term, &c.const_term),
            pos: c.origin_pos,
        }
    } else {
        Placement {
            rot: c.origin_rot,
            pos: axpy::<F>(qj, &c.axis_parent, &c.origin_pos),
        }
    };
    let rot = mm::<F>(rp, &local.rot);
    let pos = pp + mv::<F>(rp, &local.pos);
    (local, rot, pos, mv::<F>(rp, &c.axis_parent))
}

/// The unit-rate twist of a joint at the spacecraft origin.
#[inline(always)]
fn joint_twist<F: Fma>(rotational: bool, pos: &Vector3<f64>, axis_b: &Vector3<f64>) -> Twist {
    if rotational {
        Twist {
            v: cross::<F>(pos, axis_b),
            w: *axis_b,
        }
    } else {
        Twist {
            v: *axis_b,
            w: Vector3::zeros(),
        }
    }
}

/// A body's inertia in spacecraft axes, from its mass, its centre of mass `c` in the
/// spacecraft frame, its rotation `R` and its inertia `I` about the centre of mass in its own
/// axes: returns the spatial inertia about the spacecraft origin (`J = R I Rᵀ + m (|c|² 1 −
/// c cᵀ)`) and `R I Rᵀ`, each computed on one triangle (both are symmetric).
#[inline(always)]
fn body_inertia_b<F: Fma>(
    mass: f64,
    c: &Vector3<f64>,
    r: &Matrix3<f64>,
    i: &Matrix3<f64>,
) -> (SpatialInertia, Matrix3<f64>) {
    let t = mm::<F>(r, i);
    let e = |a: usize, b: usize| {
        F::madd(
            t[(a, 2)],
            r[(b, 2)],
            F::madd(t[(a, 1)], r[(b, 1)], t[(a, 0)] * r[(b, 0)]),
        )
    };
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    let about_com = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let mc = c * mass;
    let mcc = dot::<F>(&mc, c);
    // J_ab = (R I Rᵀ)_ab + m |c|² δ_ab − m c_a c_b
    let off = |ab: f64, a: usize, b: usize| F::madd(-mc[a], c[b], ab);
    let diag = |ab: f64, a: usize| F::madd(-mc[a], c[a], ab + mcc);
    let (jxy, jxz, jyz) = (off(xy, 0, 1), off(xz, 0, 2), off(yz, 1, 2));
    let rot_origin = Matrix3::new(
        diag(xx, 0),
        jxy,
        jxz,
        jxy,
        diag(yy, 1),
        jyz,
        jxz,
        jyz,
        diag(zz, 2),
    );
    (
        SpatialInertia {
            mass,
            first_moment: mc,
            rot_origin,
        },
        about_com,
    )
}

/// The pass itself; `q` has been checked.
#[inline(always)]
pub(crate) fn forward_kinematics_unchecked<F: Fma>(ws: &mut Workspace, q: &[f64]) {
    ws.rot_b[0] = Matrix3::identity();
    ws.pos_b[0] = Vector3::zeros();
    ws.composite[0] = ws.spatial_local[0];
    for (j, &qj) in q.iter().enumerate().take(ws.n) {
        let i = j + 1;
        let p = ws.parent[i];
        let rotational = ws.rotational[j];
        let (local, rot, pos, axis_b) = place::<F>(
            &ws.joint_consts[j],
            rotational,
            &ws.rot_b[p],
            &ws.pos_b[p],
            qj,
        );
        ws.joint_twist_b[j] = joint_twist::<F>(rotational, &pos, &axis_b);
        ws.axis_b[j] = axis_b;
        ws.joint_placement[j] = local;
        let com = pos + mv::<F>(&rot, &ws.com_local[i]);
        ws.composite[i] = body_inertia_b::<F>(ws.mass[i], &com, &rot, &ws.inertia_local[i]).0;
        ws.rot_b[i] = rot;
        ws.pos_b[i] = pos;
    }
}

/// Sums over the bodies the wheel-torque pass needs (spacecraft frame, spacecraft held):
/// `Σ (Iᵢ ω̇ᵢ + ωᵢ × Iᵢ ωᵢ + mᵢ cᵢ × c̈ᵢ)` and `Σ mᵢ c̈ᵢ`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RateSums {
    pub(crate) angular: Vector3<f64>,
    pub(crate) linear: Vector3<f64>,
}

/// Forward kinematics fused with the outward rate pass of [`crate::wheel`]: one loop over the
/// joints places each body and propagates its angular velocity `ω`, angular acceleration
/// `ω̇` and the acceleration of its origin (spacecraft held), accumulating the wheel-torque
/// sums on the way (they need accelerations, not velocities, of the centres of mass). Inputs
/// have been checked. The per-cycle path uses this instead of [`forward_kinematics_unchecked`]
/// (it skips the body-in-parent placements only the Newton–Euler pass needs).
#[inline(always)]
pub(crate) fn forward_pass_with_rates<F: Fma>(
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> RateSums {
    ws.rot_b[0] = Matrix3::identity();
    ws.pos_b[0] = Vector3::zeros();
    ws.composite[0] = ws.spatial_local[0];
    ws.body_w[0] = Vector3::zeros();
    ws.body_wd[0] = Vector3::zeros();
    ws.origin_a[0] = Vector3::zeros();
    let mut sums = RateSums {
        angular: Vector3::zeros(),
        linear: Vector3::zeros(),
    };
    for j in 0..ws.n {
        let i = j + 1;
        let p = ws.parent[i];
        let rotational = ws.rotational[j];
        let pp = ws.pos_b[p];
        let (_, rot, pos, a) = place::<F>(&ws.joint_consts[j], rotational, &ws.rot_b[p], &pp, q[j]);
        ws.joint_twist_b[j] = joint_twist::<F>(rotational, &pos, &a);
        ws.axis_b[j] = a;
        let com = pos + mv::<F>(&rot, &ws.com_local[i]);
        let m = ws.mass[i];
        let (body, inertia) = body_inertia_b::<F>(m, &com, &rot, &ws.inertia_local[i]);
        ws.composite[i] = body;
        ws.rot_b[i] = rot;
        ws.pos_b[i] = pos;

        let (wp, wdp) = (ws.body_w[p], ws.body_wd[p]);
        let d = pos - pp;
        let mut oa = ws.origin_a[p] + cross::<F>(&wdp, &d) + cross::<F>(&wp, &cross::<F>(&wp, &d));
        let (w, wd);
        if rotational {
            w = axpy::<F>(qd[j], &a, &wp);
            wd = axpy::<F>(qdd[j], &a, &axpy::<F>(qd[j], &cross::<F>(&wp, &a), &wdp));
        } else {
            w = wp;
            wd = wdp;
            oa = axpy::<F>(
                qdd[j],
                &a,
                &axpy::<F>(2.0 * qd[j], &cross::<F>(&wp, &a), &oa),
            );
        }
        ws.body_w[i] = w;
        ws.body_wd[i] = wd;
        ws.origin_a[i] = oa;

        let r = com - pos;
        let com_acc = oa + cross::<F>(&wd, &r) + cross::<F>(&w, &cross::<F>(&w, &r));
        let spin = mv::<F>(&inertia, &wd) + cross::<F>(&w, &mv::<F>(&inertia, &w));
        sums.angular += axpy::<F>(m, &cross::<F>(&com, &com_acc), &spin);
        sums.linear = axpy::<F>(m, &com_acc, &sums.linear);
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_model::{Joint, JointKind, JointLimits};
    use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion};

    #[test]
    fn the_precomputed_rodrigues_terms_give_origin_times_axis_rotation() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        let origin = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.4, -0.2, 1.1),
        );
        let joint = Joint {
            name: "j".into(),
            kind: JointKind::Revolute,
            parent: 0,
            origin,
            axis,
            limits: JointLimits::default(),
            mimics: None,
        };
        let c = crate::workspace::JointConstants::new(&joint);
        for angle in [-2.5, -0.1, 0.0, 0.7, 3.0] {
            let expected =
                origin.rotation.to_rotation_matrix() * Rotation3::from_axis_angle(&axis, angle);
            let (s, co) = f64::sin_cos(angle);
            let got = c.cos_term * co + c.sin_term * s + c.const_term;
            assert!((got - expected.matrix()).norm() < 1e-15);
        }
    }
}
