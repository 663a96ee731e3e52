//! The timer loop's watchdog (`services/disturbance/src/runner.rs`, `timer_waitset`): twice in
//! the long fault-injection runs a service's loop thread blocked in its WaitSet for ever while
//! its timer no longer woke it. Here the same is made on purpose — the real `edm-disturbance`
//! (built-in config: 1 kHz, `wait = "waitset"`) has its timerfd replaced by `/dev/null`
//! behind its loop's back with gdb — and the loop must go on: its health counts cycles again,
//! the periods it missed are counted as slips (at least the watchdog's 1 s = 1 000 periods),
//! the error names what happened, and SIGTERM still ends it with exit code 0.
//!
//! Needs `gdb` (it fails, naming it, when gdb is missing or may not attach).
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::StreamSubscriber;
use edm_msgs::Health;

const SECOND: Duration = Duration::from_secs(1);

/// The descriptor numbers of `pid`'s timerfds.
fn timerfds(pid: i32) -> Vec<u32> {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .unwrap()
        .flatten()
        .filter(|e| {
            std::fs::read_link(e.path())
                .is_ok_and(|t| t.to_string_lossy() == "anon_inode:[timerfd]")
        })
        .filter_map(|e| e.file_name().to_string_lossy().parse().ok())
        .collect()
}

#[test]
fn a_timer_closed_behind_the_loop_is_replaced_and_the_loop_goes_on() {
    let mut p = Pipeline::new("watchdog");
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &["--model", "table2_three_link", "--prefix", &prefix],
    );
    let node = p.node("test");
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let mut last: Option<Health> = None;
    let latest = |last: &mut Option<Health>| {
        *last = health.take_latest().unwrap().or(*last);
        *last
    };
    assert!(
        wait_until(30 * SECOND, || latest(&mut last)
            .is_some_and(|h| h.cycles > 100)),
        "the service never ran; stderr:\n{}",
        p.process(svc).stderr()
    );

    // The health before the close (gdb stops the process while it attaches, and the
    // interrupted wait may notice the lost timer as soon as gdb lets go).
    let before = latest(&mut last).unwrap();
    let pid = p.process(svc).pid();
    let fds = timerfds(pid);
    assert_eq!(fds.len(), 1, "the loop's one timerfd: {fds:?}");
    let out = std::process::Command::new("gdb")
        .args(["-batch", "-p", &pid.to_string()])
        // dup2 over the timerfd rather than close it: the timer's file is released (so the
        // WaitSet's epoll forgets it and the loop stops being woken, as in the lost-timer
        // fault) and, in the same stop, its number becomes the service's /dev/null stdin, so
        // no other thread (the janitor lists directories every 250 ms) can be handed that
        // number and then have it read, detached or closed as the old timer.
        //
        // In C: gdb parses an expression in the language of the frame it stopped in, and when
        // that is a Rust frame (the loop inside iceoryx2's `send_sample`, say), the C cast is
        // a syntax error — which made this test fail now and then.
        .args(["-ex", "set language c"])
        .args(["-ex", &format!("call (int)dup2(0, {})", fds[0])])
        .output()
        .unwrap_or_else(|e| panic!("this test needs gdb (apt install gdb): {e}"));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        said.contains(&format!("= {}", fds[0])),
        "gdb could not replace the timerfd (is ptrace allowed?): {said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The newest health once gdb has let go was published before the close (or at it): the
    // loop cannot count 200 cycles past it without a timer, so the health that does was
    // published after the watchdog replaced the timer. (`before` is older: gdb takes long
    // enough to start that the loop may count hundreds of cycles before the close.)
    let at_close = latest(&mut last).unwrap();
    assert!(
        wait_until(30 * SECOND, || {
            latest(&mut last).is_some_and(|h| h.cycles > at_close.cycles + 200)
        }),
        "the loop did not go on after its timer was closed ({} cycles); stderr:\n{}",
        at_close.cycles,
        p.process(svc).stderr()
    );
    let after = last.unwrap();
    assert!(
        after.cycle_slips >= before.cycle_slips + 1000,
        "the missed periods are slips: {} then {}; stderr:\n{}",
        before.cycle_slips,
        after.cycle_slips,
        p.process(svc).stderr()
    );
    let stderr = p.process(svc).stderr();
    assert!(
        stderr.contains("delivered no timer expiry"),
        "the watchdog's error: {stderr}"
    );
    assert_eq!(timerfds(pid).len(), 1, "a new timer in its place");

    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(30 * SECOND), Some(0));
}
