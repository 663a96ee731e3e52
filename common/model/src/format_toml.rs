//! The native TOML model format (documented in `configs/README.md`).
//!
//! Every key carries its unit; unknown keys are errors (a typo must not silently drop a
//! value). The file is parsed into a [`Description`] and validated by [`crate::build`].

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use toml::Spanned;

use crate::description::{
    Description, FrameDescription, InertialDescription, JointDescription, JointType,
    LimitsDescription, LinkDescription,
};
use crate::error::{Location, ModelError};
use crate::geometry::isometry_from_xyz_rpy;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileToml {
    model: ModelToml,
    #[serde(default, rename = "link")]
    links: Vec<LinkToml>,
    #[serde(default, rename = "joint")]
    joints: Vec<JointToml>,
    #[serde(default, rename = "frame")]
    frames: Vec<FrameToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelToml {
    name: String,
    /// Free text: sources and assumptions.
    #[serde(default)]
    #[allow(dead_code)]
    notes: Option<String>,
    #[serde(default)]
    end_effector: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkToml {
    name: Spanned<String>,
    /// Absent (with no inertia): a massless link.
    mass_kg: Option<f64>,
    #[serde(default)]
    com_m: [f64; 3],
    #[serde(default)]
    inertia_kg_m2: Option<InertiaToml>,
    /// Axes of the inertia tensor relative to the link frame.
    #[serde(default)]
    inertia_rpy_rad: [f64; 3],
}

/// Either the six independent components or the full matrix (checked for symmetry).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum InertiaToml {
    Components(InertiaComponents),
    Matrix([[f64; 3]; 3]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InertiaComponents {
    xx: f64,
    yy: f64,
    zz: f64,
    #[serde(default)]
    xy: f64,
    #[serde(default)]
    xz: f64,
    #[serde(default)]
    yz: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointToml {
    name: Spanned<String>,
    #[serde(rename = "type")]
    joint_type: String,
    parent: String,
    child: String,
    #[serde(default)]
    origin_xyz_m: [f64; 3],
    #[serde(default)]
    origin_rpy_rad: [f64; 3],
    #[serde(default = "default_axis")]
    axis: [f64; 3],
    /// rad or m
    position_min: Option<f64>,
    /// rad or m
    position_max: Option<f64>,
    /// rad/s or m/s
    velocity_max: Option<f64>,
    /// rad/s² or m/s²
    acceleration_max: Option<f64>,
    /// N·m or N
    effort_max: Option<f64>,
    mimic: Option<String>,
}

fn default_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameToml {
    name: Spanned<String>,
    link: String,
    #[serde(default)]
    xyz_m: [f64; 3],
    #[serde(default)]
    rpy_rad: [f64; 3],
}

/// Parses a TOML model; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Description, ModelError> {
    let parsed: FileToml = toml::from_str(text).map_err(|e| ModelError::Syntax {
        file: file.to_owned(),
        message: e.to_string(),
    })?;
    let lines = LineIndex::new(text);
    let at = |kind: &str, name: &Spanned<String>| Location {
        file: file.to_owned(),
        element: format!("{kind} '{}'", name.get_ref()),
        line: Some(lines.line_of(name.span().start)),
    };

    let links = parsed
        .links
        .iter()
        .map(|l| LinkDescription {
            name: l.name.get_ref().clone(),
            at: at("link", &l.name),
            inertial: (l.mass_kg.is_some() || l.inertia_kg_m2.is_some()).then(|| {
                InertialDescription {
                    mass: l.mass_kg.unwrap_or(0.0),
                    origin: isometry_from_xyz_rpy(l.com_m, l.inertia_rpy_rad),
                    inertia: match &l.inertia_kg_m2 {
                        None => Matrix3::zeros(),
                        Some(InertiaToml::Components(c)) => {
                            Matrix3::new(c.xx, c.xy, c.xz, c.xy, c.yy, c.yz, c.xz, c.yz, c.zz)
                        }
                        Some(InertiaToml::Matrix(m)) => Matrix3::from_fn(|r, c| m[r][c]),
                    },
                }
            }),
        })
        .collect();

    let joints = parsed
        .joints
        .iter()
        .map(|j| JointDescription {
            name: j.name.get_ref().clone(),
            at: at("joint", &j.name),
            joint_type: JointType::from_name(&j.joint_type),
            parent: j.parent.clone(),
            child: j.child.clone(),
            origin: isometry_from_xyz_rpy(j.origin_xyz_m, j.origin_rpy_rad),
            axis: Vector3::from(j.axis),
            limits: LimitsDescription {
                lower: j.position_min,
                upper: j.position_max,
                velocity: j.velocity_max,
                acceleration: j.acceleration_max,
                effort: j.effort_max,
            },
            mimic: j.mimic.clone(),
        })
        .collect();

    let frames = parsed
        .frames
        .iter()
        .map(|f| FrameDescription {
            name: f.name.get_ref().clone(),
            at: at("frame", &f.name),
            link: f.link.clone(),
            placement: isometry_from_xyz_rpy(f.xyz_m, f.rpy_rad),
        })
        .collect();

    Ok(Description {
        name: parsed.model.name,
        file: file.to_owned(),
        links,
        joints,
        frames,
        end_effector_at: parsed
            .model
            .end_effector
            .as_ref()
            .map(|e| at("end_effector", e)),
        end_effector: parsed.model.end_effector.map(|e| e.into_inner()),
    })
}

/// Byte offset → 1-based line number.
pub(crate) struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub(crate) fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }
    pub(crate) fn line_of(&self, offset: usize) -> usize {
        match self.starts.binary_search(&offset) {
            Ok(i) => i + 1,
            Err(i) => i,
        }
    }
}
