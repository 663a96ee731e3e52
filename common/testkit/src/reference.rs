//! A naive, independent reference: body poses by composing `Isometry3`s, body velocities as
//! explicit sums over the joints that move each body, then momentum and kinetic energy summed
//! body by body. O(n²) and written for obviousness, not speed; it shares no code with the
//! kernel (only the validated model's data).

use edm_model::{JointKind, Model};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

/// Each body's frame in the spacecraft frame.
pub fn body_poses(model: &Model, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut poses = vec![Isometry3::identity(); model.bodies().len()];
    for (j, joint) in model.joints().iter().enumerate() {
        let motion = match joint.kind {
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(joint.axis.into_inner() * q[j]),
                UnitQuaternion::identity(),
            ),
            _ => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&joint.axis, q[j]),
            ),
        };
        poses[j + 1] = poses[joint.parent] * joint.origin * motion;
    }
    poses
}

/// Per body: centre of mass (m), linear velocity of the centre of mass (m/s), angular
/// velocity (rad/s), inertia about the centre of mass (kg·m²), all in spacecraft axes, for a
/// spacecraft twist `(v, w)` at its frame origin and joint rates `qd`.
#[derive(Debug, Clone)]
pub struct BodyMotion {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

pub fn body_motions(
    model: &Model,
    q: &[f64],
    v: &Vector3<f64>,
    w: &Vector3<f64>,
    qd: &[f64],
) -> Vec<BodyMotion> {
    let poses = body_poses(model, q);
    model
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, body)| {
            let pose = poses[i];
            let com = (pose * Point3::from(body.inertia.com)).coords;
            let rot = pose.rotation.to_rotation_matrix();
            let mut com_velocity = v + w.cross(&com);
            let mut angular_velocity = *w;
            for (j, joint) in model.joints().iter().enumerate() {
                if !model.joint_supports(j, i) {
                    continue;
                }
                let joint_pose = poses[j + 1];
                let axis = joint_pose.rotation * joint.axis.into_inner();
                match joint.kind {
                    JointKind::Prismatic => com_velocity += axis * qd[j],
                    _ => {
                        let through = joint_pose.translation.vector;
                        com_velocity += axis.cross(&(com - through)) * qd[j];
                        angular_velocity += axis * qd[j];
                    }
                }
            }
            BodyMotion {
                mass: body.inertia.mass,
                com,
                com_velocity,
                angular_velocity,
                inertia: rot.matrix() * body.inertia.inertia_com * rot.matrix().transpose(),
            }
        })
        .collect()
}

/// Linear momentum (kg·m/s) and angular momentum about the spacecraft frame origin (N·m·s),
/// spacecraft axes; and the scale `Σ |mᵢ vᵢ| + Σ |Iᵢ ωᵢ| + Σ |cᵢ × mᵢ vᵢ|` against which a
/// cancellation to zero is judged.
pub fn momentum(motions: &[BodyMotion]) -> (Vector3<f64>, Vector3<f64>, f64) {
    let mut p = Vector3::zeros();
    let mut l = Vector3::zeros();
    let mut scale = 0.0;
    for b in motions {
        let pb = b.com_velocity * b.mass;
        let spin = b.inertia * b.angular_velocity;
        let orbit = b.com.cross(&pb);
        p += pb;
        l += spin + orbit;
        scale += pb.norm() + spin.norm() + orbit.norm();
    }
    (p, l, scale)
}

/// Kinetic energy (J).
pub fn kinetic_energy(motions: &[BodyMotion]) -> f64 {
    motions
        .iter()
        .map(|b| {
            0.5 * b.mass * b.com_velocity.norm_squared()
                + 0.5 * b.angular_velocity.dot(&(b.inertia * b.angular_velocity))
        })
        .sum()
}

/// Linear and angular velocity (spacecraft axes) of a point fixed to `body` at `point` (body
/// frame), for a spacecraft twist `(v, w)` at its origin and joint rates `qd`.
pub fn point_velocity(
    model: &Model,
    q: &[f64],
    v: &Vector3<f64>,
    w: &Vector3<f64>,
    qd: &[f64],
    body: usize,
    point: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let poses = body_poses(model, q);
    let p = (poses[body] * Point3::from(*point)).coords;
    let mut lin = v + w.cross(&p);
    let mut ang = *w;
    for (j, joint) in model.joints().iter().enumerate() {
        if !model.joint_supports(j, body) {
            continue;
        }
        let joint_pose = poses[j + 1];
        let axis = joint_pose.rotation * joint.axis.into_inner();
        match joint.kind {
            JointKind::Prismatic => lin += axis * qd[j],
            _ => {
                lin += axis.cross(&(p - joint_pose.translation.vector)) * qd[j];
                ang += axis * qd[j];
            }
        }
    }
    (lin, ang)
}
