//! The unvalidated description both formats parse into; [`crate::build`] turns it into a
//! [`crate::Model`]. Keeping one intermediate form is what makes a TOML model and its URDF
//! twin load to identical models.

use nalgebra::{Isometry3, Matrix3, Vector3};

use crate::error::Location;

/// A link as declared.
#[derive(Debug, Clone)]
pub struct LinkDescription {
    pub name: String,
    pub at: Location,
    /// `None`: no inertial element (a massless link).
    pub inertial: Option<InertialDescription>,
}

/// A link's inertial element: its mass, and its inertia tensor about the centre of mass in the
/// inertial frame placed by `origin` in the link frame (URDF `<inertial>`).
#[derive(Debug, Clone)]
pub struct InertialDescription {
    /// kg
    pub mass: f64,
    /// Inertial frame in the link frame (its origin is the centre of mass).
    pub origin: Isometry3<f64>,
    /// kg·m², about the centre of mass, in the inertial frame's axes; may be non-symmetric as
    /// written (the builder checks).
    pub inertia: Matrix3<f64>,
}

/// Joint types as written in a file; the builder accepts the first four.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    /// Floating, planar, spherical: real joint types the kernel does not support in an arm.
    Unsupported(String),
    /// Anything else.
    Unknown(String),
}

impl JointType {
    /// Maps a type name as written in URDF or TOML.
    pub fn from_name(name: &str) -> JointType {
        match name {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" | "planar" | "spherical" => JointType::Unsupported(name.to_owned()),
            other => JointType::Unknown(other.to_owned()),
        }
    }
}

/// Joint limits as declared; `None` means not given (unlimited).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LimitsDescription {
    /// rad (revolute) or m (prismatic)
    pub lower: Option<f64>,
    /// rad (revolute) or m (prismatic)
    pub upper: Option<f64>,
    /// rad/s or m/s
    pub velocity: Option<f64>,
    /// rad/s² or m/s²
    pub acceleration: Option<f64>,
    /// N·m or N
    pub effort: Option<f64>,
}

/// A joint as declared.
#[derive(Debug, Clone)]
pub struct JointDescription {
    pub name: String,
    pub at: Location,
    pub joint_type: JointType,
    pub parent: String,
    pub child: String,
    /// Child link frame in the parent link frame at q = 0.
    pub origin: Isometry3<f64>,
    /// Axis in the joint (child) frame; not yet normalised.
    pub axis: Vector3<f64>,
    pub limits: LimitsDescription,
    /// The joint this one mimics, if any (loaded as independent, with a warning).
    pub mimic: Option<String>,
}

/// A named frame fixed to a link (tool points, end effectors).
#[derive(Debug, Clone)]
pub struct FrameDescription {
    pub name: String,
    pub at: Location,
    pub link: String,
    /// Frame in the link frame.
    pub placement: Isometry3<f64>,
}

/// A whole model as declared.
#[derive(Debug, Clone)]
pub struct Description {
    pub name: String,
    /// The file it came from (for error messages).
    pub file: String,
    pub links: Vec<LinkDescription>,
    pub joints: Vec<JointDescription>,
    pub frames: Vec<FrameDescription>,
    /// The frame or link named as end effector; `None`: the tip of the longest chain.
    pub end_effector: Option<String>,
    /// Where the end effector was named (for its error).
    pub end_effector_at: Option<Location>,
}
