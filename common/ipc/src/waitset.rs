//! WaitSet creation for service loops.

use iceoryx2::prelude::{SignalHandlingMode, WaitSet, WaitSetBuilder};
use iceoryx2::waitset::WaitSetCreateError;

use crate::Ipc;

/// A WaitSet for a service loop, with iceoryx2's own signal check disabled.
///
/// With `SignalHandlingMode::HandleTerminationRequests` every wait would lock iceoryx2's
/// global signal-handler mutex and *consume* the pending signal. Loops built on this crate
/// instead check [`crate::shutdown_requested`] after each wake (one atomic load) and may
/// attach [`crate::shutdown_waker`] to wake at once; SIGINT/SIGTERM also interrupt the wait
/// (`WaitSetRunResult::Interrupt`).
pub fn new_waitset() -> Result<WaitSet<Ipc>, WaitSetCreateError> {
    WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
}
