//! iceoryx2 plumbing shared by every process of the pipeline.
//!
//! - [`settings`]: the iceoryx2 config, loaded explicitly (embedded `configs/iceoryx2.toml`
//!   or a given file) with prefix / root-path overrides for isolated domains;
//! - [`node`]: nodes, dead-node cleanup, node listing;
//! - [`stream`]: typed publish-subscribe streams with a wake-up event beside each;
//! - [`rpc`]: typed request-response with wake-ups;
//! - [`timer`] and [`clock`]: a nanosecond timerfd for the real-time loop, `now_ns`;
//! - [`shutdown`]: SIGINT/SIGTERM handling for service loops;
//! - [`waitset`]: WaitSet creation;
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
//! A service loop:
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use edm_ipc::{CallbackProgression, IpcNode, IpcSettings, PeriodicTimer, StreamSettings,
//!               StreamSubscriber, new_waitset, shutdown_requested};
//! let settings = IpcSettings::builder().env_overrides()?.build()?;
//! let node = IpcNode::create("disturbance", &settings)?;
//! let commands = StreamSubscriber::<u64>::create(&node, "edm/cmd", &StreamSettings::default())?;
//! let timer = PeriodicTimer::new(100_000)?; // 10 kHz
//! let waitset = new_waitset()?;
//! let tick = waitset.attach_notification(&timer)?;
//! let _cmd = commands.attach(&waitset)?;
//! while !shutdown_requested() {
//!     waitset.wait_and_process_once(|id| {
//!         if id.has_event_from(&tick) {
//!             if let Ok(Some(expired)) = timer.read() {
//!                 let _slips = expired.slips();
//!                 let _latest = commands.take_latest();
//!             }
//!         }
//!         CallbackProgression::Continue
//!     })?;
//! }
//! // dropping ports and node removes their shared memory
//! # Ok(())
//! # }
//! ```

pub mod cleanup;
pub mod clock;
pub mod node;
pub mod rpc;
pub mod settings;
pub mod shutdown;
pub mod stream;
pub mod testing;
pub mod timer;
pub mod waitset;

/// The iceoryx2 service variant used everywhere: inter-process, single-threaded ports.
pub type Ipc = iceoryx2::service::ipc::Service;

pub use cleanup::{CleanupError, IpcFiles, list_ipc_files, remove_ipc_files};
pub use clock::{SleepError, now_ns, sleep_until_ns};
pub use node::{
    DeadNodeCleanup, IpcNode, NodeError, NodeInfo, NodeListError, NodeLiveness, cleanup_dead_nodes,
    list_nodes,
};
pub use rpc::{
    PendingCall, RpcCallError, RpcClient, RpcCreateError, RpcServeError, RpcServer, RpcSettings,
};
pub use settings::{ConfigError, ConfigSource, IpcSettings, IpcSettingsBuilder};
pub use shutdown::{
    ShutdownError, install_signal_handlers, request_shutdown, shutdown_requested, shutdown_signal,
    shutdown_waker,
};
pub use stream::{
    PublishError, Published, StreamCreateError, StreamPublisher, StreamReceiveError,
    StreamSettings, StreamSubscriber, Wakeups,
};
pub use timer::{Expirations, PeriodicTimer, TimerError};
pub use waitset::new_waitset;

/// iceoryx2 itself, for what this crate does not wrap.
pub use iceoryx2;
/// Derive + trait for in-place default construction (needed by `publish_with`).
pub use iceoryx2::prelude::PlacementDefault;
/// Derive + trait for shared-memory payloads; use with `#[repr(C)]` and `#[type_name("…")]`.
pub use iceoryx2::prelude::ZeroCopySend;
pub use iceoryx2::prelude::{CallbackProgression, WaitSet, WaitSetAttachmentId, WaitSetGuard};
pub use iceoryx2::waitset::WaitSetRunResult;
