//! The rules one link, one joint and the assembled tree must obey (used by [`crate::build`]).

use std::collections::HashMap;

use crate::description::{Description, JointDescription, JointType, LinkDescription};
use crate::error::{Location, ModelError, Problem};
use crate::inertia::{ImpossibleInertia, RigidInertia, check_rigid_body};
use crate::model::{Body, Joint, JointKind};
use crate::warning::ModelWarning;

fn invalid(at: &Location, problem: Problem) -> ModelError {
    ModelError::Invalid {
        at: at.clone(),
        problem: Box::new(problem),
    }
}

/// Checks a link's inertial element; returns an inertia no rigid body can have, for the
/// caller's policy to warn about, refuse or repair.
pub(crate) fn check_link(link: &LinkDescription) -> Result<Option<ImpossibleInertia>, ModelError> {
    let Some(inertial) = &link.inertial else {
        return Ok(None);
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

pub(crate) fn check_joint(joint: &JointDescription) -> Result<(), ModelError> {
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
    // Only the direction counts (the builder scales before normalising): zero is the one
    // axis without one.
    if joint.axis.amax() == 0.0 {
        return Err(invalid(&joint.at, Problem::ZeroAxis));
    }
    let l = &joint.limits;
    match (l.lower, l.upper) {
        (Some(lower), Some(upper)) => {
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
        (Some(_), None) => {
            return Err(invalid(
                &joint.at,
                Problem::LoneLimit {
                    given: "the lower position limit",
                    missing: "the upper one",
                },
            ));
        }
        (None, Some(_)) => {
            return Err(invalid(
                &joint.at,
                Problem::LoneLimit {
                    given: "the upper position limit",
                    missing: "the lower one",
                },
            ));
        }
        (None, None) => {}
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

/// Relative floor (of the largest value over all joints) below which the inertia a joint
/// moves counts as none.
const JOINT_INERTIA_RELATIVE_FLOOR: f64 = 1e-14;

/// Every moving composite body (a joint's child body with everything beyond it) should have
/// an inertia about that joint's motion: `aᵀ I_O a` (kg·m², about the joint origin) for a
/// revolute joint, its mass (kg) for a prismatic one. These are the diagonal of the
/// joint-space inertia matrix; a zero there makes it singular (a simulation cannot
/// accelerate that joint), though `Z2 = −A⁻¹B` needs only `A` and stays well defined, so it
/// is a warning (real robots have massless gripper joints; Pinocchio loads them). Degenerate
/// link inertias (thin rods, point masses, tiny round-off values) pass silently as long as
/// the composite body has one.
pub(crate) fn check_composite_inertia(
    bodies: &[Body],
    joints: &[Joint],
    d: &Description,
    joint_index: &HashMap<&str, usize>,
) -> Result<Vec<ModelWarning>, ModelError> {
    // Composite inertias in each body's frame, accumulated from the leaves (bodies are in
    // pre-order, so every child comes after its parent).
    let mut composite: Vec<RigidInertia> = bodies.iter().map(|b| b.inertia).collect();
    for i in (1..bodies.len()).rev() {
        let j = &joints[i - 1];
        let in_parent = composite[i].transformed(&j.origin);
        composite[j.parent] = composite[j.parent].combined(&in_parent);
    }
    let about_axis: Vec<(f64, &'static str)> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let c = &composite[k + 1];
            match j.kind {
                JointKind::Prismatic => (c.mass, "kg"),
                JointKind::Revolute | JointKind::Continuous => {
                    let a = j.axis.into_inner();
                    let about_origin = c.inertia_about(&nalgebra::Vector3::zeros());
                    ((a.transpose() * about_origin * a)[0], "kg·m²")
                }
            }
        })
        .collect();
    let largest = about_axis.iter().map(|v| v.0).fold(0.0_f64, f64::max);
    let mut warnings = Vec::new();
    for (j, &(value, unit)) in joints.iter().zip(&about_axis) {
        let at = || {
            joint_index
                .get(j.name.as_str())
                .map(|&k| d.joints[k].at.clone())
                .unwrap_or_else(|| Location {
                    file: d.file.clone(),
                    element: format!("joint '{}'", j.name),
                    line: None,
                })
        };
        if !(value.is_finite() && largest.is_finite()) {
            return Err(invalid(
                &at(),
                Problem::NonFinite {
                    what: "the inertia of the bodies this joint moves (the masses, inertias or \
                           distances are too large)"
                        .into(),
                },
            ));
        }
        if !(value > JOINT_INERTIA_RELATIVE_FLOOR * largest && value > 0.0) {
            warnings.push(ModelWarning::NoInertiaAboutJoint {
                at: at(),
                value,
                unit,
            });
        }
    }
    Ok(warnings)
}

/// Every body inertia, joint origin and frame placement of the assembled model is finite:
/// finite inputs can still overflow when fixed joints are chained or inertias moved (a mass
/// of 1e300 kg at 1e10 m). The error names the link where it first happens.
pub(crate) fn check_assembled_finite(
    d: &Description,
    bodies: &[Body],
    joints: &[Joint],
    frames: &[crate::model::Frame],
    link_index: &HashMap<&str, usize>,
) -> Result<(), ModelError> {
    let link_at = |name: &str| {
        link_index
            .get(name)
            .map(|&l| d.links[l].at.clone())
            .unwrap_or_else(|| Location {
                file: d.file.clone(),
                element: format!("'{name}'"),
                line: None,
            })
    };
    let too_large = |what: &str| Problem::NonFinite {
        what: format!("{what} (the values are too large to combine)"),
    };
    let finite_iso = |p: &nalgebra::Isometry3<f64>| {
        p.translation.vector.iter().all(|x| x.is_finite())
            && p.rotation.coords.iter().all(|x| x.is_finite())
    };
    for b in bodies {
        let i = &b.inertia;
        let finite = i.mass.is_finite()
            && i.com.iter().all(|x| x.is_finite())
            && i.inertia_com.iter().all(|x| x.is_finite());
        if !finite {
            return Err(invalid(&link_at(&b.name), too_large("the body's inertia")));
        }
    }
    for (k, j) in joints.iter().enumerate() {
        if !finite_iso(&j.origin) {
            // Joint k moves body k + 1, whose name is its child link's.
            return Err(invalid(
                &link_at(&bodies[k + 1].name),
                too_large("the placement of the joint to this link"),
            ));
        }
    }
    for f in frames {
        if !finite_iso(&f.placement) {
            return Err(invalid(
                &link_at(&f.name),
                too_large("the frame's placement"),
            ));
        }
    }
    Ok(())
}
