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
mod checks;
pub mod description;
pub mod error;
pub mod format_toml;
pub mod format_urdf;
pub mod geometry;
pub mod inertia;
pub mod model;
mod urdf_export;
pub mod warning;

use std::path::Path;

pub use build::BuildOutput;
pub use error::{ModelError, Problem};
pub use inertia::RigidInertia;
pub use model::{
    Body, BodyIndex, EndEffectorChoice, Frame, FrameIndex, Joint, JointKind, JointLimits, Model,
};
pub use warning::{LoadOptions, MAX_LINKS, MAX_MOVABLE_JOINTS, ModelWarning};

/// Largest model file read (bytes): far above any real robot description (tens of kB to a
/// few MB), far below what would exhaust memory.
pub const MAX_MODEL_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Loads and validates a model file; the format is chosen by the extension (`.toml`, `.urdf`).
///
/// Warnings (for example a `<mimic>` joint loaded as an independent joint) are returned
/// beside the model for the caller to report; the library itself does not log.
pub fn load_model(path: impl AsRef<Path>) -> Result<BuildOutput, ModelError> {
    load_model_with(path, &LoadOptions::default())
}

/// [`load_model`] with explicit options (what to do with impossible inertias).
pub fn load_model_with(
    path: impl AsRef<Path>,
    options: &LoadOptions,
) -> Result<BuildOutput, ModelError> {
    let path = path.as_ref();
    let text = read_model_file(path)?;
    let file = path.display().to_string();
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => build::build_model_with(&format_toml::parse_file(&text, path)?, options),
        Some("urdf") | Some("xml") => {
            build::build_model_with(&format_urdf::parse(&text, &file)?, options)
        }
        _ => Err(ModelError::UnknownFormat { path: file }),
    }
}

/// Reads a model file, refusing one larger than [`MAX_MODEL_FILE_BYTES`] before reading it.
pub(crate) fn read_model_file(path: &Path) -> Result<String, ModelError> {
    let io = |source| ModelError::Io {
        path: path.display().to_string(),
        source,
    };
    let bytes = std::fs::metadata(path).map_err(io)?.len();
    if bytes > MAX_MODEL_FILE_BYTES {
        return Err(ModelError::TooLarge {
            path: path.display().to_string(),
            bytes,
            limit: MAX_MODEL_FILE_BYTES,
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

/// Parses and validates a model in the native TOML format; `file` names it in errors.
pub fn load_toml_str(text: &str, file: &str) -> Result<BuildOutput, ModelError> {
    let description = format_toml::parse(text, file)?;
    build::build_model(&description)
}

/// Parses and validates a URDF model; `file` names it in errors.
pub fn load_urdf_str(text: &str, file: &str) -> Result<BuildOutput, ModelError> {
    load_urdf_str_with(text, file, &LoadOptions::default())
}

/// [`load_urdf_str`] with explicit options.
pub fn load_urdf_str_with(
    text: &str,
    file: &str,
    options: &LoadOptions,
) -> Result<BuildOutput, ModelError> {
    let description = format_urdf::parse(text, file)?;
    build::build_model_with(&description, options)
}
