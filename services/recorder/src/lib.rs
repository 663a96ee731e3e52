//! The recorder: a separate process (never inside a real-time loop) that joins a pipeline
//! and writes every topic to an MCAP file (`edm-recording`).
//!
//! - [`receive`]: the subscribers, the clock mapping, the samples handed to the writer;
//! - [`spool`]: the preallocated, bounded spool between receipt and the writer;
//! - [`runner`]: the loop on the service shell and the writer thread;
//! - [`cli`]: the command-line options, shared by `edm-record` and `edm record`.

pub mod cli;
pub mod receive;
pub mod runner;
pub mod spool;

pub use runner::{RecordError, RecordOptions, RecordSummary, record};
