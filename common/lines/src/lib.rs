//! Zero-disturbance line tracing, shared by the map (`edm-map`) and the planner
//! (`edm-plan`), so that the planner does not depend on the map.
//!
//! - [`slice`]: a map's axes (2 or 3 joints), their ranges and the values of the other joints.
//! - [`local`]: `Z2` restricted to the axes at one point: σmax, σmin, zero-disturbance directions.
//! - [`trace`]: zero-disturbance lines of a 2-joint slice as curves (adaptive
//!   Dormand–Prince, consistent orientation).
//!
//! Units: map coordinates are joint values (rad for rotational joints, m for prismatic);
//! σ values are rad of spacecraft rotation per rad (or m) of joint motion; directions are in
//! map coordinates.

pub mod error;
pub mod local;
pub mod slice;
pub mod trace;

pub use error::LineError;
pub use slice::MapSlice;
pub use trace::{LineTracer, StopReason, TraceOptions, ZeroLine};
