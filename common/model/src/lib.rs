//! Spacecraft + arm models for the Enhanced Disturbance Map.
//!
//! A model is a kinematic tree whose root link is the spacecraft (a free-floating base is
//! implied). It is described in the native TOML format (`configs/README.md`) or in URDF, goes
//! through one validating builder ([`build::build_model`]) and ends up as an immutable
//! [`Model`]: a model that loads is valid, so the dynamics kernel never has to re-check it.
//!
//! Conventions (shared with every crate, see `DESIGN.md` §2): SI units, angles in radians;
//! joint geometry follows URDF (`x_parent = R(origin)·Rot(axis, q)·x_child + p(origin)`);
//! inertia tensors are about the centre of mass; fixed joints are merged into their parent.

pub mod build;
pub mod builtin;
pub mod description;
pub mod error;
pub mod format_toml;
pub mod format_urdf;
pub mod geometry;
pub mod inertia;
pub mod model;

use std::path::Path;

pub use build::{BuildOutput, ModelWarning};
pub use error::{ModelError, Problem};
pub use inertia::RigidInertia;
pub use model::{Body, BodyIndex, Frame, FrameIndex, Joint, JointKind, JointLimits, Model};

/// Loads and validates a model file; the format is chosen by the extension (`.toml`, `.urdf`).
///
/// Warnings (for example a `<mimic>` joint loaded as an independent joint) are returned
/// beside the model for the caller to report; the library itself does not log.
pub fn load_model(path: impl AsRef<Path>) -> Result<BuildOutput, ModelError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let file = path.display().to_string();
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => build::build_model(&format_toml::parse_file(&text, path)?),
        Some("urdf") | Some("xml") => load_urdf_str(&text, &file),
        _ => Err(ModelError::UnknownFormat { path: file }),
    }
}

/// Parses and validates a model in the native TOML format; `file` names it in errors.
pub fn load_toml_str(text: &str, file: &str) -> Result<BuildOutput, ModelError> {
    let description = format_toml::parse(text, file)?;
    build::build_model(&description)
}

/// Parses and validates a URDF model; `file` names it in errors.
pub fn load_urdf_str(text: &str, file: &str) -> Result<BuildOutput, ModelError> {
    let description = format_urdf::parse(text, file)?;
    build::build_model(&description)
}
