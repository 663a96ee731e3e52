//! One definition of a valid joint command, used by every process that takes
//! [`JointCommand`]s (the disturbance service and the simulator), so that the same command
//! is accepted or rejected for the same reason in both.
//!
//! - [`bounds`]: the limits enforced per joint, from the model and [`LimitSettings`];
//! - [`validator`]: the checks in their one order (joint count, finiteness, position,
//!   velocity and acceleration limits, then the sequence number);
//! - [`rejection`]: the one path a rejection takes — its reason's counter, then a
//!   rate-limited `CommandRejected` event whose `detail` is the reason's code.
//!
//! A process may add rules of its own *after* these (the simulator's prescribed arm cannot
//! jump: [`edm_msgs::CommandRejection::Discontinuous`]); it reports them through the same
//! [`rejection::record_rejection`].
//!
//! [`JointCommand`]: edm_msgs::JointCommand

pub mod bounds;
pub mod rejection;
pub mod validator;

pub use bounds::{JointBounds, LimitSettings};
pub use rejection::record_rejection;
pub use validator::CommandValidator;
