//! iceoryx2 plumbing shared by every process of the pipeline.
//!
//! - [`settings`]: the iceoryx2 config, loaded explicitly (embedded `configs/iceoryx2.toml`
//!   or a given file) with prefix / root-path overrides for isolated domains;
//! - [`node`]: nodes, dead-node cleanup, node listing; [`janitor`]: the cleanup as a
//!   background thread;
//! - [`stream`]: typed publish-subscribe streams with a wake-up event beside each;
//!   [`compat`]: what an end needs of a stream another process created first;
//! - [`rpc`]: typed request-response with wake-ups;
//! - [`shutdown`]: SIGINT/SIGTERM handling for service loops;
//! - [`waitset`]: WaitSet creation;
//! - [`permissions`]: owner-only permissions on the domain's files (iceoryx2 makes one
//!   world-writable);
//! - [`dead_domain`]: `edm cleanup`'s removal of a dead domain (refused while one lives);
//! - [`cleanup`] and [`testing`]: listing/removing a domain's files, isolated test domains.
//!
//! Payloads are `#[repr(C)]` types deriving [`ZeroCopySend`] with an explicit
//! `#[type_name("…")]` (the derive and the attribute come from iceoryx2 0.10):
//!
//! ```
//! use edm_ipc::ZeroCopySend;
//!
//! #[derive(Debug, Clone, Copy, ZeroCopySend)]
//! #[repr(C)]
//! #[type_name("edm.JointCommand.v1")]
//! struct JointCommand {
//!     seq: u64,
//!     stamp_ns: u64,
//!     q_rad: [f64; 7],
//! }
//! ```
//!
//! A 10 kHz real-time loop paced by the timerfd of `edm-os` (no WaitSet: iceoryx2 0.10's
//! `WaitSet::wait_and_process_once` allocates twice per wake-up):
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use edm_ipc::{IpcNode, IpcSettings, StreamPublisher, StreamSettings, StreamSubscriber,
//!               shutdown_requested};
//! use edm_os::{PeriodicTimer, TimerError};
//! let settings = IpcSettings::builder().env_overrides()?.build()?;
//! let node = IpcNode::create("disturbance", &settings)?;
//! let stream = StreamSettings::default();
//! let commands = StreamSubscriber::<[f64; 7]>::create(&node, "edm/cmd", &stream)?;
//! let torque = StreamPublisher::<[f64; 3]>::create(&node, "edm/torque", &stream)?;
//! let timer = PeriodicTimer::new(100_000)?; // 100 µs
//! let mut slips = 0;
//! while !shutdown_requested() {
//!     match timer.wait() {
//!         Ok(expired) => slips += expired.slips(),
//!         Err(TimerError::Interrupted) => continue, // a signal: re-check shutdown
//!         Err(e) => return Err(e.into()),
//!     }
//!     if let Some(_q) = commands.poll_latest()? {
//!         torque.publish([0.0; 3])?;
//!     }
//! }
//! // Returning drops the ports and the node, which removes their shared memory.
//! # let _ = slips;
//! # Ok(())
//! # }
//! ```
//!
//! Event-driven services (planner, RPC servers) sleep in a WaitSet instead: attach the
//! subscribers ([`StreamSubscriber::attach`]), servers and [`shutdown_waker`] to
//! [`new_waitset`], call `take_latest`/`serve` on wake, and leave the loop once
//! [`shutdown_requested`].

pub mod cleanup;
pub mod compat;
pub mod dead_domain;
pub mod global_config;
pub mod janitor;
pub mod node;
pub mod permissions;
pub mod rpc;
pub mod settings;
pub mod shutdown;
pub mod stream;
pub mod testing;
pub mod waitset;

/// The iceoryx2 service variant used everywhere: inter-process, single-threaded ports.
pub type Ipc = iceoryx2::service::ipc::Service;

pub use cleanup::{
    CleanupError, IpcFiles, list_ipc_files, release_domain_if_unused, remove_ipc_files,
};
pub use compat::{Incompatibility, StreamEnd};
pub use dead_domain::{DomainCleanup, DomainCleanupError, clean_dead_domain};
pub use janitor::{DeadNodeJanitor, JanitorEvent};
pub use node::{
    DeadNodeCleanup, IpcNode, NodeError, NodeInfo, NodeListError, NodeLiveness, cleanup_dead_nodes,
    list_nodes,
};
pub use permissions::{Restricted, accessible_to_others, restrict_domain_files};
pub use rpc::{
    HeldRequest, PendingCall, RpcCallError, RpcClient, RpcCreateError, RpcServeError, RpcServer,
    RpcSettings,
};
pub use settings::{ConfigError, ConfigSource, IpcSettings, IpcSettingsBuilder};
pub use shutdown::{
    ShutdownError, install_signal_handlers, request_shutdown, shutdown_requested, shutdown_signal,
    shutdown_waker,
};
pub use stream::{
    PolledSubscriber, PublishError, Published, SAFE_OVERFLOW, SUBSCRIBER_MAX_BORROWED_SAMPLES,
    StreamCreateError, StreamPublisher, StreamReceiveError, StreamSettings, StreamSubscriber,
    Wakeups,
};
pub use waitset::new_waitset;

/// The marker `publish_onto_zeroed` needs: all-zero bytes are a valid value of the type
/// (bytemuck's unsafe trait; implement it with a `SAFETY` note).
pub use bytemuck::Zeroable;
/// iceoryx2 itself, for what this crate does not wrap.
pub use iceoryx2;
/// Derive + trait for in-place default construction (needed by `publish_with`).
pub use iceoryx2::prelude::PlacementDefault;
/// Derive + trait for shared-memory payloads; use with `#[repr(C)]` and `#[type_name("…")]`.
pub use iceoryx2::prelude::ZeroCopySend;
pub use iceoryx2::prelude::{CallbackProgression, WaitSet, WaitSetAttachmentId, WaitSetGuard};
pub use iceoryx2::waitset::WaitSetRunResult;
