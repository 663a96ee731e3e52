//! Description → validated [`Model`]: checks every rule, merges fixed joints into their
//! parent body, orders bodies depth-first from the spacecraft.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Unit};

use crate::checks::{check_assembled_finite, check_composite_inertia, check_joint, check_link};
use crate::description::{Description, JointType};
use crate::error::{Location, ModelError, Problem};
use crate::inertia::{RigidInertia, balanced, is_positive_definite};
use crate::model::{
    Body, EndEffectorChoice, Frame, Joint, JointKind, JointLimits, Model, SPACECRAFT,
};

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

    let (end_effector, end_effector_choice, ee_warning) =
        choose_end_effector(&EndEffectorContext {
            d,
            options,
            root,
            children: &children,
            parent_joint: &parent_joint,
            link_index: &link_index,
            frames: &frames,
            bodies: &bodies,
            model_at: &model_at,
        })?;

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
    warnings.extend(ee_warning);
    if options.strict
        && let Some(w) = warnings
            .iter()
            .find(|w| !w.is_repair() && !w.is_end_effector_choice())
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
            end_effector_choice,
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

/// What [`choose_end_effector`] looks at.
struct EndEffectorContext<'a> {
    d: &'a Description,
    options: &'a LoadOptions,
    root: usize,
    children: &'a [Vec<usize>],
    parent_joint: &'a [Option<usize>],
    link_index: &'a HashMap<&'a str, usize>,
    /// Every link's frame (in link order), then the declared frames.
    frames: &'a [Frame],
    bodies: &'a [Body],
    model_at: &'a Location,
}

/// Link-name endings that mark a tool link (compared without case, as the whole name or
/// after a `_`): ROS-Industrial's `tool0` and `flange`, MoveIt's `ee_link`, the `_tcp`, `_tip`
/// and `_tool` of many vendors' descriptions, and this project's `tip` and `tool`.
const TOOL_LINK_NAMES: &[&str] = &[
    "end_effector",
    "endeffector",
    "ee_link",
    "eef_link",
    "ee",
    "eef",
    "tcp",
    "tool0",
    "tool",
    "tip",
    "flange",
];

/// The name that outranks every other tool-link name (what `edm model export` adds when a
/// model's end effector would otherwise be ambiguous in URDF).
pub const END_EFFECTOR_LINK: &str = "end_effector";

/// 0: named exactly [`END_EFFECTOR_LINK`]; 1: another tool-link name; `None`: not a tool link.
fn tool_link_rank(name: &str) -> Option<u8> {
    let lower = name.to_ascii_lowercase();
    if lower == END_EFFECTOR_LINK {
        return Some(0);
    }
    TOOL_LINK_NAMES
        .iter()
        .any(|m| {
            lower == *m
                || lower
                    .strip_suffix(m)
                    .is_some_and(|head| head.ends_with('_'))
        })
        .then_some(1)
}

/// The default end effector, in this order: the load option, the file's `end_effector`, the
/// one tool link (a link on a fixed joint, or a declared frame, with a tool-link name; of
/// several on one chain of fixed joints the outermost), several tool links (the one on the
/// longest chain, warned), the tip of the longest chain (warned).
fn choose_end_effector(
    c: &EndEffectorContext,
) -> Result<(usize, EndEffectorChoice, Option<ModelWarning>), ModelError> {
    let d = c.d;
    let named = |name: &str, at: &Location| {
        c.frames.iter().position(|f| f.name == name).ok_or_else(|| {
            invalid(
                at,
                Problem::UnknownEndEffector {
                    name: name.to_owned(),
                    frames: c.frames.iter().map(|f| f.name.clone()).collect(),
                },
            )
        })
    };
    if let Some(name) = &c.options.end_effector {
        let at = Location {
            file: d.file.clone(),
            element: format!("end-effector option '{name}'"),
            line: None,
        };
        return Ok((named(name, &at)?, EndEffectorChoice::Option, None));
    }
    if let Some(name) = &d.end_effector {
        let at = d.end_effector_at.as_ref().unwrap_or(c.model_at);
        return Ok((named(name, at)?, EndEffectorChoice::File, None));
    }

    // (frame index, the link it hangs from or is, rank); link frames come first, in link order.
    let depth = chain_depths(d, c.root, c.children, c.link_index);
    let mut candidates: Vec<(usize, usize, u8)> = Vec::new();
    for (li, link) in d.links.iter().enumerate() {
        let fixed = c.parent_joint[li].is_some_and(|j| d.joints[j].joint_type == JointType::Fixed);
        if let (true, Some(rank)) = (fixed, tool_link_rank(&link.name)) {
            candidates.push((li, li, rank));
        }
    }
    for (k, f) in d.frames.iter().enumerate() {
        if let (Some(rank), Some(&link)) =
            (tool_link_rank(&f.name), c.link_index.get(f.link.as_str()))
        {
            candidates.push((d.links.len() + k, link, rank));
        }
    }
    if let Some(best) = candidates.iter().map(|c| c.2).min() {
        candidates.retain(|c| c.2 == best);
    }
    // The outermost: the candidate whose chain to the root passes every other candidate.
    let ancestors = |link: usize| {
        let mut seen = HashSet::from([link]);
        let mut l = link;
        while let Some(j) = c.parent_joint[l] {
            l = c.link_index[d.joints[j].parent.as_str()];
            seen.insert(l);
        }
        seen
    };
    let is_link_frame = |f: usize| f < d.links.len();
    let outermost = candidates.iter().find(|&&(f, link, _)| {
        let up = ancestors(link);
        candidates.iter().all(|&(g, other, _)| {
            g == f
                || (is_link_frame(g) && up.contains(&other) && (other != link || !is_link_frame(f)))
        })
    });
    // The frame with the longest chain (movable joints, then all), then the first declared.
    let deepest = |frames: &mut dyn Iterator<Item = (usize, usize)>| {
        frames
            .map(|(f, link)| {
                (
                    depth[link].0,
                    depth[link].1 + usize::from(!is_link_frame(f)),
                    f,
                )
            })
            .fold(None, |best: Option<(usize, usize, usize)>, x| match best {
                Some(b) if (x.0, x.1) <= (b.0, b.1) => Some(b),
                _ => Some(x),
            })
            .map(|(_, _, f)| f)
    };
    match (candidates.len(), outermost) {
        (0, _) => {}
        (1, _) | (_, Some(_)) => {
            let f = outermost.map_or(candidates[0].0, |o| o.0);
            return Ok((f, EndEffectorChoice::Convention, None));
        }
        _ => {
            let chosen =
                deepest(&mut candidates.iter().map(|&(f, l, _)| (f, l))).unwrap_or(candidates[0].0);
            let warning = ModelWarning::AmbiguousEndEffector {
                at: c.model_at.clone(),
                chosen: c.frames[chosen].name.clone(),
                candidates: candidates
                    .iter()
                    .map(|&(f, _, _)| c.frames[f].name.clone())
                    .collect(),
            };
            return Ok((chosen, EndEffectorChoice::Ambiguous, Some(warning)));
        }
    }

    let tip = tip_of_longest_chain(d, c.root, c.children, c.link_index);
    // Link frames come first, in link order.
    let frame = &c.frames[tip];
    let t = frame.placement.translation.vector;
    let warning = ModelWarning::ImplicitEndEffector {
        at: c.model_at.clone(),
        frame: frame.name.clone(),
        body: c.bodies[frame.body].name.clone(),
        offset_m: [t.x + 0.0, t.y + 0.0, t.z + 0.0],
    };
    Ok((tip, EndEffectorChoice::LongestChain, Some(warning)))
}

/// Per link: (movable joints, all joints) between it and the root.
fn chain_depths(
    d: &Description,
    root: usize,
    children: &[Vec<usize>],
    link_index: &HashMap<&str, usize>,
) -> Vec<(usize, usize)> {
    let mut depth = vec![(0, 0); d.links.len()];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for &j in &children[l] {
            let joint = &d.joints[j];
            let child = link_index[joint.child.as_str()];
            depth[child] = (
                depth[l].0 + usize::from(joint.joint_type != JointType::Fixed),
                depth[l].1 + 1,
            );
            stack.push(child);
        }
    }
    depth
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
