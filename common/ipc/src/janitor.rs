//! A background thread that removes the resources of dead iceoryx2 nodes periodically, so
//! that a real-time loop never does it itself; the loop only reads how many it removed.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::node::{NodeInfo, NodeListError, cleanup_dead_nodes};
use crate::settings::IpcSettings;
use crate::shutdown::shutdown_requested;
use edm_os::now_ns;

/// How often the thread looks at its stop flag (and calls back with [`JanitorEvent::Tick`]).
pub const JANITOR_TICK: Duration = Duration::from_millis(20);

/// What the janitor thread reports to its callback (on the janitor's thread).
#[derive(Debug)]
pub enum JanitorEvent<'a> {
    /// A dead node whose resources were just removed.
    Removed(&'a NodeInfo),
    /// One cleanup pass failed (it is retried at the next interval).
    CleanupFailed(&'a NodeListError),
    /// Every [`JANITOR_TICK`], for other slow chores of the process (`now_ns`: [`now_ns`]).
    Tick { now_ns: u64 },
}

/// The running janitor; stops and joins its thread when dropped (or on a shutdown request).
#[derive(Debug)]
pub struct DeadNodeJanitor {
    stop: Arc<AtomicBool>,
    removed: Arc<AtomicU64>,
    thread: Option<JoinHandle<()>>,
}

impl DeadNodeJanitor {
    /// Starts the thread: a cleanup pass every `interval` (the first at once), events to
    /// `on_event`.
    pub fn spawn(
        settings: IpcSettings,
        interval: Duration,
        mut on_event: impl FnMut(JanitorEvent<'_>) + Send + 'static,
    ) -> std::io::Result<DeadNodeJanitor> {
        let stop = Arc::new(AtomicBool::new(false));
        let removed = Arc::new(AtomicU64::new(0));
        let (stop_t, removed_t) = (stop.clone(), removed.clone());
        let interval_ns = u64::try_from(interval.as_nanos()).unwrap_or(u64::MAX);
        let thread = std::thread::Builder::new()
            .name("edm-janitor".into())
            .spawn(move || {
                let mut next = 0u64;
                while !stop_t.load(Ordering::Relaxed) && !shutdown_requested() {
                    let now = now_ns();
                    if now >= next {
                        next = now.saturating_add(interval_ns);
                        match cleanup_dead_nodes(&settings) {
                            Ok(report) => {
                                for n in &report.removed {
                                    on_event(JanitorEvent::Removed(n));
                                }
                                removed_t.fetch_add(report.removed.len() as u64, Ordering::Relaxed);
                            }
                            Err(e) => on_event(JanitorEvent::CleanupFailed(&e)),
                        }
                    }
                    on_event(JanitorEvent::Tick { now_ns: now });
                    std::thread::sleep(JANITOR_TICK);
                }
            })?;
        Ok(DeadNodeJanitor {
            stop,
            removed,
            thread: Some(thread),
        })
    }

    /// Dead nodes removed so far (one atomic load: fine on a real-time path).
    pub fn removed(&self) -> u64 {
        self.removed.load(Ordering::Relaxed)
    }

    /// Stops the thread and waits for it (at most about one [`JANITOR_TICK`] plus a pass).
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for DeadNodeJanitor {
    fn drop(&mut self) {
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node::IpcNode;
    use crate::testing::TestDomain;
    use std::sync::Mutex;

    #[test]
    fn it_ticks_stops_on_drop_and_counts_nothing_in_a_healthy_domain() {
        let domain = TestDomain::new().unwrap();
        let _node = IpcNode::create("alive", domain.settings()).unwrap();
        let ticks = Arc::new(Mutex::new(0u32));
        let t = ticks.clone();
        let janitor = DeadNodeJanitor::spawn(
            domain.settings().clone(),
            Duration::from_millis(5),
            move |e| {
                if let JanitorEvent::Tick { .. } = e {
                    *t.lock().unwrap() += 1;
                }
            },
        )
        .unwrap();
        // Ticks come (waited for by count, with a hang guard, not for a fixed time).
        let deadline = now_ns() + 60_000_000_000;
        while *ticks.lock().unwrap() < 3 {
            assert!(now_ns() < deadline, "no janitor ticks");
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(janitor.removed(), 0, "nobody died");
        drop(janitor);
        // Joined: the thread is gone, so no tick can follow, however long we look.
        let after = *ticks.lock().unwrap();
        std::thread::sleep(Duration::from_millis(60));
        assert_eq!(*ticks.lock().unwrap(), after, "no ticks after the drop");
    }

    /// Dropping does not wait for the next cleanup interval: a janitor with a one-hour
    /// interval is joined long before the 60 s this test waits (a hang guard that is 60 times
    /// shorter than what a drop that waited for the interval would take).
    #[test]
    fn drop_does_not_wait_for_the_interval() {
        let domain = TestDomain::new().unwrap();
        let janitor =
            DeadNodeJanitor::spawn(domain.settings().clone(), Duration::from_secs(3600), |_| {})
                .unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            drop(janitor);
            let _ = tx.send(());
        });
        assert!(
            rx.recv_timeout(Duration::from_secs(60)).is_ok(),
            "dropping the janitor waited for its one-hour interval"
        );
    }
}
