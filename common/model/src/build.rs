//! Description → validated [`Model`]: checks every rule, merges fixed joints into their
//! parent body, orders bodies depth-first from the spacecraft.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Unit};

use crate::description::{Description, JointDescription, JointType, LinkDescription};
use crate::error::{Location, ModelError, Problem};
use crate::inertia::{RigidInertia, check_rigid_body, is_positive_definite};
use crate::model::{Body, Frame, Joint, JointKind, JointLimits, Model, SPACECRAFT};

/// A validated model and what the caller should tell the user about it.
#[derive(Debug, Clone)]
pub struct BuildOutput {
    pub model: Model,
    pub warnings: Vec<ModelWarning>,
}

/// Things that load but deserve a word.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelWarning {
    /// A `<mimic>` joint is loaded as an independent joint (as Pinocchio does by default).
    MimicLoadedAsIndependent { at: Location, mimics: String },
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelWarning::MimicLoadedAsIndependent { at, mimics } => write!(
                f,
                "{at}: mimics joint '{mimics}'; loaded as an independent joint (command it \
                 yourself, or the disturbance of its motion is not accounted for)"
            ),
        }
    }
}

fn invalid(at: &Location, problem: Problem) -> ModelError {
    ModelError::Invalid {
        at: at.clone(),
        problem: Box::new(problem),
    }
}

/// Where a link's frame sits: in which body, and where in that body's frame.
#[derive(Debug, Clone, Copy)]
struct Placed {
    body: usize,
    placement: Isometry3<f64>,
}

/// Validates a description and builds the model.
pub fn build_model(d: &Description) -> Result<BuildOutput, ModelError> {
    let model_at = Location {
        file: d.file.clone(),
        element: format!("model '{}'", d.name),
        line: None,
    };
    if d.links.is_empty() {
        return Err(invalid(&model_at, Problem::Empty));
    }

    let link_index = index_unique(d.links.iter().map(|l| (&l.name, &l.at)))?;
    index_unique(d.joints.iter().map(|j| (&j.name, &j.at)))?;
    {
        // Frame names share one namespace with link names.
        let names = d
            .links
            .iter()
            .map(|l| (&l.name, &l.at))
            .chain(d.frames.iter().map(|f| (&f.name, &f.at)));
        index_unique(names)?;
    }

    let parent_joint = check_tree_edges(d, &link_index)?;
    let root = find_root(d, &parent_joint)?;
    let children = children_of(d, &link_index);
    check_reachable(d, root, &children, &link_index)?;

    for link in &d.links {
        check_link(link)?;
    }
    for joint in &d.joints {
        check_joint(joint)?;
    }

    let mut builder = TreeBuilder {
        d,
        children: &children,
        bodies: vec![Body {
            name: d.links[root].name.clone(),
            inertia: RigidInertia::ZERO,
            merged_links: Vec::new(),
        }],
        joints: Vec::new(),
        placed: vec![None; d.links.len()],
        link_index: &link_index,
    };
    builder.visit(
        root,
        Placed {
            body: SPACECRAFT,
            placement: Isometry3::identity(),
        },
    );
    let TreeBuilder {
        bodies,
        joints,
        placed,
        ..
    } = builder;

    if joints.is_empty() {
        return Err(invalid(&model_at, Problem::NoJoints));
    }
    let total_mass: f64 = bodies.iter().map(|b| b.inertia.mass).sum();
    if total_mass <= 0.0 {
        return Err(invalid(
            &model_at,
            Problem::NonPositiveTotalMass(total_mass),
        ));
    }
    if !bodies
        .iter()
        .any(|b| is_positive_definite(&b.inertia.inertia_com))
    {
        return Err(invalid(&model_at, Problem::NoRotationalInertia));
    }

    let mut frames: Vec<Frame> = d
        .links
        .iter()
        .zip(&placed)
        .filter_map(|(l, p)| {
            p.map(|p| Frame {
                name: l.name.clone(),
                body: p.body,
                placement: p.placement,
            })
        })
        .collect();
    for f in &d.frames {
        let link = *link_index
            .get(f.link.as_str())
            .ok_or_else(|| invalid(&f.at, Problem::UnknownLink(f.link.clone())))?;
        let p = placed[link].expect("every link is reachable (checked above)");
        frames.push(Frame {
            name: f.name.clone(),
            body: p.body,
            placement: p.placement * f.placement,
        });
    }

    let end_effector = match &d.end_effector {
        Some(name) => frames.iter().position(|f| &f.name == name).ok_or_else(|| {
            invalid(
                d.end_effector_at.as_ref().unwrap_or(&model_at),
                Problem::UnknownEndEffector(name.clone()),
            )
        })?,
        None => {
            let tip = tip_of_longest_chain(d, root, &children, &link_index);
            frames
                .iter()
                .position(|f| f.name == d.links[tip].name)
                .expect("every link has a frame")
        }
    };

    let mut subtree_end: Vec<usize> = (1..=bodies.len()).collect();
    for i in (1..bodies.len()).rev() {
        let p = joints[i - 1].parent;
        subtree_end[p] = subtree_end[p].max(subtree_end[i]);
    }

    let warnings = d
        .joints
        .iter()
        .filter_map(|j| {
            j.mimic
                .as_ref()
                .map(|m| ModelWarning::MimicLoadedAsIndependent {
                    at: j.at.clone(),
                    mimics: m.clone(),
                })
        })
        .collect();

    Ok(BuildOutput {
        model: Model {
            name: d.name.clone(),
            bodies,
            joints,
            frames,
            end_effector,
            subtree_end,
        },
        warnings,
    })
}

/// Maps names to indices; a second declaration of a name is an error at that declaration.
fn index_unique<'a>(
    items: impl Iterator<Item = (&'a String, &'a Location)>,
) -> Result<HashMap<&'a str, usize>, ModelError> {
    let mut map = HashMap::new();
    for (i, (name, at)) in items.enumerate() {
        if map.insert(name.as_str(), i).is_some() {
            return Err(invalid(at, Problem::DuplicateName(name.clone())));
        }
    }
    Ok(map)
}

/// Checks joint types and link references; returns each link's parent joint.
fn check_tree_edges(
    d: &Description,
    link_index: &HashMap<&str, usize>,
) -> Result<Vec<Option<usize>>, ModelError> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; d.links.len()];
    for (ji, j) in d.joints.iter().enumerate() {
        match &j.joint_type {
            JointType::Unknown(t) => {
                return Err(invalid(&j.at, Problem::UnknownJointType(t.clone())));
            }
            JointType::Unsupported(t) => {
                return Err(invalid(&j.at, Problem::UnsupportedJointType(t.clone())));
            }
            _ => {}
        }
        for link in [&j.parent, &j.child] {
            if !link_index.contains_key(link.as_str()) {
                return Err(invalid(&j.at, Problem::UnknownLink(link.clone())));
            }
        }
        let child = link_index[j.child.as_str()];
        if let Some(first) = parent_joint[child] {
            return Err(invalid(
                &j.at,
                Problem::TwoParents {
                    link: j.child.clone(),
                    first: d.joints[first].name.clone(),
                    second: j.name.clone(),
                },
            ));
        }
        parent_joint[child] = Some(ji);
    }
    Ok(parent_joint)
}

/// The one link that is nobody's child.
fn find_root(d: &Description, parent_joint: &[Option<usize>]) -> Result<usize, ModelError> {
    let roots: Vec<usize> = (0..d.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    match roots.as_slice() {
        [root] => Ok(*root),
        [] => Err(invalid(
            &d.links[0].at,
            Problem::Cycle(d.links.iter().map(|l| l.name.clone()).collect()),
        )),
        many => Err(invalid(
            &d.links[many[1]].at,
            Problem::SeveralRoots(many.iter().map(|&l| d.links[l].name.clone()).collect()),
        )),
    }
}

fn children_of(d: &Description, link_index: &HashMap<&str, usize>) -> Vec<Vec<usize>> {
    let mut children = vec![Vec::new(); d.links.len()];
    for (ji, j) in d.joints.iter().enumerate() {
        children[link_index[j.parent.as_str()]].push(ji);
    }
    children
}

/// Every link must hang from the root; with one parent per link, the unreachable ones lie on
/// (or hang from) a cycle.
fn check_reachable(
    d: &Description,
    root: usize,
    children: &[Vec<usize>],
    link_index: &HashMap<&str, usize>,
) -> Result<(), ModelError> {
    let mut seen = HashSet::from([root]);
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for &j in &children[l] {
            let c = link_index[d.joints[j].child.as_str()];
            if seen.insert(c) {
                stack.push(c);
            }
        }
    }
    let unreachable: Vec<usize> = (0..d.links.len()).filter(|l| !seen.contains(l)).collect();
    if let Some(&first) = unreachable.first() {
        return Err(invalid(
            &d.links[first].at,
            Problem::Cycle(
                unreachable
                    .iter()
                    .map(|&l| d.links[l].name.clone())
                    .collect(),
            ),
        ));
    }
    Ok(())
}

fn check_link(link: &LinkDescription) -> Result<(), ModelError> {
    let Some(inertial) = &link.inertial else {
        return Ok(());
    };
    let finite_origin = inertial
        .origin
        .translation
        .vector
        .iter()
        .all(|x| x.is_finite())
        && inertial
            .origin
            .rotation
            .coords
            .iter()
            .all(|x| x.is_finite());
    if !finite_origin {
        return Err(invalid(
            &link.at,
            Problem::NonFinite {
                what: "centre of mass or inertia orientation".into(),
            },
        ));
    }
    check_rigid_body(inertial.mass, &inertial.inertia).map_err(|p| invalid(&link.at, p))
}

fn check_joint(joint: &JointDescription) -> Result<(), ModelError> {
    let finite_origin = joint
        .origin
        .translation
        .vector
        .iter()
        .all(|x| x.is_finite())
        && joint.origin.rotation.coords.iter().all(|x| x.is_finite());
    if !finite_origin {
        return Err(invalid(
            &joint.at,
            Problem::NonFinite {
                what: "origin".into(),
            },
        ));
    }
    if joint.joint_type == JointType::Fixed {
        return Ok(());
    }
    if joint.axis.iter().any(|x| !x.is_finite()) {
        return Err(invalid(
            &joint.at,
            Problem::NonFinite {
                what: "axis".into(),
            },
        ));
    }
    if joint.axis.norm() < 1e-12 {
        return Err(invalid(&joint.at, Problem::ZeroAxis));
    }
    let l = &joint.limits;
    if let (Some(lower), Some(upper)) = (l.lower, l.upper) {
        if !(lower.is_finite() && upper.is_finite()) {
            return Err(invalid(
                &joint.at,
                Problem::NonFinite {
                    what: "position limit".into(),
                },
            ));
        }
        if lower > upper {
            return Err(invalid(&joint.at, Problem::ReversedLimits { lower, upper }));
        }
    }
    for (what, value) in [
        ("velocity", l.velocity),
        ("acceleration", l.acceleration),
        ("effort", l.effort),
    ] {
        if let Some(v) = value
            && !(v.is_finite() && v > 0.0)
        {
            return Err(invalid(
                &joint.at,
                Problem::NonPositiveLimit { what, value: v },
            ));
        }
    }
    Ok(())
}

/// Walks the tree depth-first from the spacecraft, merging fixed joints.
struct TreeBuilder<'a> {
    d: &'a Description,
    children: &'a [Vec<usize>],
    link_index: &'a HashMap<&'a str, usize>,
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    placed: Vec<Option<Placed>>,
}

impl TreeBuilder<'_> {
    fn visit(&mut self, link: usize, at: Placed) {
        self.placed[link] = Some(at);
        if let Some(inertial) = &self.d.links[link].inertial {
            let in_link = RigidInertia {
                mass: inertial.mass,
                com: nalgebra::Vector3::zeros(),
                // Symmetrise what was checked to be symmetric to 1e-9 relative.
                inertia_com: (inertial.inertia + inertial.inertia.transpose()) * 0.5,
            }
            .transformed(&inertial.origin);
            let body = &mut self.bodies[at.body];
            body.inertia = body.inertia.combined(&in_link.transformed(&at.placement));
        }
        for &ji in &self.children[link] {
            let j = &self.d.joints[ji];
            let child = self.link_index[j.child.as_str()];
            let origin = at.placement * j.origin;
            let kind = match j.joint_type {
                JointType::Fixed => None,
                JointType::Revolute => Some(JointKind::Revolute),
                JointType::Continuous => Some(JointKind::Continuous),
                JointType::Prismatic => Some(JointKind::Prismatic),
                JointType::Unsupported(_) | JointType::Unknown(_) => {
                    unreachable!("joint types are checked before the walk")
                }
            };
            let child_at = match kind {
                None => {
                    self.bodies[at.body].merged_links.push(j.child.clone());
                    Placed {
                        body: at.body,
                        placement: origin,
                    }
                }
                Some(kind) => {
                    let body = self.bodies.len();
                    self.bodies.push(Body {
                        name: j.child.clone(),
                        inertia: RigidInertia::ZERO,
                        merged_links: Vec::new(),
                    });
                    let l = &j.limits;
                    self.joints.push(Joint {
                        name: j.name.clone(),
                        kind,
                        parent: at.body,
                        origin,
                        axis: Unit::new_normalize(j.axis),
                        limits: JointLimits {
                            position: match kind {
                                JointKind::Continuous => None,
                                _ => l.lower.zip(l.upper),
                            },
                            velocity: l.velocity,
                            acceleration: l.acceleration,
                            effort: l.effort,
                        },
                        mimics: j.mimic.clone(),
                    });
                    Placed {
                        body,
                        placement: Isometry3::identity(),
                    }
                }
            };
            self.visit(child, child_at);
        }
    }
}

/// The leaf link with the most movable joints between it and the root (then the most joints
/// of any kind, so a tool frame on a fixed joint wins over its parent; then file order).
fn tip_of_longest_chain(
    d: &Description,
    root: usize,
    children: &[Vec<usize>],
    link_index: &HashMap<&str, usize>,
) -> usize {
    let mut best = (0usize, 0usize, root);
    let mut stack = vec![(root, 0usize, 0usize)];
    let mut order = Vec::new();
    while let Some((l, movable, all)) = stack.pop() {
        order.push((l, movable, all));
        for &j in children[l].iter().rev() {
            let joint = &d.joints[j];
            let m = movable + usize::from(joint.joint_type != JointType::Fixed);
            stack.push((link_index[joint.child.as_str()], m, all + 1));
        }
    }
    for (l, movable, all) in order {
        if children[l].is_empty() && (movable, all) > (best.0, best.1) {
            best = (movable, all, l);
        }
    }
    best.2
}
