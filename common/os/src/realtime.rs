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

    /// `capget`/`capset` data (`_LINUX_CAPABILITY_VERSION_3`: two 32-bit words per set).
    #[repr(C)]
    struct CapHeader {
        version: u32,
        pid: i32,
    }
    #[repr(C)]
    #[derive(Clone, Copy, Default)]
    struct CapData {
        effective: u32,
        permitted: u32,
        inheritable: u32,
    }
    const CAP_VERSION_3: u32 = 0x2008_0522;
    const CAP_SYS_NICE: u32 = 23;

    /// The calling thread's capability sets (capabilities are per thread on Linux).
    fn thread_caps() -> [CapData; 2] {
        let mut header = CapHeader {
            version: CAP_VERSION_3,
            pid: 0,
        };
        let mut data = [CapData::default(); 2];
        // SAFETY: capget writes two CapData into `data`, which has room for them.
        let r = unsafe { libc::syscall(libc::SYS_capget, &mut header, data.as_mut_ptr()) };
        assert_eq!(r, 0, "capget");
        data
    }

    fn rtprio_limit() -> libc::rlimit {
        let mut l = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes one rlimit.
        assert_eq!(unsafe { libc::getrlimit(libc::RLIMIT_RTPRIO, &mut l) }, 0);
        l
    }

    fn set_rtprio_limit(l: &libc::rlimit) {
        // SAFETY: setrlimit reads one rlimit; lowering the soft limit, or raising it back up
        // to the unchanged hard limit, is always allowed.
        assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_RTPRIO, l) }, 0);
    }

    /// Both outcomes in one test (they change the process's RLIMIT_RTPRIO and must not
    /// overlap). First the refusal, made certain: a thread that dropped CAP_SYS_NICE from its
    /// effective set, with the soft RLIMIT_RTPRIO at 0, must be refused with the reason and
    /// stay SCHED_OTHER. Then, with the limits as they were, the outcome must be the one the
    /// thread's privileges predict: refused without CAP_SYS_NICE and RLIMIT_RTPRIO ≥ 1; with
    /// them it becomes SCHED_FIFO — or is refused with EPERM where a container gives its
    /// cgroup no real-time budget, which the privileges cannot show (then the message says so).
    #[test]
    fn a_thread_without_the_privilege_is_refused_and_one_with_it_becomes_sched_fifo() {
        let saved = rtprio_limit();
        let refused = std::thread::spawn(move || {
            let mut caps = thread_caps();
            caps[0].effective &= !(1 << CAP_SYS_NICE);
            let mut header = CapHeader {
                version: CAP_VERSION_3,
                pid: 0,
            };
            // SAFETY: capset reads two CapData; dropping an effective capability is allowed.
            let r = unsafe { libc::syscall(libc::SYS_capset, &mut header, caps.as_ptr()) };
            assert_eq!(r, 0, "capset");
            set_rtprio_limit(&libc::rlimit {
                rlim_cur: 0,
                rlim_max: saved.rlim_max,
            });
            let r = enter_realtime(1, false);
            set_rtprio_limit(&saved);
            // SAFETY: pid 0 is the calling thread.
            let policy = unsafe { libc::sched_getscheduler(0) };
            (r, policy)
        })
        .join()
        .expect("the thread ran");
        match refused {
            (Err(e), policy) => {
                assert_ne!(policy, libc::SCHED_FIFO);
                assert!(matches!(e, RealtimeError::Scheduling { priority: 1, .. }));
                assert!(e.to_string().contains("CAP_SYS_NICE"), "{e}");
            }
            (Ok(r), _) => panic!("an unprivileged thread became SCHED_FIFO: {r:?}"),
        }

        let outcome = std::thread::spawn(|| {
            let privileged = thread_caps()[0].effective & (1 << CAP_SYS_NICE) != 0
                || rtprio_limit().rlim_cur >= 1;
            let r = enter_realtime(1, false);
            // SAFETY: pid 0 is the calling thread.
            let policy = unsafe { libc::sched_getscheduler(0) };
            (privileged, r, policy)
        })
        .join()
        .expect("the thread ran");
        match outcome {
            (false, Ok(r), _) => panic!("became SCHED_FIFO without the privilege: {r:?}"),
            (true, Ok(r), policy) => {
                assert_eq!(policy, libc::SCHED_FIFO);
                assert_eq!(r.priority, 1);
            }
            (false, Err(e), policy) => {
                assert_ne!(policy, libc::SCHED_FIFO);
                assert!(matches!(e, RealtimeError::Scheduling { priority: 1, .. }));
            }
            (true, Err(e), _) => assert!(
                matches!(
                    e,
                    RealtimeError::Scheduling {
                        priority: 1,
                        errno: libc::EPERM
                    }
                ),
                "privileged, yet refused other than by a cgroup without real-time budget: {e}"
            ),
        }
    }
}
