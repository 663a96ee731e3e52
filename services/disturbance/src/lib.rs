//! The disturbance service (DESIGN.md §3): reads joint commands from iceoryx2 shared memory,
//! computes `Z2`, its singular values and null space and the feedforward reaction-wheel
//! torque every cycle, and publishes disturbance reports, wheel commands (before and after
//! the wheel limits), saturation warnings, events and health.
//!
//! - [`config`]: settings, loaded and validated;
//! - [`validation`]: command checks (joint count, finiteness, limits, sequence);
//! - [`wheels`]: the wheel cluster as the service sees it (estimates, limits, monitor);
//! - [`cycle`]: one cycle, no IPC, no allocation — what the tests drive in-process;
//! - [`runner`]: the loop around it (timer / on-command / busy-poll), ports, housekeeping;
//! - [`stats`]: run statistics for benchmarks.

pub mod config;
pub mod cycle;
pub mod runner;
pub mod stats;
pub mod validation;
pub mod wheels;

pub use config::ServiceConfig;
pub use cycle::DisturbanceCycle;
pub use runner::{RunOptions, ServiceError, run};
