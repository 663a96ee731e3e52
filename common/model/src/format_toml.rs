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
use crate::error::{Location, ModelError, Problem};
use crate::geometry::isometry_from_xyz_rpy;
use std::path::{Path, PathBuf};

/// Exactly three numbers: serde's `[f64; 3]` would silently drop a fourth.
#[derive(Debug, Clone, Copy, Default)]
struct Three([f64; 3]);

impl<'de> Deserialize<'de> for Three {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        <[f64; 3]>::try_from(v.as_slice())
            .map(Three)
            .map_err(|_| serde::de::Error::custom(format!("expected 3 numbers, found {}", v.len())))
    }
}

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
    #[serde(default, rename = "mount")]
    mounts: Vec<MountToml>,
}

/// A URDF robot mounted on a link of this model by a fixed joint (real arms on a spacecraft).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MountToml {
    /// Path to the URDF file, relative to this TOML file.
    urdf: Spanned<String>,
    /// The link the robot's root link is fixed to.
    parent: String,
    #[serde(default)]
    origin_xyz_m: Three,
    #[serde(default)]
    origin_rpy_rad: Three,
    /// Prepended to every link and joint name of the mounted robot (to mount two copies).
    #[serde(default)]
    name_prefix: String,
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
    com_m: Three,
    #[serde(default)]
    inertia_kg_m2: Option<InertiaToml>,
    /// Axes of the inertia tensor relative to the link frame.
    #[serde(default)]
    inertia_rpy_rad: Three,
}

/// Either the six independent components or the full 3×3 matrix (checked for symmetry).
#[derive(Debug)]
enum InertiaToml {
    Components(InertiaComponents),
    Matrix([[f64; 3]; 3]),
}

impl<'de> Deserialize<'de> for InertiaToml {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let value = toml::Value::deserialize(d)?;
        match value {
            toml::Value::Table(_) => value
                .try_into::<InertiaComponents>()
                .map(InertiaToml::Components)
                .map_err(D::Error::custom),
            toml::Value::Array(rows) => {
                let wrong = || {
                    D::Error::custom(
                        "expected { xx, yy, zz [, xy, xz, yz] } or a 3×3 matrix [[…], […], […]]",
                    )
                };
                let rows: Vec<Vec<f64>> = rows
                    .into_iter()
                    .map(|r| r.try_into::<Vec<f64>>().map_err(|_| wrong()))
                    .collect::<Result<_, _>>()?;
                if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
                    return Err(wrong());
                }
                Ok(InertiaToml::Matrix(std::array::from_fn(|r| {
                    std::array::from_fn(|c| rows[r][c])
                })))
            }
            _ => Err(D::Error::custom(
                "expected { xx, yy, zz [, xy, xz, yz] } or a 3×3 matrix [[…], […], […]]",
            )),
        }
    }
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
    origin_xyz_m: Three,
    #[serde(default)]
    origin_rpy_rad: Three,
    #[serde(default = "default_axis")]
    axis: Three,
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

fn default_axis() -> Three {
    Three([1.0, 0.0, 0.0])
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameToml {
    name: Spanned<String>,
    link: String,
    #[serde(default)]
    xyz_m: Three,
    #[serde(default)]
    rpy_rad: Three,
}

/// Parses a TOML model; `file` names it in errors. `[[mount]]` URDF paths must then be
/// absolute; [`parse_file`] resolves them relative to the file.
pub fn parse(text: &str, file: &str) -> Result<Description, ModelError> {
    parse_with_base(text, file, None)
}

/// Parses a TOML model read from `path`: relative `[[mount]]` paths are relative to it.
pub fn parse_file(text: &str, path: &Path) -> Result<Description, ModelError> {
    parse_with_base(text, &path.display().to_string(), path.parent())
}

fn parse_with_base(text: &str, file: &str, base: Option<&Path>) -> Result<Description, ModelError> {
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
                    origin: isometry_from_xyz_rpy(l.com_m.0, l.inertia_rpy_rad.0),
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
            origin: isometry_from_xyz_rpy(j.origin_xyz_m.0, j.origin_rpy_rad.0),
            axis: Vector3::from(j.axis.0),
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
            placement: isometry_from_xyz_rpy(f.xyz_m.0, f.rpy_rad.0),
        })
        .collect();

    let mut links: Vec<LinkDescription> = links;
    let mut joints: Vec<JointDescription> = joints;
    for mount in &parsed.mounts {
        let at = at("mount", &mount.urdf);
        let (robot_links, robot_joints) = mounted_robot(mount, base, &at)?;
        links.extend(robot_links);
        joints.extend(robot_joints);
    }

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

/// Reads a mounted URDF and returns its links and joints (names prefixed) plus the fixed
/// mount joint from `parent` to its root link.
fn mounted_robot(
    mount: &MountToml,
    base: Option<&Path>,
    at: &Location,
) -> Result<(Vec<LinkDescription>, Vec<JointDescription>), ModelError> {
    let given = Path::new(mount.urdf.get_ref());
    let path: PathBuf = match (given.is_absolute(), base) {
        (true, _) => given.to_path_buf(),
        (false, Some(base)) => base.join(given),
        (false, None) => {
            return Err(ModelError::Invalid {
                at: at.clone(),
                problem: Box::new(Problem::RelativeMountPath(mount.urdf.get_ref().clone())),
            });
        }
    };
    let text = crate::read_model_file(&path)?;
    let robot = crate::format_urdf::parse(&text, &path.display().to_string())?;
    let children: std::collections::HashSet<&str> =
        robot.joints.iter().map(|j| j.child.as_str()).collect();
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !children.contains(l))
        .collect();
    let [root] = roots.as_slice() else {
        return Err(ModelError::Invalid {
            at: at.clone(),
            problem: Box::new(Problem::SeveralRoots(
                roots.iter().map(|r| r.to_string()).collect(),
            )),
        });
    };
    let prefix = &mount.name_prefix;
    let mount_joint = JointDescription {
        name: format!("{prefix}{root}_mount"),
        at: at.clone(),
        joint_type: JointType::Fixed,
        parent: mount.parent.clone(),
        child: format!("{prefix}{root}"),
        origin: isometry_from_xyz_rpy(mount.origin_xyz_m.0, mount.origin_rpy_rad.0),
        axis: Vector3::x(),
        limits: LimitsDescription::default(),
        mimic: None,
    };
    let links = robot
        .links
        .into_iter()
        .map(|mut l| {
            l.name = format!("{prefix}{}", l.name);
            l
        })
        .collect();
    let mut joints: Vec<JointDescription> = robot
        .joints
        .into_iter()
        .map(|mut j| {
            j.name = format!("{prefix}{}", j.name);
            j.parent = format!("{prefix}{}", j.parent);
            j.child = format!("{prefix}{}", j.child);
            j.mimic = j.mimic.map(|m| format!("{prefix}{m}"));
            j
        })
        .collect();
    joints.insert(0, mount_joint);
    Ok((links, joints))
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
