//! Small geometry helpers shared by the formats and the kernel.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// URDF fixed-axis roll-pitch-yaw (rad) to a rotation: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn rotation_from_rpy(rpy: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// A URDF `<origin xyz rpy>` as an isometry (child frame expressed in the parent frame).
pub fn isometry_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&rotation_from_rpy(rpy)),
    )
}

/// The cross-product matrix: `skew(a) * b == a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_the_urdf_convention() {
        let (r, p, y) = (0.3, -0.7, 1.1);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        let got = rotation_from_rpy([r, p, y]);
        assert!((got.matrix() - expected.matrix()).norm() < 1e-15);
    }

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(0.2, -1.0, 3.0);
        let b = Vector3::new(-0.5, 0.25, 2.0);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
