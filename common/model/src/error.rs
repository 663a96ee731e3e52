//! Typed model errors. Every validation error names the file and the element.

use std::fmt;

/// Where an element was declared: the file, the element ("joint 'q2'") and, when known, the line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub element: String,
    pub line: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.file, line, self.element),
            None => write!(f, "{}: {}", self.file, self.element),
        }
    }
}

/// Errors from loading a model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{path}: cannot read the model file")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("model '{spec}': no such file, and not a built-in model (built-ins: {builtins})")]
    NotFound { spec: String, builtins: String },
    #[error("{path}: the model file is {bytes} bytes, more than the limit of {limit} bytes")]
    TooLarge {
        path: String,
        bytes: u64,
        limit: u64,
    },
    #[error("{path}: unknown model format (expected a .toml or .urdf file)")]
    UnknownFormat { path: String },
    #[error("{file}: not a valid model file: {message}")]
    Syntax { file: String, message: String },
    #[error("{at}: {problem}")]
    Invalid {
        at: Location,
        /// Boxed: keeps `Result<_, ModelError>` small on the happy path.
        problem: Box<Problem>,
    },
}

impl ModelError {
    /// The validation problem, if this is a validation error (used by tests and tools).
    pub fn problem(&self) -> Option<&Problem> {
        match self {
            ModelError::Invalid { problem, .. } => Some(problem.as_ref()),
            _ => None,
        }
    }
}

/// What is wrong with a model element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("mass {0} kg is negative")]
    NegativeMass(f64),
    #[error("the total mass of the system is {0} kg; it must be positive")]
    NonPositiveTotalMass(f64),
    #[error("{what} is not a finite number")]
    NonFinite { what: String },
    #[error("inertia tensor is not symmetric (largest asymmetry {asymmetry:e} kg·m²)")]
    NonSymmetricInertia { asymmetry: f64 },
    #[error(
        "{0}: no rigid body has this inertia (balance_inertia repairs it as MuJoCo's \
             balanceinertia does)"
    )]
    ImpossibleInertia(crate::inertia::ImpossibleInertia),
    #[error(
        "the bodies this joint moves have no inertia about its axis ({value:e} {unit}), so the \
         joint-space inertia matrix is singular: give them a mass and inertia"
    )]
    NoInertiaAboutJoint { value: f64, unit: &'static str },
    #[error(
        "no body has a positive-definite rotational inertia, so the system inertia is singular"
    )]
    NoRotationalInertia,
    #[error("joint axis is zero")]
    ZeroAxis,
    #[error("unknown joint type '{0}' (supported: revolute, continuous, prismatic, fixed)")]
    UnknownJointType(String),
    #[error(
        "joint type '{0}' is not supported inside the arm: only the spacecraft (the root link) \
         floats freely; use revolute, continuous, prismatic or fixed joints"
    )]
    UnsupportedJointType(String),
    #[error("duplicate name: '{0}' is declared more than once")]
    DuplicateName(String),
    #[error("link '{0}' is not declared")]
    UnknownLink(String),
    #[error("link '{link}' has two parents: joints '{first}' and '{second}'")]
    TwoParents {
        link: String,
        first: String,
        second: String,
    },
    #[error("the joints form a cycle through links {0:?}")]
    Cycle(Vec<String>),
    #[error("several root links {0:?}: a model has exactly one root, the spacecraft")]
    SeveralRoots(Vec<String>),
    #[error("the model has no links")]
    Empty,
    #[error(
        "the model has no movable joint: there is no arm whose motion could disturb the spacecraft"
    )]
    NoJoints,
    #[error("position limits are reversed (lower {lower} > upper {upper})")]
    ReversedLimits { lower: f64, upper: f64 },
    #[error("{what} limit {value} must be positive")]
    NonPositiveLimit { what: &'static str, value: f64 },
    #[error("{given} is given without {missing}: give both position limits or neither")]
    LoneLimit {
        given: &'static str,
        missing: &'static str,
    },
    #[error("mimics joint '{0}', which is not a joint of the model")]
    UnknownMimicJoint(String),
    #[error("mimics joint '{0}': a mimic joint would be loaded as an independent joint")]
    MimicJoint(String),
    #[error("{count} {what}: more than the limit of {limit}")]
    TooMany {
        what: &'static str,
        count: usize,
        limit: usize,
    },
    #[error("{what} '{value}' is not {expected}")]
    BadValue {
        what: String,
        value: String,
        expected: String,
    },
    #[error("{0} is missing")]
    Missing(String),
    #[error("the URDF path '{0}' is relative, but the model was not read from a file")]
    RelativeMountPath(String),
    #[error(
        "end effector '{name}' is not a link or frame of the model (its frames: {})",
        list_names(frames)
    )]
    UnknownEndEffector { name: String, frames: Vec<String> },
    #[error("no end effector is named ('{0}' would be guessed: the tip of the longest chain)")]
    ImplicitEndEffector(String),
    #[error("the end effector is ambiguous: several tool links {0:?}")]
    AmbiguousEndEffector(Vec<String>),
}

/// Most names an error lists (a model may have 10 000 links).
const LISTED_NAMES: usize = 40;

/// `a, b, c` — at most [`LISTED_NAMES`], then how many more.
fn list_names(names: &[String]) -> String {
    let mut s = names
        .iter()
        .take(LISTED_NAMES)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > LISTED_NAMES {
        s.push_str(&format!(" and {} more", names.len() - LISTED_NAMES));
    }
    s
}
