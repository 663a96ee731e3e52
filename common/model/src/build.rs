//! Description → validated [`Model`]: checks every rule, merges fixed joints into their
//! parent body, orders bodies depth-first from the spacecraft.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Unit};

use crate::checks::{check_assembled_finite, check_composite_inertia, check_joint, check_link};
use crate::description::{Description, JointType};
use crate::error::{Location, ModelError, Problem};
use crate::inertia::{RigidInertia, balanced, is_positive_definite};
use crate::model::{Body, Frame, Joint, JointKind, JointLimits, Model, SPACECRAFT};

/// A validated model and what the caller should tell the user about it.
#[derive(Debug, Clone)]
pub struct BuildOutput {
    pub model: Model,
    pub warnings: Vec<ModelWarning>,
}

pub use crate::warning::{LoadOptions, MAX_LINKS, MAX_MOVABLE_JOINTS, ModelWarning};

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

/// Validates a description and builds the model (default [`LoadOptions`]).
pub fn build_model(d: &Description) -> Result<BuildOutput, ModelError> {
    build_model_with(d, &LoadOptions::default())
}

/// Validates a description and builds the model.
pub fn build_model_with(d: &Description, options: &LoadOptions) -> Result<BuildOutput, ModelError> {
    let model_at = Location {
        file: d.file.clone(),
        element: format!("model '{}'", d.name),
        line: None,
    };
    if d.links.is_empty() {
        return Err(invalid(&model_at, Problem::Empty));
    }
    if d.links.len() > MAX_LINKS {
        return Err(invalid(
            &model_at,
            Problem::TooMany {
                what: "links",
                count: d.links.len(),
                limit: MAX_LINKS,
            },
        ));
    }
    let movable = d
        .joints
        .iter()
        .filter(|j| j.joint_type != JointType::Fixed)
        .count();
    if movable > MAX_MOVABLE_JOINTS {
        return Err(invalid(
            &model_at,
            Problem::TooMany {
                what: "movable joints",
                count: movable,
                limit: MAX_MOVABLE_JOINTS,
            },
        ));
    }

    let link_index = index_unique(d.links.iter().map(|l| (&l.name, &l.at)))?;
    let joint_index = index_unique(d.joints.iter().map(|j| (&j.name, &j.at)))?;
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

    let mut warnings = Vec::new();
    let mut repaired: HashMap<usize, nalgebra::Matrix3<f64>> = HashMap::new();
    for (li, link) in d.links.iter().enumerate() {
        if let Some(issue) = check_link(link)? {
            let fix = if options.balance_inertia {
                let inertia = link.inertial.as_ref().map(|i| i.inertia);
                match inertia.as_ref().and_then(balanced) {
                    Some(b) => Some(b),
                    None => return Err(invalid(&link.at, Problem::ImpossibleInertia(issue))),
                }
            } else {
                None
            };
            warnings.push(ModelWarning::ImpossibleInertia {
                at: link.at.clone(),
                issue,
                balanced: fix.is_some(),
            });
            if let Some(fix) = fix {
                repaired.insert(li, fix);
            }
        }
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
        repaired: &repaired,
    };
    builder.walk(root);
    let TreeBuilder {
        bodies,
        joints,
        placed,
        ..
    } = builder;

    if joints.is_empty() {
        return Err(invalid(&model_at, Problem::NoJoints));
    }
    // Before anything computes with them (an eigen-decomposition of an overflowed tensor).
    check_assembled_finite(d, &bodies, &joints, &[], &link_index)?;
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

    check_assembled_finite(d, &bodies, &joints, &frames, &link_index)?;
    warnings.extend(check_composite_inertia(&bodies, &joints, d, &joint_index)?);

    warnings.extend(d.joints.iter().filter_map(|j| {
        j.mimic.as_ref().map(|m| {
            let at = j.at.clone();
            let mimics = m.clone();
            if joint_index.contains_key(m.as_str()) {
                ModelWarning::MimicLoadedAsIndependent { at, mimics }
            } else {
                ModelWarning::MimicOfUnknownJoint { at, mimics }
            }
        })
    }));
    if options.strict
        && let Some(w) = warnings.iter().find(|w| !w.is_repair())
    {
        return Err(w.to_error());
    }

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

/// Walks the tree depth-first from the spacecraft (with an explicit stack: a chain of any
/// length cannot overflow the call stack), merging fixed joints.
struct TreeBuilder<'a> {
    d: &'a Description,
    children: &'a [Vec<usize>],
    link_index: &'a HashMap<&'a str, usize>,
    /// Link inertias replaced by the balance policy (link index → tensor, kg·m²).
    repaired: &'a HashMap<usize, nalgebra::Matrix3<f64>>,
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    placed: Vec<Option<Placed>>,
}

impl TreeBuilder<'_> {
    /// Places every link in pre-order (a parent before its children, siblings in file order).
    fn walk(&mut self, root: usize) {
        self.place(
            root,
            Placed {
                body: SPACECRAFT,
                placement: Isometry3::identity(),
            },
        );
        // (joint, where its parent link sits); pushed in reverse to pop in file order.
        let mut stack: Vec<(usize, Placed)> = Vec::new();
        self.push_children(root, &mut stack);
        while let Some((ji, parent_at)) = stack.pop() {
            let child = self.link_index[self.d.joints[ji].child.as_str()];
            let child_at = self.add_joint(ji, parent_at);
            self.place(child, child_at);
            self.push_children(child, &mut stack);
        }
    }

    fn push_children(&self, link: usize, stack: &mut Vec<(usize, Placed)>) {
        let at = self.placed[link].unwrap_or(Placed {
            body: SPACECRAFT,
            placement: Isometry3::identity(),
        });
        stack.extend(self.children[link].iter().rev().map(|&ji| (ji, at)));
    }

    /// Records where a link sits and adds its inertia to its body.
    fn place(&mut self, link: usize, at: Placed) {
        self.placed[link] = Some(at);
        if let Some(inertial) = &self.d.links[link].inertial {
            let tensor = self
                .repaired
                .get(&link)
                .copied()
                .unwrap_or(inertial.inertia);
            let in_link = RigidInertia {
                mass: inertial.mass,
                com: nalgebra::Vector3::zeros(),
                // Symmetrise what was checked to be symmetric to 1e-9 relative.
                inertia_com: (tensor + tensor.transpose()) * 0.5,
            }
            .transformed(&inertial.origin);
            let body = &mut self.bodies[at.body];
            body.inertia = body.inertia.combined(&in_link.transformed(&at.placement));
        }
    }

    /// Merges a fixed joint into its parent body, or starts a new body for a movable one;
    /// returns where the child link sits.
    fn add_joint(&mut self, ji: usize, at: Placed) -> Placed {
        let j = &self.d.joints[ji];
        let origin = at.placement * j.origin;
        let kind = match j.joint_type {
            JointType::Revolute => JointKind::Revolute,
            JointType::Continuous => JointKind::Continuous,
            JointType::Prismatic => JointKind::Prismatic,
            // Unsupported and unknown types are refused before the walk.
            JointType::Fixed | JointType::Unsupported(_) | JointType::Unknown(_) => {
                self.bodies[at.body].merged_links.push(j.child.clone());
                return Placed {
                    body: at.body,
                    placement: origin,
                };
            }
        };
        let body = self.bodies.len();
        self.bodies.push(Body {
            name: j.child.clone(),
            inertia: RigidInertia::ZERO,
            merged_links: Vec::new(),
        });
        let l = &j.limits;
        // Scaled by its largest component first, so that [0, 0, 1e200] is the z axis
        // (checked non-zero and finite before the walk).
        let scaled = j.axis / j.axis.amax();
        self.joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent: at.body,
            origin,
            axis: Unit::new_normalize(scaled),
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
