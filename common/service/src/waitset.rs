//! The loop's WaitSet: iceoryx2's own signal check off, the shutdown wake-up attached, typed
//! errors.

use core::time::Duration;

use edm_ipc::iceoryx2::prelude::SynchronousMultiplexing;
use edm_ipc::{
    CallbackProgression, Ipc, WaitSet, WaitSetAttachmentId, WaitSetGuard, WaitSetRunResult,
    new_waitset, shutdown_waker,
};

use crate::error::{ShellError, WaitSetError};

/// A WaitSet that wakes at once on SIGINT/SIGTERM (see [`edm_ipc::new_waitset`]): the loop
/// checks [`edm_ipc::shutdown_requested`] after each wait.
#[derive(Debug)]
pub struct LoopWaitSet {
    waitset: WaitSet<Ipc>,
}

/// A guard of one attachment; the attachment stays attached while it lives.
pub type Attachment<'w, 'a> = WaitSetGuard<'w, 'a, Ipc>;

impl LoopWaitSet {
    /// A WaitSet; attach the shutdown wake-up with [`LoopWaitSet::attach_shutdown`].
    pub fn new() -> Result<LoopWaitSet, ShellError> {
        Ok(LoopWaitSet {
            waitset: new_waitset().map_err(WaitSetError::Create)?,
        })
    }

    /// Attaches the process's shutdown wake-up; keep the guard for as long as the loop runs.
    pub fn attach_shutdown(&self) -> Result<Attachment<'_, 'static>, ShellError> {
        let waker = shutdown_waker().map_err(WaitSetError::Shutdown)?;
        self.attach(waker)
    }

    /// Attaches a listener, server, timer (anything with a descriptor) as a notification.
    pub fn attach<'w, 'a, T: SynchronousMultiplexing + core::fmt::Debug + ?Sized>(
        &'w self,
        source: &'a T,
    ) -> Result<Attachment<'w, 'a>, ShellError> {
        self.waitset
            .attach_notification(source)
            .map_err(|e| WaitSetError::Attach(e).into())
    }

    /// Waits for an event (a signal also ends the wait), calls `on_event` per attachment.
    pub fn wait(
        &self,
        on_event: impl FnMut(WaitSetAttachmentId<Ipc>) -> CallbackProgression,
    ) -> Result<WaitSetRunResult, ShellError> {
        self.waitset
            .wait_and_process_once(on_event)
            .map_err(|e| WaitSetError::Wait(e).into())
    }

    /// [`LoopWaitSet::wait`] for at most `timeout`.
    pub fn wait_timeout(
        &self,
        on_event: impl FnMut(WaitSetAttachmentId<Ipc>) -> CallbackProgression,
        timeout: Duration,
    ) -> Result<WaitSetRunResult, ShellError> {
        self.waitset
            .wait_and_process_once_with_timeout(on_event, timeout)
            .map_err(|e| WaitSetError::Wait(e).into())
    }
}
