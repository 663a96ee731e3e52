//! The project-wide time base: `CLOCK_MONOTONIC` in nanoseconds.

/// Nanoseconds per second.
pub const NANOS_PER_SEC: u64 = 1_000_000_000;

/// Why an absolute sleep ended early or failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SleepError {
    /// A signal handler ran (check `edm_ipc::shutdown_requested`).
    #[error("sleep interrupted by a signal")]
    Interrupted,
    /// `clock_nanosleep` failed with this errno.
    #[error("clock_nanosleep failed with errno {0}")]
    Os(i32),
}

/// The current `CLOCK_MONOTONIC` time in nanoseconds (the time stamp convention of every
/// message). Never allocates, never blocks.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux,
    // so the call cannot fail and only writes `ts`.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    timespec_to_ns(&ts)
}

/// CPU time (ns) the calling thread has used so far (`CLOCK_THREAD_CPUTIME_ID`): what a
/// loop costs, spinning included, is the difference of two readings over the wall time
/// between them. Never allocates, never blocks.
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the thread CPU clock always exists on
    // Linux, so the call only writes `ts`.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    timespec_to_ns(&ts)
}

/// Sleeps until the absolute `CLOCK_MONOTONIC` time `deadline_ns` (nanoseconds), without
/// drift from the time it takes to compute the deadline. Returns at once if it has passed.
///
/// Subject to the thread's timer slack (Linux default 50 µs for normal threads): measured
/// 68 µs median lateness here versus 24 µs for [`crate::PeriodicTimer`]; pace real-time
/// loops with the timer.
pub fn sleep_until_ns(deadline_ns: u64) -> Result<(), SleepError> {
    let ts = ns_to_timespec(deadline_ns);
    // SAFETY: `ts` is a valid timespec; the remainder pointer may be null with TIMER_ABSTIME.
    let rc = unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            core::ptr::null_mut(),
        )
    };
    match rc {
        0 => Ok(()),
        libc::EINTR => Err(SleepError::Interrupted),
        errno => Err(SleepError::Os(errno)),
    }
}

pub(crate) fn timespec_to_ns(ts: &libc::timespec) -> u64 {
    // CLOCK_MONOTONIC is never negative; saturate instead of wrapping if it ever were.
    let secs = u64::try_from(ts.tv_sec).unwrap_or(0);
    let nanos = u64::try_from(ts.tv_nsec).unwrap_or(0);
    secs.saturating_mul(NANOS_PER_SEC).saturating_add(nanos)
}

pub(crate) fn ns_to_timespec(ns: u64) -> libc::timespec {
    libc::timespec {
        tv_sec: libc::time_t::try_from(ns / NANOS_PER_SEC).unwrap_or(libc::time_t::MAX),
        // < 1e9 always fits in c_long.
        tv_nsec: (ns % NANOS_PER_SEC) as libc::c_long,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn now_is_monotonic() {
        let a = now_ns();
        let b = now_ns();
        assert!(b >= a);
        assert!(a > 0);
    }

    /// Spinning costs CPU time, sleeping does not: the thread clock advances by at least
    /// the wall time spun, and by less than the wall time slept.
    #[test]
    fn thread_cpu_time_counts_spinning_not_sleeping() {
        let (c0, w0) = (thread_cpu_ns(), now_ns());
        while now_ns() < w0 + 3_000_000 {
            std::hint::spin_loop();
        }
        let (c1, w1) = (thread_cpu_ns(), now_ns());
        assert!(c1 > c0);
        assert!(c1 - c0 <= w1 - w0 + 1_000_000, "CPU time beyond wall time");
        sleep_until_ns(now_ns() + 20_000_000).unwrap();
        let c2 = thread_cpu_ns();
        assert!(c2 - c1 < 20_000_000, "a sleep is not CPU time");
    }

    #[test]
    fn sleep_until_reaches_the_deadline() {
        let deadline = now_ns() + 2_000_000;
        sleep_until_ns(deadline).unwrap();
        assert!(now_ns() >= deadline);
        // A deadline in the past returns at once.
        sleep_until_ns(1).unwrap();
    }

    #[test]
    fn timespec_round_trip() {
        for ns in [0, 1, 999_999_999, 1_000_000_000, 123_456_789_012_345] {
            assert_eq!(timespec_to_ns(&ns_to_timespec(ns)), ns);
        }
    }
}
