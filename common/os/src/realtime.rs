//! Real-time scheduling for a loop thread: `SCHED_FIFO` at a given priority and, optionally,
//! all of the process's memory locked in RAM (`mlockall`), so that neither ordinary
//! processes nor page faults delay the loop.
//!
//! Needs privileges: `CAP_SYS_NICE` (or an `RLIMIT_RTPRIO` ≥ the priority) for the
//! scheduling class and `CAP_IPC_LOCK` (or a large enough `RLIMIT_MEMLOCK`) for locking. A
//! thread at `SCHED_FIFO` that never blocks starves everything below it on its core: use it
//! for loops that sleep every period (timer mode), not for busy polling.

/// Allowed `SCHED_FIFO` priorities (Linux: 1 lowest … 99 highest).
pub const PRIORITY_RANGE: (i32, i32) = (1, 99);

/// Why the loop could not be made real-time.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum RealtimeError {
    #[error("real-time priority {0}: must be in 1..=99 (SCHED_FIFO)")]
    InvalidPriority(i32),
    #[error(
        "SCHED_FIFO priority {priority} refused (errno {errno}): needs CAP_SYS_NICE or an \
         RLIMIT_RTPRIO of at least {priority} (e.g. `ulimit -r {priority}`, or run as root)"
    )]
    Scheduling { priority: i32, errno: i32 },
    #[error(
        "locking the process's memory (mlockall) refused (errno {errno}): needs CAP_IPC_LOCK \
         or a larger RLIMIT_MEMLOCK (`ulimit -l unlimited`)"
    )]
    LockMemory { errno: i32 },
}

/// What [`enter_realtime`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Realtime {
    pub priority: i32,
    pub memory_locked: bool,
}

fn errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

/// Locks the process's current and future memory (if `lock_memory`), then puts the calling
/// thread (only it: threads started later by it inherit the class) at `SCHED_FIFO`
/// `priority`. Nothing is changed when the priority is out of range.
pub fn enter_realtime(priority: i32, lock_memory: bool) -> Result<Realtime, RealtimeError> {
    if !(PRIORITY_RANGE.0..=PRIORITY_RANGE.1).contains(&priority) {
        return Err(RealtimeError::InvalidPriority(priority));
    }
    if lock_memory {
        // SAFETY: mlockall takes flags only and touches no memory of ours.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
            return Err(RealtimeError::LockMemory { errno: errno() });
        }
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid sched_param for the duration of the call; pid 0 is the
    // calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        return Err(RealtimeError::Scheduling {
            priority,
            errno: errno(),
        });
    }
    Ok(Realtime {
        priority,
        memory_locked: lock_memory,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_priorities_are_refused_before_any_system_call() {
        for p in [0, -1, 100, i32::MAX] {
            assert_eq!(
                enter_realtime(p, true),
                Err(RealtimeError::InvalidPriority(p))
            );
        }
    }

    #[test]
    fn a_thread_becomes_sched_fifo_or_is_told_why_not() {
        // In a thread of its own, without locking memory: the test process stays as it was.
        let outcome = std::thread::spawn(|| {
            let r = enter_realtime(1, false);
            // SAFETY: pid 0 is the calling thread.
            let policy = unsafe { libc::sched_getscheduler(0) };
            (r, policy)
        })
        .join()
        .expect("the thread ran");
        match outcome {
            (Ok(r), policy) => {
                assert_eq!(policy, libc::SCHED_FIFO);
                assert_eq!(r.priority, 1);
            }
            (Err(e), policy) => {
                assert_ne!(policy, libc::SCHED_FIFO);
                assert!(matches!(e, RealtimeError::Scheduling { priority: 1, .. }));
                assert!(e.to_string().contains("CAP_SYS_NICE"), "{e}");
            }
        }
    }
}
