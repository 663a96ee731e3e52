//! The spacecraft's pose in inertial space.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use serde::Serialize;

/// Pose of the spacecraft body frame in inertial space: `x_n = position_n + attitude · x_b`.
/// Positions in m; `attitude` rotates body axes into inertial axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacecraftPose {
    pub position_n: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
}

impl Default for SpacecraftPose {
    /// At the inertial origin, body axes = inertial axes.
    fn default() -> Self {
        SpacecraftPose {
            position_n: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
        }
    }
}

/// A planar pose for reports: position (m) and rotation about z (rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanarPose {
    pub x_m: f64,
    pub y_m: f64,
    pub yaw_rad: f64,
}

impl SpacecraftPose {
    /// A planar pose: at `(x, y, 0)` m, rotated by `yaw` rad about the inertial z axis.
    pub fn planar(x: f64, y: f64, yaw: f64) -> SpacecraftPose {
        SpacecraftPose {
            position_n: Vector3::new(x, y, 0.0),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        }
    }
    /// A body-frame point in inertial space.
    pub fn to_inertial(&self, p_b: &Vector3<f64>) -> Vector3<f64> {
        self.position_n + self.attitude * p_b
    }
    /// An inertial point in the body frame.
    pub fn to_body(&self, p_n: &Vector3<f64>) -> Vector3<f64> {
        self.attitude.inverse() * (p_n - self.position_n)
    }
    /// This pose rotated by `angle` rad about the inertial z axis through `pivot_n`.
    pub fn rotated_about_z(&self, pivot_n: &Vector3<f64>, angle: f64) -> SpacecraftPose {
        let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        SpacecraftPose {
            position_n: pivot_n + r * (self.position_n - pivot_n),
            attitude: r * self.attitude,
        }
    }
    /// Position and rotation about z (the attitude's yaw).
    pub fn planar_report(&self) -> PlanarPose {
        let r: Rotation3<f64> = self.attitude.to_rotation_matrix();
        PlanarPose {
            x_m: self.position_n.x,
            y_m: self.position_n.y,
            yaw_rad: r[(1, 0)].atan2(r[(0, 0)]),
        }
    }
}
