//! `edm-sim`: the simulator process (DESIGN.md §3).
//!
//! - [`core`]: the simulator with command checks, wheel-command matching and the outgoing
//!   messages, free of IPC (what the tests drive in-process; no allocation per step);
//! - [`runner`]: the process loop (ports, the two modes, housekeeping, shutdown);
//! - [`events`]: rate-limited outgoing events and the simulator's `detail` codes;
//! - [`stats`]: run statistics (`--stats-json`);
//! - [`service_wheels`]: one wheel cluster per pipeline (the service's, or checked against it);
//! - the lockstep loop waits with `edm_os::wait_readable` (`ppoll` on the stream listeners, no
//!   allocation per wake-up).
//!
//! The crate's README (below) is the protocol for commanders, planners and experiments.
//!
#![doc = include_str!("../README.md")]

pub mod core;
pub mod events;
pub mod runner;
pub mod service_wheels;
pub mod stats;

pub use crate::core::{CoreOptions, SimCore, TimeoutAction};
pub use runner::{Mode, RunError, RunOptions, StartPolicy, WheelsCheck, run};
pub use stats::RunSummary;
