//! What can go wrong in the shell (each cause once: the binaries print the chain).

use edm_bus::BusError;
use edm_ipc::iceoryx2::waitset::{WaitSetAttachmentError, WaitSetCreateError, WaitSetRunError};
use edm_ipc::{NodeError, ShutdownError};

use crate::instance::InstanceError;

/// Why joining a pipeline, a helper thread, the WaitSet or the exit failed.
#[derive(Debug, thiserror::Error)]
pub enum ShellError {
    #[error(transparent)]
    Node(#[from] NodeError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Instance(#[from] InstanceError),
    #[error("starting the dead-node cleanup thread")]
    Janitor(#[source] std::io::Error),
    #[error(transparent)]
    WaitSet(#[from] WaitSetError),
    #[error("encoding the run statistics as JSON")]
    StatsJson(#[source] serde_json::Error),
    #[error("writing the run statistics to {path}")]
    StatsFile {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// Why the loop's WaitSet failed.
#[derive(Debug, thiserror::Error)]
pub enum WaitSetError {
    #[error("creating the WaitSet")]
    Create(#[source] WaitSetCreateError),
    #[error("attaching to the WaitSet")]
    Attach(#[source] WaitSetAttachmentError),
    #[error("the shutdown wake-up")]
    Shutdown(#[source] ShutdownError),
    #[error("waiting in the WaitSet")]
    Wait(#[source] WaitSetRunError),
}
