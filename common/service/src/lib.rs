//! The service shell: everything a pipeline process does around its loop, written once.
//!
//! A process of the pipeline (the disturbance service, the simulator, the planner; later a
//! recorder or a link) joins a pipeline, opens its ports, runs a loop until SIGINT/SIGTERM,
//! flushes and exits. This crate owns all of it except the loop and the ports:
//!
//! - [`args`]: the pipeline's command-line options ([`PipelineArgs`]: `--prefix`, the
//!   iceoryx2 domain options) and [`DEFAULT_PREFIX`], shared by the services and `edm`;
//!   [`args::load_model`] for a binary's `--model`;
//! - [`shell`]: [`Shell`] — the iceoryx2 node (with the start-up dead-node cleanup), the
//!   ports' [`edm_bus::Bus`], the background [`edm_ipc::DeadNodeJanitor`], the start-up and
//!   shut-down events of a [`ServiceLoop`], releasing the domain at exit;
//! - [`instance`]: one instance per role per pipeline ([`InstanceClaim`]);
//! - [`waitset`]: [`LoopWaitSet`], an iceoryx2 WaitSet with the shutdown wake-up attached and
//!   typed errors;
//! - [`stats`]: the `--stats-json` file;
//! - [`error`]: the shell's errors ([`ShellError`]).
//!
//! A process is then a core (no IPC), a loop (its ports and what it does per wake-up) and a
//! `main` of a few lines:
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use edm_msgs::{Event, Occurrence};
//! use edm_service::{ServiceLoop, Shell, ShellError};
//!
//! struct Recorder<'s> {
//!     shell: &'s mut Shell,
//!     events: edm_ipc::StreamPublisher<Event>,
//! }
//! impl ServiceLoop for Recorder<'_> {
//!     type Error = ShellError;
//!     fn shell(&mut self) -> &mut Shell { self.shell }
//!     fn push_event(&mut self, _now_ns: u64, _occurrence: Occurrence) {}
//!     fn flush(&mut self, _now_ns: u64) -> Result<(), ShellError> { Ok(()) }
//! }
//!
//! let settings = edm_ipc::IpcSettings::builder().build()?;
//! let mut shell = Shell::join("edm-record", &settings, "default")?;
//! let events = shell.open(|bus| bus.publisher::<Event>())?;
//! shell.start_janitor(edm_service::DEFAULT_DEAD_NODE_CLEANUP_NS, |_| {})?;
//! let mut state = Recorder { shell: &mut shell, events };
//! edm_service::announce_start(&mut state, edm_os::now_ns(), 0.0);
//! let result = Ok(()); // the loop, until edm_ipc::shutdown_requested()
//! edm_service::shut_down(&mut state, result)?;
//! # Ok(())
//! # }
//! ```

pub mod args;
pub mod error;
pub mod instance;
pub mod shell;
pub mod stats;
pub mod waitset;

pub use args::{DEFAULT_PREFIX, PipelineArgs, load_model};
pub use error::{ShellError, WaitSetError};
pub use instance::{InstanceClaim, InstanceError, ROLES};
pub use shell::{DEFAULT_DEAD_NODE_CLEANUP_NS, ServiceLoop, Shell, announce_start, shut_down};
pub use stats::{Percentiles, write_stats_json};
pub use waitset::LoopWaitSet;
