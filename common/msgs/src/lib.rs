//! Every message of the pipeline, declared once (DESIGN.md §3).
//!
//! All payloads are `#[repr(C)]`, derive iceoryx2's `ZeroCopySend`, carry an explicit,
//! versioned `#[type_name]` (a layout change bumps the version, so old and new processes
//! refuse to connect instead of misreading each other) and have fixed capacity:
//! [`MAX_JOINTS`] joints and [`MAX_WHEELS`] wheels. Field names carry units and frames
//! (`_b` spacecraft body axes, `_n` inertial, `_ns` nanoseconds of `CLOCK_MONOTONIC`).
//! Enumerations travel as integers with checked conversions: a peer's bytes are never
//! trusted to be a valid Rust enum.

pub mod codes;
pub mod describe;
pub mod event_queue;
pub mod messages;
pub mod topics;

pub use codes::{
    CommandRejection, EventCode, LimitKind, OutputMode, PlanBase, PlanGoal, PlanMethod,
    PlanProfile, PlanStatus, Severity, Source,
};
pub use event_queue::{EventQueue, Occurrence};
pub use messages::*;
pub use topics::{Topic, Topics, TopicsError};

/// Joint capacity of every message.
pub const MAX_JOINTS: usize = 32;
/// Wheel capacity of every message.
pub const MAX_WHEELS: usize = 8;
