//! Signal handling inside one process (one test: the shutdown flag is process-wide).

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_ipc::{
    CallbackProgression, install_signal_handlers, new_waitset, shutdown_requested, shutdown_signal,
    shutdown_waker,
};
use iceoryx2_bb_posix::signal::{NonFatalFetchableSignal, SignalHandler};

fn raise(signal: i32) {
    // SAFETY: raising a signal whose handler is installed (iceoryx2's or ours).
    assert_eq!(unsafe { libc::raise(signal) }, 0);
}

#[test]
fn termination_signals_latch_wake_and_chain_to_iceoryx2() {
    // iceoryx2's capture handler is installed first (as any WaitSet wait would do) and
    // catches a SIGTERM before ours exists: the request must not be lost.
    assert_eq!(SignalHandler::last_signal(), None);
    raise(libc::SIGTERM);
    assert!(!shutdown_requested());
    install_signal_handlers().unwrap();
    assert!(shutdown_requested());
    assert_eq!(shutdown_signal(), Some(libc::SIGTERM));

    // The waker is readable, so a WaitSet without timeout returns at once, and it stays
    // readable for every later wait.
    let waitset = new_waitset().unwrap();
    let guard = waitset
        .attach_notification(shutdown_waker().unwrap())
        .unwrap();
    for _ in 0..2 {
        let mut woke = false;
        waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    woke |= id.has_event_from(&guard);
                    CallbackProgression::Continue
                },
                Duration::from_secs(5),
            )
            .unwrap();
        assert!(woke);
    }

    // With our handler on top, a signal still reaches iceoryx2's handler (chained).
    raise(libc::SIGINT);
    assert_eq!(shutdown_signal(), Some(libc::SIGINT));
    assert_eq!(
        SignalHandler::last_signal(),
        Some(NonFatalFetchableSignal::Interrupt)
    );
    assert!(shutdown_requested());
    // Installing again is a no-op.
    install_signal_handlers().unwrap();
}
