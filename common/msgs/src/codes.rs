//! Integer codes carried in messages, with checked conversions. Declared once in
//! `edm-codes` (no IPC, so the maths crates use the same enums); re-exported here so a
//! message and its codes come from one crate.

pub use edm_codes::{
    CommandRejection, EventCode, LimitKind, OutputMode, PlanBase, PlanGoal, PlanMethod,
    PlanProfile, PlanStatus, REJECTION_REASONS, Severity, Source,
};
