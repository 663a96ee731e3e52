//! What a load may warn about, and the options that turn warnings into errors or repairs.

use crate::error::{Location, ModelError, Problem};
use crate::inertia::ImpossibleInertia;

/// Most links a model may have (its file is refused beyond).
pub const MAX_LINKS: usize = 10_000;
/// Most movable joints a model may have: the kernel's workspace grows with the square.
pub const MAX_MOVABLE_JOINTS: usize = 1_000;

/// How a model is loaded. The default loads what Pinocchio loads, with warnings.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Every warning is an error (except a repair asked for with `balance_inertia`).
    pub strict: bool,
    /// Repair link inertias no rigid body can have the way MuJoCo's `balanceinertia` does:
    /// all three principal moments set to their mean (the trace is kept).
    pub balance_inertia: bool,
    /// The end-effector frame (a link or declared frame name), overriding the file's
    /// `end_effector` and the tool-link convention; a name the model lacks is an error that
    /// lists the frames it has.
    pub end_effector: Option<String>,
}

/// Things that load but deserve a word.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelWarning {
    /// A `<mimic>` joint is loaded as an independent joint (as Pinocchio does by default).
    MimicLoadedAsIndependent { at: Location, mimics: String },
    /// A `<mimic>` names a joint the model does not have (Pinocchio ignores it too).
    MimicOfUnknownJoint { at: Location, mimics: String },
    /// A link's inertia is one no rigid body can have (CAD exports often are); loaded as
    /// written, or repaired with [`LoadOptions::balance_inertia`].
    ImpossibleInertia {
        at: Location,
        issue: ImpossibleInertia,
        /// True if it was replaced by the mean of its principal moments.
        balanced: bool,
    },
    /// The bodies a joint moves have no inertia about its motion (kg·m², or kg for a
    /// prismatic joint): the joint-space inertia matrix is singular, `Z2` is not affected.
    NoInertiaAboutJoint {
        at: Location,
        value: f64,
        unit: &'static str,
    },
    /// No end effector is named and no link fits the tool-link convention: the tip of the
    /// longest chain is used, which for a URDF without a tool link is the last link's frame
    /// origin (its joint, not the tip of the arm).
    ImplicitEndEffector {
        at: Location,
        /// The frame used.
        frame: String,
        /// The moving link (body) it is fixed to.
        body: String,
        /// Its offset from that body's frame origin, body axes (m).
        offset_m: [f64; 3],
    },
    /// Several links fit the tool-link convention (two arms, two tools): the one on the
    /// longest chain is used.
    AmbiguousEndEffector {
        at: Location,
        chosen: String,
        candidates: Vec<String>,
    },
}

/// How to name the end effector, said by both end-effector warnings.
const NAME_IT: &str = "name it with `end_effector = \"…\"` in a TOML model (also in a TOML \
                       that mounts the URDF) or with --ee-frame NAME (LoadOptions::end_effector)";

impl ModelWarning {
    /// True for a warning about which frame is the default end effector: it changes which
    /// point an end-effector goal names, not the dynamics, so [`LoadOptions::strict`] does not
    /// refuse it (name the frame instead).
    pub fn is_end_effector_choice(&self) -> bool {
        matches!(
            self,
            ModelWarning::ImplicitEndEffector { .. } | ModelWarning::AmbiguousEndEffector { .. }
        )
    }

    /// True for a repair the caller asked for.
    pub fn is_repair(&self) -> bool {
        matches!(self, ModelWarning::ImpossibleInertia { balanced: true, .. })
    }

    /// The error this warning becomes with [`LoadOptions::strict`].
    pub fn to_error(&self) -> ModelError {
        let (at, problem) = match self {
            ModelWarning::MimicLoadedAsIndependent { at, mimics } => {
                (at, Problem::MimicJoint(mimics.clone()))
            }
            ModelWarning::MimicOfUnknownJoint { at, mimics } => {
                (at, Problem::UnknownMimicJoint(mimics.clone()))
            }
            ModelWarning::ImpossibleInertia { at, issue, .. } => {
                (at, Problem::ImpossibleInertia(*issue))
            }
            ModelWarning::NoInertiaAboutJoint { at, value, unit } => (
                at,
                Problem::NoInertiaAboutJoint {
                    value: *value,
                    unit,
                },
            ),
            ModelWarning::ImplicitEndEffector { at, frame, .. } => {
                (at, Problem::ImplicitEndEffector(frame.clone()))
            }
            ModelWarning::AmbiguousEndEffector { at, candidates, .. } => {
                (at, Problem::AmbiguousEndEffector(candidates.clone()))
            }
        };
        ModelError::Invalid {
            at: at.clone(),
            problem: Box::new(problem),
        }
    }
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelWarning::MimicLoadedAsIndependent { at, mimics } => write!(
                f,
                "{at}: mimics joint '{mimics}'; loaded as an independent joint (command it \
                 yourself, or the disturbance of its motion is not accounted for)"
            ),
            ModelWarning::MimicOfUnknownJoint { at, mimics } => write!(
                f,
                "{at}: mimics joint '{mimics}', which is not a joint of the model; loaded as an \
                 independent joint"
            ),
            ModelWarning::ImpossibleInertia {
                at,
                issue,
                balanced: false,
            } => write!(
                f,
                "{at}: {issue}: no rigid body has this inertia; loaded as written (strict \
                 loading refuses it, balance_inertia repairs it)"
            ),
            ModelWarning::ImpossibleInertia {
                at,
                issue,
                balanced: true,
            } => write!(
                f,
                "{at}: {issue}: no rigid body has this inertia; replaced by the mean of its \
                 principal moments (balance_inertia)"
            ),
            ModelWarning::NoInertiaAboutJoint { at, value, unit } => write!(
                f,
                "{at}: the bodies this joint moves have no inertia about its axis ({value:e} \
                 {unit}): the joint-space inertia matrix is singular, so a simulation cannot \
                 accelerate this joint (Z2 and the disturbance map are not affected)"
            ),
            ModelWarning::ImplicitEndEffector {
                at,
                frame,
                body,
                offset_m,
            } => {
                let [x, y, z] = *offset_m;
                let place = if x == 0.0 && y == 0.0 && z == 0.0 {
                    format!(
                        "the frame origin of link '{body}', i.e. on its joint axis, not a tool point"
                    )
                } else {
                    format!("[{x}, {y}, {z}] m from the frame origin of link '{body}'")
                };
                write!(
                    f,
                    "{at}: no end effector is named and no link is a tool link (a link on a \
                     fixed joint named tool0, ee_link, *_tcp, flange, tip, …); using '{frame}', \
                     the tip of the longest chain: {place}; {NAME_IT}"
                )
            }
            ModelWarning::AmbiguousEndEffector {
                at,
                chosen,
                candidates,
            } => write!(
                f,
                "{at}: several links could be the end effector ({}); using '{chosen}', the one \
                 on the longest chain; {NAME_IT}",
                candidates.join(", ")
            ),
        }
    }
}
