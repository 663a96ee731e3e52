//! URDF import.
//!
//! One `roxmltree` pass reads what the model needs from the direct children of `<robot>`:
//! per `<link>` its `<inertial>` (origin, mass, inertia), per `<joint>` its type, parent,
//! child, origin, axis, limit attributes (only those actually given) and mimic. Everything
//! else — `<visual>`, `<collision>`, meshes, `<gazebo>`, `<transmission>`, sensors, plugins,
//! any unknown element — is never looked at, so it cannot stop a load (as in Pinocchio).
//! The XML parser does not recurse, so deep nesting cannot overflow the stack; the pass is
//! linear in the file size (line numbers come from one index of line starts).

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use crate::description::{
    Description, InertialDescription, JointDescription, JointType, LimitsDescription,
    LinkDescription,
};
use crate::error::{Location, ModelError, Problem};
use crate::format_toml::LineIndex;
use crate::geometry::isometry_from_xyz_rpy;
use crate::warning::MAX_LINKS;

pub use crate::urdf_export::to_urdf_string;

/// Parses a URDF document; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Description, ModelError> {
    let syntax = |message: String| ModelError::Syntax {
        file: file.to_owned(),
        message,
    };
    // A cheap upper bound first: a file with far too many links is refused before the XML
    // tree of it is built (most of the load time).
    let link_tags = count_link_tags(text);
    if link_tags > MAX_LINKS {
        return Err(ModelError::Invalid {
            at: Location {
                file: file.to_owned(),
                element: "<robot>".into(),
                line: None,
            },
            problem: Box::new(Problem::TooMany {
                what: "<link> tags",
                count: link_tags,
                limit: MAX_LINKS,
            }),
        });
    }
    let doc = roxmltree::Document::parse(text).map_err(|e| syntax(e.to_string()))?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(syntax(format!(
            "the root element is <{}>, expected <robot>",
            robot.tag_name().name()
        )));
    }
    let lines = LineIndex::new(text);
    let reader = Reader {
        file,
        lines: &lines,
    };
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in robot.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => links.push(reader.link(node)?),
            "joint" => joints.push(reader.joint(node)?),
            _ => {}
        }
    }
    Ok(Description {
        name: robot.attribute("name").unwrap_or_default().to_owned(),
        file: file.to_owned(),
        links,
        joints,
        frames: Vec::new(),
        end_effector: None,
        end_effector_at: None,
    })
}

/// Occurrences of `<link` followed by a space, `>` or `/`: at least the number of links.
fn count_link_tags(text: &str) -> usize {
    text.match_indices("<link")
        .filter(|(i, m)| {
            matches!(
                text.as_bytes().get(i + m.len()),
                Some(b' ' | b'\t' | b'\n' | b'\r' | b'>' | b'/')
            )
        })
        .count()
}

/// Longest attribute value quoted in an error (a hostile file may hold megabytes).
const QUOTE_LIMIT: usize = 60;

struct Reader<'a> {
    file: &'a str,
    lines: &'a LineIndex,
}

impl Reader<'_> {
    fn at(&self, node: Node, kind: &str) -> Location {
        let element = match node.attribute("name") {
            Some(name) => format!("{kind} '{name}'"),
            None => format!("<{kind}> without a name"),
        };
        Location {
            file: self.file.to_owned(),
            element,
            line: Some(self.lines.line_of(node.range().start)),
        }
    }

    fn named(&self, node: Node, kind: &str) -> Result<(String, Location), ModelError> {
        let at = self.at(node, kind);
        match node.attribute("name") {
            Some(name) if !name.is_empty() => Ok((name.to_owned(), at)),
            _ => Err(invalid(&at, Problem::Missing("the name attribute".into()))),
        }
    }

    fn link(&self, node: Node) -> Result<LinkDescription, ModelError> {
        let (name, at) = self.named(node, "link")?;
        let inertial = match child(node, "inertial") {
            None => None,
            Some(inertial) => {
                let (xyz, rpy) = origin(inertial, &at)?;
                let mass = child(inertial, "mass")
                    .ok_or_else(|| invalid(&at, Problem::Missing("<inertial><mass>".into())))?;
                let mass = number(mass, "value", "<mass> value", &at)?;
                let i = child(inertial, "inertia")
                    .ok_or_else(|| invalid(&at, Problem::Missing("<inertial><inertia>".into())))?;
                let mut c = [0.0; 6];
                for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                    .iter()
                    .enumerate()
                {
                    c[k] = number(i, attr, &format!("<inertia> {attr}"), &at)?;
                }
                let [ixx, ixy, ixz, iyy, iyz, izz] = c;
                Some(InertialDescription {
                    mass,
                    origin: isometry_from_xyz_rpy(xyz, rpy),
                    inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
                })
            }
        };
        Ok(LinkDescription { name, at, inertial })
    }

    fn joint(&self, node: Node) -> Result<JointDescription, ModelError> {
        let (name, at) = self.named(node, "joint")?;
        let type_name = node
            .attribute("type")
            .ok_or_else(|| invalid(&at, Problem::Missing("the type attribute".into())))?;
        let joint_type = JointType::from_name(type_name);
        if let JointType::Unknown(t) = joint_type {
            return Err(invalid(&at, Problem::UnknownJointType(t)));
        }
        let link_of = |tag: &str| -> Result<String, ModelError> {
            child(node, tag)
                .and_then(|n| n.attribute("link"))
                .map(str::to_owned)
                .ok_or_else(|| invalid(&at, Problem::Missing(format!("<{tag} link=…>"))))
        };
        let parent = link_of("parent")?;
        let child_link = link_of("child")?;
        let (xyz, rpy) = origin(node, &at)?;
        let axis = match child(node, "axis") {
            Some(a) => triple(a, "xyz", "<axis> xyz", &at)?.unwrap_or([1.0, 0.0, 0.0]),
            None => [1.0, 0.0, 0.0],
        };
        // Position limits mean nothing for continuous joints (urdfdom ignores them too); a
        // velocity or effort of 0 is URDF's way of saying "not given".
        let positional = matches!(joint_type, JointType::Revolute | JointType::Prismatic);
        let mut limits = LimitsDescription::default();
        if let Some(limit) = child(node, "limit") {
            let value = |attr: &str| optional_number(limit, attr, &format!("<limit> {attr}"), &at);
            if positional {
                limits.lower = value("lower")?;
                limits.upper = value("upper")?;
            }
            limits.velocity = value("velocity")?.filter(|v| *v > 0.0);
            limits.effort = value("effort")?.filter(|v| *v > 0.0);
        }
        let mimic = child(node, "mimic")
            .map(|m| {
                m.attribute("joint")
                    .map(str::to_owned)
                    .ok_or_else(|| invalid(&at, Problem::Missing("<mimic joint=…>".into())))
            })
            .transpose()?;
        Ok(JointDescription {
            name,
            at,
            joint_type,
            parent,
            child: child_link,
            origin: isometry_from_xyz_rpy(xyz, rpy),
            axis: Vector3::from(axis),
            limits,
            mimic,
        })
    }
}

fn invalid(at: &Location, problem: Problem) -> ModelError {
    ModelError::Invalid {
        at: at.clone(),
        problem: Box::new(problem),
    }
}

/// The first child element with this tag.
fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// `<origin xyz rpy>` of a node (both default to zero).
fn origin(node: Node, at: &Location) -> Result<([f64; 3], [f64; 3]), ModelError> {
    let Some(o) = child(node, "origin") else {
        return Ok(([0.0; 3], [0.0; 3]));
    };
    let xyz = triple(o, "xyz", "<origin> xyz", at)?.unwrap_or([0.0; 3]);
    let rpy = triple(o, "rpy", "<origin> rpy", at)?.unwrap_or([0.0; 3]);
    Ok((xyz, rpy))
}

fn bad_value(what: &str, value: &str, expected: &str, at: &Location) -> ModelError {
    let mut quoted: String = value.chars().take(QUOTE_LIMIT).collect();
    if quoted.len() < value.len() {
        quoted.push('…');
    }
    invalid(
        at,
        Problem::BadValue {
            what: what.to_owned(),
            value: quoted,
            expected: expected.to_owned(),
        },
    )
}

/// Three whitespace-separated numbers, exactly; `None` if the attribute is absent.
fn triple(
    node: Node,
    attr: &str,
    what: &str,
    at: &Location,
) -> Result<Option<[f64; 3]>, ModelError> {
    let Some(text) = node.attribute(attr) else {
        return Ok(None);
    };
    let mut out = [0.0; 3];
    let mut count = 0;
    for word in text.split_whitespace() {
        if count == 3 {
            return Err(bad_value(what, text, "three numbers (more were given)", at));
        }
        out[count] = word
            .parse()
            .map_err(|_| bad_value(what, text, "three numbers", at))?;
        count += 1;
    }
    if count != 3 {
        return Err(bad_value(what, text, "three numbers", at));
    }
    Ok(Some(out))
}

fn optional_number(
    node: Node,
    attr: &str,
    what: &str,
    at: &Location,
) -> Result<Option<f64>, ModelError> {
    node.attribute(attr)
        .map(|text| {
            text.trim()
                .parse()
                .map_err(|_| bad_value(what, text, "a number", at))
        })
        .transpose()
}

fn number(node: Node, attr: &str, what: &str, at: &Location) -> Result<f64, ModelError> {
    optional_number(node, attr, what, at)?
        .ok_or_else(|| invalid(at, Problem::Missing(what.to_owned())))
}
