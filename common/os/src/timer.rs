//! A `CLOCK_MONOTONIC` timerfd with a nanosecond period, attachable to an iceoryx2 WaitSet.
//!
//! `WaitSet::attach_interval` has millisecond resolution and merges missed ticks; this
//! timer keeps the period exact (the kernel re-arms it on an absolute grid) and reports how
//! many periods expired since the last read, so a real-time loop can count its slips.
//! iceoryx2 0.10 attaches anything that implements
//! [`SynchronousMultiplexing`] (a marker over [`FileDescriptorBased`]).

use iceoryx2_bb_posix::file_descriptor::{FileDescriptor, FileDescriptorBased};
use iceoryx2_bb_posix::file_descriptor_set::SynchronousMultiplexing;

use crate::clock::{now_ns, ns_to_timespec};

/// Why the timer could not be created or read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TimerError {
    /// A period of zero would disarm the timer.
    #[error("timer period must be > 0 ns")]
    ZeroPeriod,
    /// `timerfd_create` failed with this errno.
    #[error("timerfd_create failed with errno {0}")]
    Create(i32),
    /// `timerfd_settime` failed with this errno.
    #[error("timerfd_settime failed with errno {0}")]
    Arm(i32),
    /// Reading the expiration count failed with this errno.
    #[error("reading the timerfd failed with errno {0}")]
    Read(i32),
    /// Waiting for the timer (poll) failed with this errno.
    #[error("poll on the timerfd failed with errno {0}")]
    Wait(i32),
    /// A signal interrupted the wait (check `edm_ipc::shutdown_requested`).
    #[error("wait on the timer interrupted by a signal")]
    Interrupted,
}

/// What one read of the timer found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Expirations {
    /// Periods that ended since the previous read (≥ 1 when the timer had fired).
    pub count: u64,
}

impl Expirations {
    /// Periods that ended without being served: `count − 1` (0 when on time).
    pub fn slips(&self) -> u64 {
        self.count.saturating_sub(1)
    }
}

/// A periodic `CLOCK_MONOTONIC` timer (timerfd, non-blocking, close-on-exec).
///
/// Attach it with `waitset.attach_notification(&timer)`; on wake call
/// [`PeriodicTimer::read`] to learn how many periods passed.
#[derive(Debug)]
pub struct PeriodicTimer {
    // Owns the descriptor and closes it on drop; `raw` is the same number, kept for the
    // libc calls.
    fd: FileDescriptor,
    raw: i32,
    period_ns: u64,
    first_expiry_ns: u64,
}

impl PeriodicTimer {
    /// A timer whose first expiry is one period from now. `period_ns` in nanoseconds
    /// (100 µs = 100_000 for a 10 kHz loop).
    pub fn new(period_ns: u64) -> Result<Self, TimerError> {
        Self::starting_at(now_ns().saturating_add(period_ns), period_ns)
    }

    /// A timer that first expires at the absolute `CLOCK_MONOTONIC` time `first_expiry_ns`
    /// and then every `period_ns` nanoseconds (phase-locked to that grid).
    pub fn starting_at(first_expiry_ns: u64, period_ns: u64) -> Result<Self, TimerError> {
        if period_ns == 0 {
            return Err(TimerError::ZeroPeriod);
        }
        let timer = Self::create(period_ns, first_expiry_ns)?;
        // An all-zero it_value would disarm the timer; 1 ns is "already due".
        timer.set(first_expiry_ns.max(1), period_ns)?;
        Ok(timer)
    }

    /// A disarmed one-shot timer (period 0), armed later by [`PeriodicTimer::arm_once_at`]:
    /// the sleep half of [`crate::HybridTimer`].
    pub(crate) fn one_shot_disarmed() -> Result<Self, TimerError> {
        Self::create(0, 0)
    }

    /// (Re-)arms the timer to expire once at the absolute `CLOCK_MONOTONIC` time
    /// `expiry_ns` (no period), clearing any expiration not yet read. One syscall.
    pub(crate) fn arm_once_at(&self, expiry_ns: u64) -> Result<(), TimerError> {
        self.set(expiry_ns.max(1), 0)
    }

    fn create(period_ns: u64, first_expiry_ns: u64) -> Result<Self, TimerError> {
        // SAFETY: plain syscall without pointers.
        let raw = unsafe {
            libc::timerfd_create(
                libc::CLOCK_MONOTONIC,
                libc::TFD_NONBLOCK | libc::TFD_CLOEXEC,
            )
        };
        if raw < 0 {
            return Err(TimerError::Create(errno()));
        }
        let fd = FileDescriptor::new(raw).ok_or(TimerError::Create(libc::EBADF))?;
        Ok(Self {
            fd,
            raw,
            period_ns,
            first_expiry_ns,
        })
    }

    fn set(&self, expiry_ns: u64, period_ns: u64) -> Result<(), TimerError> {
        let spec = libc::itimerspec {
            it_interval: ns_to_timespec(period_ns),
            it_value: ns_to_timespec(expiry_ns),
        };
        // SAFETY: `raw` is our open timerfd (owned by `fd`); `spec` is a valid itimerspec;
        // the old-value pointer may be null.
        let rc = unsafe {
            libc::timerfd_settime(
                self.raw,
                libc::TFD_TIMER_ABSTIME,
                &spec,
                core::ptr::null_mut(),
            )
        };
        if rc < 0 {
            return Err(TimerError::Arm(errno()));
        }
        Ok(())
    }

    /// The period in nanoseconds.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The absolute `CLOCK_MONOTONIC` time (ns) of the first expiry; expiry `k` (1-based)
    /// is at `first_expiry_ns + (k − 1) · period_ns`.
    pub fn first_expiry_ns(&self) -> u64 {
        self.first_expiry_ns
    }

    /// Reads and resets the expiration count without blocking: `None` when no period ended
    /// since the last read. No allocation, one `read` syscall.
    pub fn read(&self) -> Result<Option<Expirations>, TimerError> {
        let mut count: u64 = 0;
        // SAFETY: `raw` is our open timerfd; the buffer is a valid, writable u64 of exactly
        // the 8 bytes a timerfd read returns.
        let n = unsafe {
            libc::read(
                self.raw,
                (&raw mut count).cast::<libc::c_void>(),
                core::mem::size_of::<u64>(),
            )
        };
        if n == core::mem::size_of::<u64>() as isize {
            return Ok(Some(Expirations { count }));
        }
        match errno() {
            libc::EAGAIN => Ok(None),
            libc::EINTR => Err(TimerError::Interrupted),
            e => Err(TimerError::Read(e)),
        }
    }

    /// Blocks until at least one period has ended (without a WaitSet) and returns the count.
    pub fn wait(&self) -> Result<Expirations, TimerError> {
        loop {
            if let Some(expirations) = self.read()? {
                return Ok(expirations);
            }
            let mut pfd = libc::pollfd {
                fd: self.raw,
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd; infinite timeout.
            let rc = unsafe { libc::poll(&mut pfd, 1, -1) };
            if rc < 0 {
                return match errno() {
                    libc::EINTR => Err(TimerError::Interrupted),
                    e => Err(TimerError::Wait(e)),
                };
            }
        }
    }
}

impl FileDescriptorBased for PeriodicTimer {
    fn file_descriptor(&self) -> &FileDescriptor {
        &self.fd
    }
}

impl SynchronousMultiplexing for PeriodicTimer {}

fn errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::sleep_until_ns;

    const MS: u64 = 1_000_000;

    #[test]
    fn zero_period_is_rejected() {
        assert_eq!(PeriodicTimer::new(0).unwrap_err(), TimerError::ZeroPeriod);
    }

    #[test]
    fn no_expiration_before_the_first_deadline() {
        let start = now_ns();
        let timer = PeriodicTimer::starting_at(start + 10_000 * MS, MS).unwrap();
        assert_eq!(timer.read().unwrap(), None);
    }

    /// The count read at time t must be the number of grid points in (previous read, t]:
    /// checked against CLOCK_MONOTONIC, so it holds however slow the machine is.
    #[test]
    fn expirations_match_elapsed_periods() {
        let period = MS;
        let first = now_ns() + period;
        let timer = PeriodicTimer::starting_at(first, period).unwrap();
        sleep_until_ns(first + 10 * period + period / 2).unwrap();
        let before = now_ns();
        let got = timer.read().unwrap().unwrap();
        let after = now_ns();
        let expected = |t: u64| (t - first) / period + 1;
        assert!(got.count >= expected(before) && got.count <= expected(after));
        assert!(got.count >= 11);
        assert_eq!(got.slips(), got.count - 1);
    }

    #[test]
    fn ten_khz_period_counts_every_period() {
        let period = 100_000; // 100 µs = 10 kHz
        let timer = PeriodicTimer::new(period).unwrap();
        let first = timer.first_expiry_ns();
        let mut total = 0;
        let mut wakes = 0;
        while total < 200 {
            total += timer.wait().unwrap().count;
            wakes += 1;
        }
        // Read once more right now: everything due up to now has been counted exactly once.
        let before = now_ns();
        total += timer.read().unwrap().map_or(0, |e| e.count);
        let after = now_ns();
        let expected = |t: u64| (t - first) / period + 1;
        assert!(total >= expected(before) && total <= expected(after));
        assert!(wakes <= total);
    }

    /// One wait with a (hang-guard) timeout far above the 1 ms period: it must return for
    /// the timer's descriptor, and the count read then is at least one expiration.
    #[test]
    fn wakes_a_waitset() {
        use iceoryx2::prelude::{WaitSetBuilder, ipc};
        let timer = PeriodicTimer::new(MS).unwrap();
        let waitset = WaitSetBuilder::new().create::<ipc::Service>().unwrap();
        let guard = waitset.attach_notification(&timer).unwrap();
        let mut seen = 0;
        let mut woken = false;
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    if id.has_event_from(&guard) {
                        woken = true;
                        seen += timer.read().unwrap().map_or(0, |e| e.count);
                    }
                    iceoryx2::prelude::CallbackProgression::Continue
                },
                std::time::Duration::from_secs(60),
            )
            .unwrap();
        assert!(woken, "the wait returned without the timer's event");
        assert!(seen >= 1, "woken by the timer, yet no expiration counted");
    }
}
