//! The lowest scheduling class for background work (encoding, compression, file I/O) that
//! shares a small machine with real-time loops: `SCHED_IDLE`, so the thread runs only on CPU
//! time no ordinary or real-time thread wants, and a woken loop preempts it at once.
//!
//! Unlike raising a thread's class, lowering it needs no privilege; where `SCHED_IDLE` is
//! refused anyway (a seccomp filter, an old kernel) the thread falls back to nice 19.

/// What [`enter_background`] made of the calling thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    /// `SCHED_IDLE`: runs only when a CPU has nothing else to do.
    Idle,
    /// `SCHED_IDLE` was refused (its `errno`); the thread runs at nice 19 in `SCHED_OTHER`.
    Nice19 { errno: i32 },
    /// Both were refused (`errno` of each): the thread's class is unchanged.
    Unchanged { idle_errno: i32, nice_errno: i32 },
}

impl Background {
    /// A short name for logs and summaries (`SCHED_IDLE`, `nice 19`, `unchanged`).
    pub fn name(&self) -> &'static str {
        match self {
            Background::Idle => "SCHED_IDLE",
            Background::Nice19 { .. } => "nice 19",
            Background::Unchanged { .. } => "unchanged",
        }
    }
}

fn errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

/// Puts the calling thread (only it; threads it starts later inherit the class) into
/// `SCHED_IDLE`, or nice 19 if that is refused. Never fails: the outcome says what happened.
pub fn enter_background() -> Background {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid sched_param for the call; pid 0 is the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) } == 0 {
        return Background::Idle;
    }
    let idle_errno = errno();
    // SAFETY: setpriority on the calling thread (who = 0: Linux applies PRIO_PROCESS to the
    // thread) touches no memory of ours.
    if unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 19) } == 0 {
        return Background::Nice19 { errno: idle_errno };
    }
    Background::Unchanged {
        idle_errno,
        nice_errno: errno(),
    }
}

/// The calling thread's scheduling policy (`libc::SCHED_*`), or `None` if it cannot be read.
pub fn current_policy() -> Option<i32> {
    // SAFETY: pid 0 is the calling thread; the call reads nothing of ours.
    let p = unsafe { libc::sched_getscheduler(0) };
    (p >= 0).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thread_enters_sched_idle_without_privilege_and_others_keep_their_class() {
        let before = current_policy();
        let (outcome, policy) = std::thread::spawn(|| (enter_background(), current_policy()))
            .join()
            .expect("the thread ran");
        assert_eq!(outcome, Background::Idle, "{outcome:?}");
        assert_eq!(policy, Some(libc::SCHED_IDLE));
        assert_eq!(outcome.name(), "SCHED_IDLE");
        // Only the calling thread changed.
        assert_eq!(current_policy(), before);
        // A thread started by an idle thread is idle too (the encoder's helpers, if any).
        let inherited = std::thread::spawn(|| {
            enter_background();
            std::thread::spawn(current_policy).join().ok().flatten()
        })
        .join()
        .expect("the thread ran");
        assert_eq!(inherited, Some(libc::SCHED_IDLE));
    }
}
