//! URDF import.
//!
//! The values (origins, inertials, axes, limits, mimic) come from `urdf-rs`. A light
//! `roxmltree` pass over the same text finds what `urdf-rs` does not keep: the line of each
//! element (so errors can point at it), the joint type exactly as written (so an unknown type
//! is reported with its joint instead of as a serde message), whether a link has an
//! `<inertial>` at all, and which limit attributes were actually given.
//! `<visual>`, `<collision>`, meshes, `<gazebo>` and `<transmission>` are ignored.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use crate::description::{
    Description, InertialDescription, JointDescription, JointType, LimitsDescription,
    LinkDescription,
};
use crate::error::{Location, ModelError};
use crate::geometry::isometry_from_xyz_rpy;

/// What the structural pass learns about one element.
#[derive(Debug, Default)]
struct ElementFacts {
    line: usize,
    type_name: String,
    has_inertial: bool,
    limit_attributes: Vec<String>,
}

/// Parses a URDF document; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Description, ModelError> {
    let syntax = |message: String| ModelError::Syntax {
        file: file.to_owned(),
        message,
    };
    let (robot_name, links_facts, joints_facts) = scan_structure(text).map_err(syntax)?;

    // Unknown joint types first: urdf-rs would reject them with a message that names no joint.
    for (name, facts) in &joints_facts {
        if let JointType::Unknown(t) = JointType::from_name(&facts.type_name) {
            return Err(ModelError::Invalid {
                at: location(file, "joint", name, facts.line),
                problem: Box::new(crate::error::Problem::UnknownJointType(t)),
            });
        }
    }

    let robot = urdf_rs::read_from_string(text).map_err(|e| syntax(e.to_string()))?;
    let fact = |map: &HashMap<String, ElementFacts>, name: &str| map.get(name).map(|f| f.line);

    let links = robot
        .links
        .iter()
        .map(|l| {
            let has_inertial = links_facts.get(&l.name).is_some_and(|f| f.has_inertial);
            let i = &l.inertial.inertia;
            LinkDescription {
                name: l.name.clone(),
                at: Location {
                    file: file.to_owned(),
                    element: format!("link '{}'", l.name),
                    line: fact(&links_facts, &l.name),
                },
                inertial: has_inertial.then(|| InertialDescription {
                    mass: l.inertial.mass.value,
                    origin: isometry_from_xyz_rpy(l.inertial.origin.xyz.0, l.inertial.origin.rpy.0),
                    inertia: Matrix3::new(
                        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
                    ),
                }),
            }
        })
        .collect();

    let joints = robot
        .joints
        .iter()
        .map(|j| {
            let facts = joints_facts.get(&j.name);
            let given =
                |attr: &str| facts.is_some_and(|f| f.limit_attributes.iter().any(|a| a == attr));
            let type_name = facts.map(|f| f.type_name.clone()).unwrap_or_default();
            let joint_type = JointType::from_name(&type_name);
            // Position limits mean nothing for continuous joints (urdfdom ignores them too).
            let positional = matches!(joint_type, JointType::Revolute | JointType::Prismatic);
            let positive = |attr: &str, v: f64| (given(attr) && v > 0.0).then_some(v);
            JointDescription {
                name: j.name.clone(),
                at: Location {
                    file: file.to_owned(),
                    element: format!("joint '{}'", j.name),
                    line: facts.map(|f| f.line),
                },
                joint_type,
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin: isometry_from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0),
                axis: Vector3::from(j.axis.xyz.0),
                limits: LimitsDescription {
                    lower: (positional && given("lower")).then_some(j.limit.lower),
                    upper: (positional && given("upper")).then_some(j.limit.upper),
                    velocity: positive("velocity", j.limit.velocity),
                    acceleration: positive("acceleration", j.limit.acceleration),
                    effort: positive("effort", j.limit.effort),
                },
                mimic: j.mimic.as_ref().map(|m| m.joint.clone()),
            }
        })
        .collect();

    Ok(Description {
        name: robot_name,
        file: file.to_owned(),
        links,
        joints,
        frames: Vec::new(),
        end_effector: None,
        end_effector_at: None,
    })
}

fn location(file: &str, kind: &str, name: &str, line: usize) -> Location {
    Location {
        file: file.to_owned(),
        element: format!("{kind} '{name}'"),
        line: Some(line),
    }
}

type Facts = HashMap<String, ElementFacts>;

/// The structural pass: robot name, and per link / joint the facts urdf-rs does not keep.
/// Only direct children of `<robot>` count (a `<gazebo>` block may contain `<joint>` tags).
fn scan_structure(text: &str) -> Result<(String, Facts, Facts), String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| e.to_string())?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(format!(
            "the root element is <{}>, expected <robot>",
            robot.tag_name().name()
        ));
    }
    let mut links = Facts::new();
    let mut joints = Facts::new();
    for node in robot.children().filter(|n| n.is_element()) {
        let line = doc.text_pos_at(node.range().start).row as usize;
        let name = node.attribute("name").unwrap_or_default().to_owned();
        match node.tag_name().name() {
            "link" => {
                let has_inertial = node
                    .children()
                    .any(|c| c.is_element() && c.tag_name().name() == "inertial");
                links.entry(name).or_insert(ElementFacts {
                    line,
                    has_inertial,
                    ..ElementFacts::default()
                });
            }
            "joint" => {
                let limit_attributes = node
                    .children()
                    .find(|c| c.is_element() && c.tag_name().name() == "limit")
                    .map(|l| l.attributes().map(|a| a.name().to_owned()).collect())
                    .unwrap_or_default();
                joints.entry(name).or_insert(ElementFacts {
                    line,
                    type_name: node.attribute("type").unwrap_or_default().to_owned(),
                    has_inertial: false,
                    limit_attributes,
                });
            }
            _ => {}
        }
    }
    let name = robot.attribute("name").unwrap_or_default().to_owned();
    Ok((name, links, joints))
}

/// Writes a description as URDF (the native TOML format's twin). Declared frames become
/// massless links on fixed joints, as URDF has no other way to name a frame.
pub fn to_urdf_string(d: &Description) -> String {
    use std::fmt::Write;
    fn xyz_rpy(iso: &nalgebra::Isometry3<f64>) -> String {
        let t = iso.translation.vector;
        let (r, p, y) = iso.rotation.euler_angles();
        format!(
            "xyz=\"{:?} {:?} {:?}\" rpy=\"{:?} {:?} {:?}\"",
            t.x + 0.0,
            t.y + 0.0,
            t.z + 0.0,
            r + 0.0,
            p + 0.0,
            y + 0.0
        )
    }
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Generated from {} by `edm model export`. -->",
        d.file
    );
    let _ = writeln!(s, "<robot name=\"{}\">", d.name);
    for l in &d.links {
        let _ = writeln!(s, "  <link name=\"{}\">", l.name);
        if let Some(i) = &l.inertial {
            let m = &i.inertia;
            let _ = writeln!(s, "    <inertial>");
            let _ = writeln!(s, "      <origin {}/>", xyz_rpy(&i.origin));
            let _ = writeln!(s, "      <mass value=\"{:?}\"/>", i.mass);
            let _ = writeln!(
                s,
                "      <inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/>",
                m[(0, 0)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 1)],
                m[(1, 2)],
                m[(2, 2)]
            );
            let _ = writeln!(s, "    </inertial>");
        }
        let _ = writeln!(s, "  </link>");
    }
    for f in &d.frames {
        let _ = writeln!(s, "  <link name=\"{}\"/>", f.name);
    }
    for j in &d.joints {
        let type_name = match &j.joint_type {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Unsupported(t) | JointType::Unknown(t) => t.as_str(),
        };
        let _ = writeln!(s, "  <joint name=\"{}\" type=\"{}\">", j.name, type_name);
        let _ = writeln!(s, "    <parent link=\"{}\"/>", j.parent);
        let _ = writeln!(s, "    <child link=\"{}\"/>", j.child);
        let _ = writeln!(s, "    <origin {}/>", xyz_rpy(&j.origin));
        if j.joint_type != JointType::Fixed {
            let _ = writeln!(
                s,
                "    <axis xyz=\"{:?} {:?} {:?}\"/>",
                j.axis.x, j.axis.y, j.axis.z
            );
            let l = &j.limits;
            let mut attrs = Vec::new();
            for (name, value) in [
                ("lower", l.lower),
                ("upper", l.upper),
                ("velocity", l.velocity),
                ("effort", l.effort),
            ] {
                if let Some(v) = value {
                    attrs.push(format!("{name}=\"{v:?}\""));
                }
            }
            if !attrs.is_empty() {
                let _ = writeln!(s, "    <limit {}/>", attrs.join(" "));
            }
            if let Some(m) = &j.mimic {
                let _ = writeln!(s, "    <mimic joint=\"{m}\"/>");
            }
        }
        let _ = writeln!(s, "  </joint>");
    }
    for f in &d.frames {
        let _ = writeln!(s, "  <joint name=\"{}_frame\" type=\"fixed\">", f.name);
        let _ = writeln!(s, "    <parent link=\"{}\"/>", f.link);
        let _ = writeln!(s, "    <child link=\"{}\"/>", f.name);
        let _ = writeln!(s, "    <origin {}/>", xyz_rpy(&f.placement));
        let _ = writeln!(s, "  </joint>");
    }
    let _ = writeln!(s, "</robot>");
    s
}
