//! The simulator's event `detail` codes; the rate-limited queue itself is
//! [`edm_msgs::EventQueue`], shared with the other processes.

use edm_msgs::CommandRejection;
pub use edm_msgs::event_queue::EVENT_CAPACITY;
pub use edm_msgs::{EventQueue, Occurrence};

/// `detail` of [`edm_msgs::EventCode::CommandsStale`] / [`edm_msgs::EventCode::CommandsResumed`]: joint commands.
pub const STALE_JOINT_COMMANDS: u8 = 0;
/// `detail` of [`edm_msgs::EventCode::CommandsStale`] / [`edm_msgs::EventCode::CommandsResumed`]: wheel commands
/// (lockstep: the wheel command for a joint command did not come in time).
pub const STALE_WHEEL_COMMANDS: u8 = 1;
/// `detail` of [`edm_msgs::EventCode::CommandRejected`] for the simulator's own rule after the
/// common checks: a prescribed arm cannot jump — the command's position is more than
/// [`crate::core::SNAP_TOLERANCE`] from the arm's present position.
pub const REJECTED_DISCONTINUOUS: u8 = CommandRejection::Discontinuous as u8;
/// `detail` of [`edm_msgs::EventCode::ComputeFailed`]: a simulator step failed (the process stops).
pub const FAILED_STEP: u8 = 0;
/// `detail` of [`edm_msgs::EventCode::ComputeFailed`]: the simulator refused an accepted joint command.
pub const FAILED_JOINT_COMMAND: u8 = 1;
/// `detail` of [`edm_msgs::EventCode::ComputeFailed`]: a wheel command was unusable (wrong wheel count,
/// non-finite torque); the step used the timeout action instead.
pub const FAILED_WHEEL_COMMAND: u8 = 2;
