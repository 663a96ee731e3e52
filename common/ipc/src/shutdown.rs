//! Clean shutdown on SIGINT / SIGTERM.
//!
//! How iceoryx2 0.10 handles signals: `iceoryx2_bb_posix::signal::SignalHandler` is a lazy
//! process-wide singleton. The first time anything touches it (a `WaitSet` wait or
//! `Node::wait` in `SignalHandlingMode::HandleTerminationRequests`, or the creation of a
//! zeroed shared-memory segment), it installs a handler that only stores the *last* signal
//! number for SIGINT, SIGTERM and ten other signals (SIGQUIT, SIGTSTP, SIGCONT, SIGUSR1, …).
//! `SignalHandler::termination_requested()` then *consumes* that value. Consequences:
//! - before that first touch, SIGTERM still kills the process with its shared memory left
//!   behind;
//! - a later SIGCONT/SIGURG overwrites a pending SIGTERM, and creating a segment resets it
//!   (`call_and_fetch`), so a termination request can be lost;
//! - only one caller sees a request (whoever consumes it first).
//!
//! This module therefore makes iceoryx2 install its handler first and then installs its own
//! SIGINT/SIGTERM handler on top, which (async-signal-safely) latches a flag that is never
//! reset, writes an eventfd that a `WaitSet` can wait on, and chains to iceoryx2's handler so
//! iceoryx2's own signal reporting keeps working. A service loop checks
//! [`shutdown_requested`] after every wake, returns, and drops its ports and node, which
//! removes their shared memory.

use core::sync::atomic::{AtomicBool, AtomicI32, AtomicUsize, Ordering};
use std::sync::OnceLock;

use iceoryx2::prelude::{FileDescriptor, FileDescriptorBased, SynchronousMultiplexing};
use iceoryx2_bb_posix::signal::{NonFatalFetchableSignal, SignalHandler};

/// Why the signal handlers or the wake-up descriptor could not be set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ShutdownError {
    /// `eventfd` failed with this errno.
    #[error("eventfd for the shutdown wake-up failed with errno {0}")]
    EventFd(i32),
    /// `sigaction` failed for this signal with this errno.
    #[error("sigaction({signal}) failed with errno {errno}")]
    Sigaction {
        /// The signal number.
        signal: i32,
        /// The errno.
        errno: i32,
    },
}

static SHUTDOWN: AtomicBool = AtomicBool::new(false);
static SIGNAL: AtomicI32 = AtomicI32::new(0);
static WAKE_FD: AtomicI32 = AtomicI32::new(-1);
static PREVIOUS_SIGINT: AtomicUsize = AtomicUsize::new(libc::SIG_DFL);
static PREVIOUS_SIGTERM: AtomicUsize = AtomicUsize::new(libc::SIG_DFL);
static INSTALLED: OnceLock<Result<(), ShutdownError>> = OnceLock::new();
static WAKER: OnceLock<ShutdownWaker> = OnceLock::new();

/// Installs the SIGINT/SIGTERM handlers once per process (later calls return the first
/// result). [`crate::IpcNode::create`] calls it, so every process that has a node has them.
pub fn install_signal_handlers() -> Result<(), ShutdownError> {
    *INSTALLED.get_or_init(install)
}

/// True once SIGINT or SIGTERM arrived or [`request_shutdown`] was called. Stays true.
/// One atomic load: safe in the real-time loop.
pub fn shutdown_requested() -> bool {
    SHUTDOWN.load(Ordering::Acquire)
}

/// The signal that requested the shutdown (`libc::SIGINT` / `libc::SIGTERM`), or `None`
/// (no request, or [`request_shutdown`]).
pub fn shutdown_signal() -> Option<i32> {
    match SIGNAL.load(Ordering::Acquire) {
        0 => None,
        signal => Some(signal),
    }
}

/// Requests a shutdown from the program itself (a "stop" command, a fatal error in another
/// thread): same effect as SIGTERM, without a signal.
pub fn request_shutdown() {
    SHUTDOWN.store(true, Ordering::Release);
    wake();
}

/// The descriptor that becomes readable, and stays readable, once a shutdown is requested.
/// Attach it to a `WaitSet` so that a loop blocked without timeout wakes up at once:
/// `waitset.attach_notification(shutdown_waker()?)`.
pub fn shutdown_waker() -> Result<&'static ShutdownWaker, ShutdownError> {
    install_signal_handlers()?;
    WAKER.get().ok_or(ShutdownError::EventFd(libc::EBADF))
}

/// An eventfd written by the signal handler; see [`shutdown_waker`].
#[derive(Debug)]
pub struct ShutdownWaker {
    fd: FileDescriptor,
}

impl FileDescriptorBased for ShutdownWaker {
    fn file_descriptor(&self) -> &FileDescriptor {
        &self.fd
    }
}

impl SynchronousMultiplexing for ShutdownWaker {}

fn install() -> Result<(), ShutdownError> {
    // iceoryx2 installs its capturing handlers lazily and unconditionally when its
    // SignalHandler is first used; make that happen now so that ours, installed below,
    // stays on top. A signal it captured before now is carried over.
    if let Some(signal) = SignalHandler::last_signal() {
        match signal {
            NonFatalFetchableSignal::Interrupt => latch(libc::SIGINT),
            NonFatalFetchableSignal::Terminate => latch(libc::SIGTERM),
            _ => {}
        }
    }

    // SAFETY: plain syscall without pointers.
    let raw = unsafe { libc::eventfd(0, libc::EFD_NONBLOCK | libc::EFD_CLOEXEC) };
    if raw < 0 {
        return Err(ShutdownError::EventFd(last_errno()));
    }
    let fd = FileDescriptor::new(raw).ok_or(ShutdownError::EventFd(libc::EBADF))?;
    // Only `install` (run once) sets WAKER, so `set` cannot fail here.
    let _ = WAKER.set(ShutdownWaker { fd });
    WAKE_FD.store(raw, Ordering::Release);
    if SHUTDOWN.load(Ordering::Acquire) {
        wake();
    }

    replace_handler(libc::SIGINT, &PREVIOUS_SIGINT)?;
    replace_handler(libc::SIGTERM, &PREVIOUS_SIGTERM)?;
    Ok(())
}

fn replace_handler(signal: i32, previous: &AtomicUsize) -> Result<(), ShutdownError> {
    // SAFETY: an all-zero `sigaction` is a valid value (no handler, empty mask, no flags,
    // no restorer); the fields that matter are set below.
    let mut action: libc::sigaction = unsafe { core::mem::zeroed() };
    action.sa_sigaction = on_termination_signal as extern "C" fn(libc::c_int) as usize;
    // No SA_RESTART: blocking calls (epoll, poll, read) return EINTR so the loop re-checks.
    action.sa_flags = 0;
    // SAFETY: `sa_mask` is a valid sigset_t owned by `action`.
    unsafe { libc::sigemptyset(&mut action.sa_mask) };
    // SAFETY: as above, all-zero is a valid `sigaction` to receive the old action.
    let mut old: libc::sigaction = unsafe { core::mem::zeroed() };
    // Publish "no previous handler" before ours can run; fixed up right after.
    previous.store(libc::SIG_DFL, Ordering::Release);
    // SAFETY: both pointers refer to valid sigaction values; the handler only performs
    // async-signal-safe operations (atomics, write(2), and the chained handler).
    let rc = unsafe { libc::sigaction(signal, &action, &mut old) };
    if rc != 0 {
        return Err(ShutdownError::Sigaction {
            signal,
            errno: last_errno(),
        });
    }
    // A SA_SIGINFO handler has another signature: never chain to that.
    let chained = if old.sa_flags & libc::SA_SIGINFO != 0 {
        libc::SIG_DFL
    } else {
        old.sa_sigaction
    };
    previous.store(chained, Ordering::Release);
    Ok(())
}

fn latch(signal: i32) {
    SIGNAL.store(signal, Ordering::Release);
    SHUTDOWN.store(true, Ordering::Release);
}

/// Makes the eventfd readable. Async-signal-safe (atomics and write(2) only).
fn wake() {
    let fd = WAKE_FD.load(Ordering::Acquire);
    if fd >= 0 {
        let one: u64 = 1;
        // SAFETY: `fd` is the eventfd kept open for the life of the process in WAKER;
        // the buffer is a valid u64. A full counter (EAGAIN) is fine: it is readable anyway.
        unsafe {
            libc::write(
                fd,
                (&raw const one).cast::<libc::c_void>(),
                core::mem::size_of::<u64>(),
            )
        };
    }
}

extern "C" fn on_termination_signal(signal: libc::c_int) {
    // SAFETY: __errno_location returns this thread's errno; saved and restored so that
    // the interrupted code does not see our write(2)'s errno.
    let saved_errno = unsafe { *libc::__errno_location() };
    latch(signal);
    wake();
    let previous = match signal {
        libc::SIGINT => PREVIOUS_SIGINT.load(Ordering::Acquire),
        _ => PREVIOUS_SIGTERM.load(Ordering::Acquire),
    };
    if previous != libc::SIG_DFL && previous != libc::SIG_IGN {
        // SAFETY: `previous` came from sigaction as a non-SA_SIGINFO handler (checked when
        // stored), i.e. an `extern "C" fn(c_int)`; here it is iceoryx2's capture handler.
        let handler: extern "C" fn(libc::c_int) = unsafe { core::mem::transmute(previous) };
        handler(signal);
    }
    // SAFETY: see above.
    unsafe { *libc::__errno_location() = saved_errno };
}

fn last_errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}
