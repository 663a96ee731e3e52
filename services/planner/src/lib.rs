//! The planner process (DESIGN.md §3): answers [`edm_msgs::PlanRequest`]s over iceoryx2
//! request-response on the pipeline's plan topic and, when a request asks for it, streams the
//! planned trajectory as [`edm_msgs::JointCommand`]s at a fixed rate on the pipeline's
//! joint-command topic.
//!
//! - [`request`]: a request decoded and checked into a [`request::PlanSpec`] (parse, don't
//!   validate);
//! - [`planning`]: the planning itself with edm-plan — no IPC; what tests drive in-process;
//! - [`response`]: a plan or a failure written into a [`edm_msgs::PlanResponse`];
//! - [`stream`]: the trajectory as a sequence of joint commands, one per tick;
//! - [`runner`]: the loop around them: ports, the stream timer, shutdown.
//!
//! Requests are served one at a time, in the order they arrive; planning can take from
//! milliseconds to seconds (zero-disturbance end-effector paths). A request that arrives
//! while a trajectory is being streamed stops that stream (its remaining commands are not
//! sent) before it is planned, so a commander never receives two interleaved motions.

pub mod planning;
pub mod request;
pub mod response;
pub mod runner;
pub mod stream;

pub use planning::{PlanFailure, Planned, Planner};
pub use request::{PlanSpec, RequestError};
pub use runner::{RunOptions, RunSummary, ServiceError, run};
