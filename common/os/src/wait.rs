//! Waiting on a few file descriptors (stream listeners, the shutdown eventfd) with a
//! nanosecond timeout: one `ppoll(2)`, no allocation.
//!
//! The simulator's lockstep loop sleeps here instead of in an iceoryx2 WaitSet: iceoryx2 0.10's
//! `WaitSet::wait_and_process_once` allocates twice per wake-up (notes/ipc.md), and lockstep
//! wakes at least twice per step.

use iceoryx2_bb_posix::file_descriptor::FileDescriptorBased;

/// Most descriptors one wait watches.
pub const MAX_FDS: usize = 4;

/// How a wait ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Woke {
    /// At least one descriptor is readable.
    Ready,
    /// The timeout passed.
    Timeout,
    /// A signal arrived (check `edm_ipc::shutdown_requested`).
    Interrupted,
}

/// `ppoll` failed with this errno.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("ppoll failed with errno {0}")]
pub struct WaitError(pub i32);

/// The raw descriptor of an iceoryx2 listener, timer or eventfd, for [`wait_readable`].
pub fn raw_fd(source: &impl FileDescriptorBased) -> i32 {
    // SAFETY: only reads the number of a descriptor `source` owns and keeps open while it
    // lives; the caller polls it only while `source` is alive.
    unsafe { source.file_descriptor().native_handle() }
}

/// Blocks until one of `fds` (at most [`MAX_FDS`]; extra ones are ignored) is readable or
/// `timeout_ns` passed (`None`: no timeout).
pub fn wait_readable(fds: &[i32], timeout_ns: Option<u64>) -> Result<Woke, WaitError> {
    let mut pfds = [libc::pollfd {
        fd: -1,
        events: 0,
        revents: 0,
    }; MAX_FDS];
    let n = fds.len().min(MAX_FDS);
    for (p, fd) in pfds.iter_mut().zip(fds) {
        p.fd = *fd;
        p.events = libc::POLLIN;
    }
    let ts = timeout_ns.map(|ns| libc::timespec {
        tv_sec: (ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (ns % 1_000_000_000) as libc::c_long,
    });
    let ts_ptr = ts
        .as_ref()
        .map_or(core::ptr::null(), |t| t as *const libc::timespec);
    // SAFETY: `pfds` holds `n ≤ MAX_FDS` initialised pollfd entries; `ts_ptr` is null or
    // points at a timespec that outlives the call; a null sigmask keeps the signal mask.
    let rc = unsafe {
        libc::ppoll(
            pfds.as_mut_ptr(),
            n as libc::nfds_t,
            ts_ptr,
            core::ptr::null(),
        )
    };
    if rc > 0 {
        return Ok(Woke::Ready);
    }
    if rc == 0 {
        return Ok(Woke::Timeout);
    }
    match std::io::Error::last_os_error().raw_os_error() {
        Some(libc::EINTR) => Ok(Woke::Interrupted),
        Some(e) => Err(WaitError(e)),
        None => Err(WaitError(0)),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn times_out_and_sees_a_readable_descriptor() {
        // A timer that cannot expire during the test: the short wait must time out.
        let idle = crate::PeriodicTimer::new(60_000_000_000).unwrap();
        assert_eq!(
            wait_readable(&[raw_fd(&idle)], Some(100_000)).unwrap(),
            Woke::Timeout
        );
        // A 1 ms timer: the wait returns Ready because it expired (the timerfd has a count),
        // not because the generous bound ran out.
        let short = crate::PeriodicTimer::new(1_000_000).unwrap();
        assert_eq!(
            wait_readable(&[raw_fd(&short)], Some(60_000_000_000)).unwrap(),
            Woke::Ready
        );
        let expired = short
            .read()
            .unwrap()
            .expect("a readable timerfd has expirations");
        assert!(expired.count >= 1);
        assert_eq!(wait_readable(&[], Some(1_000)).unwrap(), Woke::Timeout);
    }
}
