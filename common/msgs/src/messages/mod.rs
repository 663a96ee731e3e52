//! The payload types. Each has a `ZERO` constant (large arrays have no `Default`) and
//! accessors that slice the fixed arrays to the live length, clamped to capacity so a
//! corrupt count can never index out of bounds.

use crate::{MAX_JOINTS, MAX_WHEELS};

mod command;
mod disturbance;
mod health;
mod model_info;
mod plan;
mod state;
#[cfg(test)]
mod tests;
mod text;

pub use command::JointCommand;
pub use disturbance::{DisturbanceReport, SaturationWarning, WheelCommand};
pub use health::{Event, Health};
pub use model_info::{ModelInfoRequest, ModelInfoResponse, NAME_BYTES};
pub use plan::{
    PLAN_ACTION_CANCEL, PLAN_ACTION_PLAN, PLAN_FRAME_BYTES, PLAN_NOTE_BYTES, PLAN_WAYPOINTS,
    PlanRequest, PlanResponse,
};
pub use state::{SimState, WheelTelemetry};
pub use text::{decode_text, encode_text};

const J: usize = MAX_JOINTS;
const W: usize = MAX_WHEELS;

/// The live length of an array: `count` clamped to `capacity`.
fn live(count: u32, capacity: usize) -> usize {
    (count as usize).min(capacity)
}
