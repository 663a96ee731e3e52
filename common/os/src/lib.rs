//! Operating-system primitives of the pipeline's loops (Linux), no IPC:
//!
//! - [`clock`]: the project-wide time base, `CLOCK_MONOTONIC` in nanoseconds ([`now_ns`],
//!   [`sleep_until_ns`]);
//! - [`timer`]: a nanosecond timerfd ([`PeriodicTimer`]) that counts missed periods and
//!   attaches to an iceoryx2 WaitSet;
//! - [`hybrid`]: the hybrid period wait ([`HybridTimer`]): sleep on a timerfd until a
//!   margin before the deadline, spin the rest, the margin from the measured lateness;
//! - [`realtime`]: `SCHED_FIFO` and `mlockall` for a loop thread ([`enter_realtime`]);
//! - [`background`]: `SCHED_IDLE` (or nice 19) for background work ([`enter_background`]);
//! - [`wait`]: waiting on a few file descriptors with a nanosecond timeout, one `ppoll(2)`.
//!
//! Nothing here allocates or locks on the per-cycle path (`now_ns`, `PeriodicTimer::read` /
//! `wait`, `HybridTimer::wait`, `wait_readable`).

pub mod background;
pub mod clock;
pub mod hybrid;
pub mod realtime;
pub mod timer;
pub mod wait;

pub use background::{Background, enter_background};
pub use clock::{SleepError, now_ns, sleep_until_ns, thread_cpu_ns};
pub use hybrid::{
    HybridError, HybridSettings, HybridTimer, HybridWake, MarginEstimator, SlipCause,
};
pub use realtime::{Realtime, RealtimeError, enter_realtime};
pub use timer::{Expirations, PeriodicTimer, TimerError};
pub use wait::{MAX_FDS, WaitError, Woke, raw_fd, wait_readable};
