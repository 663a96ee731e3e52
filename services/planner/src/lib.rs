//! The planner process (DESIGN.md §3): answers [`edm_msgs::PlanRequest`]s over iceoryx2
//! request-response on the pipeline's plan topic and, when a request asks for it, streams the
//! planned trajectory as [`edm_msgs::JointCommand`]s at a fixed rate on the pipeline's
//! joint-command topic.
//!
//! - [`request`]: a request decoded and checked into a [`request::PlanSpec`] (parse, don't
//!   validate);
//! - [`planning`]: the planning itself with edm-plan's one entry point (the one `edm plan`
//!   calls) — no IPC; what tests drive in-process; [`worker`]: the thread it runs on;
//! - [`response`]: a plan or a failure written into a [`edm_msgs::PlanResponse`];
//! - [`stream`]: the trajectory as a sequence of joint commands, one per tick;
//! - [`runner`]: the loop around them: ports, the stream timer, shutdown.
//!
//! One plan is computed at a time, on a worker thread; planning can take from milliseconds
//! to seconds (zero-disturbance end-effector paths). Meanwhile the loop stays responsive: a
//! plan request is answered `busy`, a cancel request (`action` 1) answers the plan being
//! computed `cancelled`, a bad request is answered `invalid_request` at once, and SIGTERM ends
//! the process at once. A plan request that arrives while a trajectory is being streamed
//! stops that stream (its remaining commands are not sent) before it is planned, so a
//! commander never receives two interleaved motions.

pub mod planning;
pub mod request;
pub mod response;
pub mod runner;
pub mod stream;
pub mod worker;

pub use planning::{PlanFailure, Planner};
pub use request::{Action, PlanSpec, RequestError};
pub use runner::{RunOptions, RunSummary, ServiceError, run};
