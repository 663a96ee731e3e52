//! [`Shell`]: a process's place in a pipeline — its node, its ports' bus, the dead-node
//! janitor — and the start-up and shut-down sequence of its loop ([`announce_start`],
//! [`shut_down`]).

use std::time::Duration;

use edm_bus::{Bus, BusError};
use edm_ipc::{DeadNodeJanitor, IpcNode, IpcSettings, JanitorEvent};
use edm_msgs::{EventCode, Occurrence, Severity};
use edm_os::now_ns;

use crate::error::ShellError;
use crate::instance::InstanceClaim;

/// The janitor's dead-node cleanup period when a process has no setting of its own (ns).
pub const DEFAULT_DEAD_NODE_CLEANUP_NS: u64 = 500_000_000;

/// A process joined to a pipeline: its iceoryx2 node (created after removing dead nodes'
/// resources), its claim of its role in the pipeline (one instance per role and prefix, see
/// [`crate::instance`]), the topic prefix, and, once started, the background dead-node
/// janitor.
///
/// Dropping it stops the janitor, drops the node and then releases the domain (the last
/// process of a domain removes iceoryx2's node counter, so nothing stays in /dev/shm): keep
/// it alive until the ports opened through it are gone.
#[derive(Debug)]
pub struct Shell {
    name: &'static str,
    prefix: String,
    settings: IpcSettings,
    startup_cleaned: usize,
    dead_nodes_seen: u64,
    // Field order = drop order: the janitor stops, the node goes, then the domain is
    // released.
    janitor: Option<DeadNodeJanitor>,
    _instance: InstanceClaim,
    node: IpcNode,
    _release: ReleaseDomain,
}

/// Releases the domain when dropped (after the node: see [`Shell`]).
#[derive(Debug)]
struct ReleaseDomain(IpcSettings);

impl Drop for ReleaseDomain {
    fn drop(&mut self) {
        edm_process::release_domain(&self.0);
    }
}

impl Shell {
    /// Joins the pipeline `prefix` (validated) of the domain `settings` as node `name`, which
    /// is also the process's role: while a live process holds role `name` of `prefix` in this
    /// domain, joining fails with [`crate::InstanceError::AlreadyRunning`] naming its pid; a
    /// dead holder's place is taken after its stale resources were removed.
    pub fn join(
        name: &'static str,
        settings: &IpcSettings,
        prefix: &str,
    ) -> Result<Shell, ShellError> {
        // From here on the domain is released at exit, also when joining fails (iceoryx2
        // creates its node counter before it fails to create the node).
        let release = ReleaseDomain(settings.clone());
        let node = IpcNode::create(name, settings)?;
        Bus::new(&node, prefix)?;
        let startup_cleaned = node.startup_cleanup().removed.len();
        if startup_cleaned > 0 {
            tracing::info!(
                "removed the resources of {startup_cleaned} dead iceoryx2 node(s) at start-up"
            );
        }
        let instance = InstanceClaim::acquire(&node, prefix, name)?;
        match node.permissions() {
            Ok(r) => {
                for (path, mode) in &r.foreign {
                    tracing::warn!(
                        "{} (mode {mode:o}) belongs to another user and is open to others",
                        path.display()
                    );
                }
            }
            Err(e) => tracing::warn!(
                "restricting the iceoryx2 files to their owner: {}",
                edm_process::error_chain(e)
            ),
        }
        Ok(Shell {
            name,
            prefix: prefix.to_owned(),
            settings: settings.clone(),
            startup_cleaned,
            janitor: None,
            dead_nodes_seen: 0,
            _instance: instance,
            node,
            _release: release,
        })
    }

    /// The node name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The topic prefix.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The iceoryx2 domain.
    pub fn settings(&self) -> &IpcSettings {
        &self.settings
    }

    /// Dead nodes whose resources [`Shell::join`] removed.
    pub fn startup_cleaned(&self) -> usize {
        self.startup_cleaned
    }

    /// Opens ports: `open` gets the pipeline's bus on this process's node; a service left
    /// half-made by a killed creator is removed and opened again ([`Bus::open`]).
    pub fn open<P>(
        &self,
        open: impl FnMut(&Bus<'_>) -> Result<P, BusError>,
    ) -> Result<P, ShellError> {
        let bus = Bus::new(&self.node, &self.prefix)?;
        Ok(bus.open(open)?)
    }

    /// Starts the background dead-node cleanup (a pass every `interval_ns`, removals logged);
    /// `on_tick(now_ns)` runs on that thread every [`edm_ipc::janitor::JANITOR_TICK`] for the
    /// process's other slow chores. Start it before the loop thread goes real-time, so the
    /// janitor keeps the ordinary scheduler.
    pub fn start_janitor(
        &mut self,
        interval_ns: u64,
        mut on_tick: impl FnMut(u64) + Send + 'static,
    ) -> Result<(), ShellError> {
        let janitor = DeadNodeJanitor::spawn(
            self.settings.clone(),
            Duration::from_nanos(interval_ns),
            move |event| match event {
                JanitorEvent::Removed(n) => tracing::warn!(
                    node = %n.name,
                    pid = ?n.pid,
                    "a peer died; its iceoryx2 resources were removed"
                ),
                JanitorEvent::CleanupFailed(e) => {
                    tracing::debug!("dead-node cleanup: {}", edm_process::error_chain(e));
                }
                JanitorEvent::Tick { now_ns } => on_tick(now_ns),
            },
        )
        .map_err(ShellError::Janitor)?;
        self.janitor = Some(janitor);
        Ok(())
    }

    /// How many peers died since the last call: the larger of `publishers_dead` (dead
    /// publishers a stream's wake-ups reported) and the nodes the janitor removed meanwhile.
    /// One atomic load; no allocation.
    pub fn peers_died(&mut self, publishers_dead: u64) -> u64 {
        let cleaned = self.janitor.as_ref().map_or(0, DeadNodeJanitor::removed);
        let newly = cleaned.saturating_sub(self.dead_nodes_seen);
        self.dead_nodes_seen = cleaned;
        publishers_dead.max(newly)
    }

    /// Stops the janitor thread and waits for it.
    pub fn stop_janitor(&mut self) {
        if let Some(mut j) = self.janitor.take() {
            j.stop();
        }
    }
}

/// A process's loop state as the shell sees it: where its events go and how it flushes.
pub trait ServiceLoop {
    /// The loop's error; the shell's own errors convert into it.
    type Error: From<ShellError>;
    /// The process's shell.
    fn shell(&mut self) -> &mut Shell;
    /// Queues an event for the process's event stream.
    fn push_event(&mut self, now_ns: u64, occurrence: Occurrence);
    /// Publishes what is queued (events, health, …) now, whatever its schedule.
    fn flush(&mut self, now_ns: u64) -> Result<(), Self::Error>;
}

/// Queues the start-up events: the dead nodes removed at start-up (if any), then
/// `ServiceStarted` with `value` (the process's period, ns).
pub fn announce_start(state: &mut impl ServiceLoop, now_ns: u64, value: f64) {
    let cleaned = state.shell().startup_cleaned();
    if cleaned > 0 {
        state.push_event(
            now_ns,
            Occurrence::new(EventCode::DeadNodeCleaned, Severity::Info).value(cleaned as f64),
        );
    }
    state.push_event(
        now_ns,
        Occurrence::new(EventCode::ServiceStarted, Severity::Info).value(value),
    );
}

/// The exit after the loop ended with `result`: `ShuttingDown` queued, one last flush (also
/// after a loop error, so the events that explain it go out), the janitor stopped. Returns
/// the end time (ns), or the loop's error first, then the flush's.
pub fn shut_down<S: ServiceLoop>(
    state: &mut S,
    result: Result<(), S::Error>,
) -> Result<u64, S::Error> {
    let end = now_ns();
    state.push_event(
        end,
        Occurrence::new(EventCode::ShuttingDown, Severity::Info),
    );
    let flushed = state.flush(end);
    state.shell().stop_janitor();
    result?;
    flushed?;
    Ok(end)
}
