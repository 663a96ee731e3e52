//! The immutable, validated model: a tree of rigid bodies linked by one-degree-of-freedom
//! joints, rooted at the spacecraft.

use nalgebra::{Isometry3, Unit, Vector3};

use crate::inertia::RigidInertia;

/// Index into [`Model::bodies`]. Body 0 is the spacecraft; body `i ≥ 1` is moved by joint `i-1`.
pub type BodyIndex = usize;
/// Index into [`Model::frames`].
pub type FrameIndex = usize;

/// The spacecraft body.
pub const SPACECRAFT: BodyIndex = 0;

/// A joint's kind. Revolute and continuous joints have the same kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints (q in rad).
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }

    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Validated joint limits; `None` means unlimited. Units: rad or m, per second, per second².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointLimits {
    /// (lower, upper), lower ≤ upper.
    pub position: Option<(f64, f64)>,
    /// > 0
    pub velocity: Option<f64>,
    /// > 0
    pub acceleration: Option<f64>,
    /// > 0 (N·m or N)
    pub effort: Option<f64>,
}

/// A one-degree-of-freedom joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// The body this joint hangs from (always lower than the body it moves).
    pub parent: BodyIndex,
    /// Placement of the moved body's frame in the parent body's frame at q = 0.
    pub origin: Isometry3<f64>,
    /// Unit axis in the moved body's frame (= the joint frame).
    pub axis: Unit<Vector3<f64>>,
    pub limits: JointLimits,
    /// The joint named by a URDF `<mimic>`; this joint is nevertheless independent.
    pub mimics: Option<String>,
}

/// A rigid body: one or more links merged by fixed joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The name of the link that starts this body.
    pub name: String,
    /// Inertia in the body frame.
    pub inertia: RigidInertia,
    /// Links merged into this body through fixed joints, by name.
    pub merged_links: Vec<String>,
}

/// A named frame rigidly attached to a body: every link's frame, and declared frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub name: String,
    pub body: BodyIndex,
    /// Frame in the body frame.
    pub placement: Isometry3<f64>,
}

/// How a model's default end-effector frame was chosen (see `configs/README.md`, "The end
/// effector").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndEffectorChoice {
    /// Named by the model file (`[model] end_effector` in TOML, also in a TOML that mounts a
    /// URDF).
    File,
    /// Named by the loader ([`crate::LoadOptions::end_effector`], `edm model check --ee-frame`);
    /// it overrides the file.
    Option,
    /// The one link (or declared frame) the tool-link convention marks: attached by a fixed
    /// joint and named like a tool (`tool0`, `ee_link`, `*_tcp`, `flange`, `tip`, …).
    Convention,
    /// Several links fit the convention; the one on the longest chain was taken (warned).
    Ambiguous,
    /// Nothing named it and no link fits the convention: the tip of the longest chain (warned).
    LongestChain,
}

impl EndEffectorChoice {
    /// True if the model (or the caller) named the end effector unambiguously; false if the
    /// loader guessed (and warned).
    pub fn is_explicit(self) -> bool {
        matches!(
            self,
            EndEffectorChoice::File | EndEffectorChoice::Option | EndEffectorChoice::Convention
        )
    }

    /// A short name for output (`edm model check`).
    pub fn name(self) -> &'static str {
        match self {
            EndEffectorChoice::File => "model file",
            EndEffectorChoice::Option => "load option",
            EndEffectorChoice::Convention => "tool-link convention",
            EndEffectorChoice::Ambiguous => "several tool links, the longest chain's",
            EndEffectorChoice::LongestChain => "no tool link, the tip of the longest chain",
        }
    }
}

/// A validated spacecraft + arm model (immutable).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) bodies: Vec<Body>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) end_effector: FrameIndex,
    pub(crate) end_effector_choice: EndEffectorChoice,
    /// `subtree_end[i]`: bodies `i..subtree_end[i]` are `i` and its descendants.
    pub(crate) subtree_end: Vec<BodyIndex>,
}

impl Model {
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of joints (degrees of freedom of the arm), `n`.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// Bodies in depth-first order; body 0 is the spacecraft.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// Joints in the model's joint order (the order of `q`); joint `j` moves body `j + 1`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }
    /// The body moved by joint `j`.
    pub fn body_of_joint(&self, j: usize) -> BodyIndex {
        j + 1
    }
    /// The parent body of body `i` (`None` for the spacecraft).
    pub fn parent_body(&self, i: BodyIndex) -> Option<BodyIndex> {
        (i > 0).then(|| self.joints[i - 1].parent)
    }
    /// One past the last body of body `i`'s subtree (bodies are in depth-first order).
    pub fn subtree_end(&self, i: BodyIndex) -> BodyIndex {
        self.subtree_end[i]
    }
    /// True if joint `j` moves body `i` (body `i` is in the subtree of joint `j`'s body).
    pub fn joint_supports(&self, j: usize, i: BodyIndex) -> bool {
        let b = j + 1;
        b <= i && i < self.subtree_end[b]
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }
    /// The default end-effector frame.
    pub fn end_effector(&self) -> FrameIndex {
        self.end_effector
    }
    /// How [`Model::end_effector`] was chosen (named, by convention or guessed).
    pub fn end_effector_choice(&self) -> EndEffectorChoice {
        self.end_effector_choice
    }
    /// A frame by name (every link's name is a frame).
    pub fn frame_index(&self, name: &str) -> Option<FrameIndex> {
        self.frames.iter().position(|f| f.name == name)
    }
    /// A joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    /// True if the system moves in the spacecraft x–y plane: every joint is rotational about
    /// ±z, every joint origin is a rotation about z with no z offset, every body's centre of
    /// mass lies in the spacecraft's z = const plane of the spacecraft's own centre of mass and
    /// no body has xz or yz products of inertia. Then the x and y rows of `Z2` vanish.
    pub fn is_planar_about_z(&self) -> bool {
        let z = Vector3::z();
        let plane_z = self.bodies[SPACECRAFT].inertia.com.z;
        let joints_planar = self.joints.iter().all(|j| {
            j.kind.is_rotational()
                && j.axis.into_inner().cross(&z).norm() < 1e-12
                && ((j.origin.rotation * z) - z).norm() < 1e-12
                && j.origin.translation.vector.z.abs() < 1e-12
        });
        let bodies_planar = self.bodies.iter().all(|b| {
            let i = &b.inertia.inertia_com;
            (b.inertia.com.z - plane_z).abs() < 1e-12
                && i[(0, 2)].abs() < 1e-12
                && i[(1, 2)].abs() < 1e-12
        });
        joints_planar && bodies_planar
    }
}
