//! The service loop: ports, the three loop modes, housekeeping, shutdown.
//!
//! Per cycle (the real-time part): read the commands and telemetry that arrived
//! (`poll_all`, `poll_latest`: no syscall), step the [`DisturbanceCycle`] (no allocation),
//! publish the report, the wheel command and any saturation warnings. Every
//! `housekeeping_interval` (not every cycle): drain the command stream's wake-ups (dead or
//! new commanders), answer model-info queries, publish queued events and, at its rate,
//! health. The shell's janitor thread ([`edm_service::Shell`]) removes dead iceoryx2 nodes'
//! resources and samples the resident memory; it shares only atomics with the loop.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use edm_bus::{Bus, BusError};
use edm_ipc::{
    CallbackProgression, IpcSettings, PublishError, RpcServeError, RpcServer, StreamPublisher,
    StreamReceiveError, StreamSubscriber, shutdown_requested,
};
use edm_model::Model;
use edm_msgs::{
    DisturbanceReport, Event, EventCode, Health, JointCommand, ModelInfoRequest, ModelInfoResponse,
    SaturationWarning, Severity, WheelCommand, WheelTelemetry,
};
use edm_os::{
    HybridTimer, PeriodicTimer, TimerError, Woke, now_ns, raw_fd, thread_cpu_ns, wait_readable,
};
use edm_service::{LoopWaitSet, ServiceLoop, Shell, ShellError};

use crate::config::{LoopMode, ServiceConfig, WaitStrategy};
use crate::cycle::{CycleError, DisturbanceCycle};
use crate::stats::{CpuUse, RssSummary, RunFacts, RunStats, StatsSummary, resident_kib};
use edm_msgs::Occurrence;

/// What went wrong while running (each error once, with what it concerns).
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Shell(#[from] ShellError),
    #[error(transparent)]
    Cycle(#[from] CycleError),
    #[error("the loop timer")]
    Timer(#[from] TimerError),
    #[error("the hybrid loop wait")]
    Hybrid(#[from] edm_os::HybridError),
    #[error("receiving")]
    Receive(#[from] StreamReceiveError),
    #[error("publishing")]
    Publish(#[from] PublishError),
    #[error("waiting for a command")]
    Wait(#[from] edm_os::WaitError),
    #[error("the shutdown wake-up")]
    Shutdown(#[from] edm_ipc::ShutdownError),
    #[error("answering a model-info query")]
    Serve(#[from] RpcServeError),
    #[error("making the loop real-time")]
    Realtime(#[from] edm_os::RealtimeError),
    #[error(
        "busy-poll mode at a real-time priority would starve its core: use timer or on-command \
         mode with loop.realtime_priority"
    )]
    BusyPollRealtime,
    #[error("creating the statistics histograms")]
    Stats(#[source] hdrhistogram::CreationError),
}

/// Options of one run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Namespace of the pipeline's topics.
    pub prefix: String,
    /// Write the run statistics here at exit.
    pub stats_json: Option<PathBuf>,
}

/// The output ports and the slow inputs (the command subscriber is kept apart: the
/// on-command loop attaches it to its WaitSet while the loop state is borrowed mutably).
struct Ports {
    telemetry: StreamSubscriber<WheelTelemetry>,
    reports: StreamPublisher<DisturbanceReport>,
    wheels: StreamPublisher<WheelCommand>,
    warnings: StreamPublisher<SaturationWarning>,
    events: StreamPublisher<Event>,
    health: StreamPublisher<Health>,
    model_info: RpcServer<ModelInfoRequest, ModelInfoResponse>,
}

impl Ports {
    fn open(bus: &Bus<'_>) -> Result<Ports, BusError> {
        Ok(Ports {
            telemetry: bus.subscriber()?,
            reports: bus.publisher()?,
            wheels: bus.publisher()?,
            warnings: bus.publisher()?,
            events: bus.publisher()?,
            health: bus.publisher()?,
            model_info: bus.model_info_server()?,
        })
    }
}

/// Housekeeping state of the loop.
struct Loop<'a> {
    config: &'a ServiceConfig,
    shell: &'a mut Shell,
    /// The command stream (also attached to the on-command loop's WaitSet).
    commands: &'a StreamSubscriber<JointCommand>,
    ports: Ports,
    cycle: DisturbanceCycle,
    stats: RunStats,
    peers_connected: usize,
    next_housekeeping_ns: u64,
    next_health_ns: u64,
    /// The hybrid wait's margin cap (ns), once that wait runs.
    hybrid_cap_ns: Option<u64>,
}

impl Loop<'_> {
    /// One cycle: inputs, step, outputs. Returns the execution time (ns).
    fn run_cycle(
        &mut self,
        commands: &StreamSubscriber<JointCommand>,
        slips: u64,
    ) -> Result<u64, ServiceError> {
        let t0 = now_ns();
        let cycle = &mut self.cycle;
        commands.poll_all(|c| cycle.offer_command(c, t0))?;
        // The report first: it does not depend on the wheels, and the telemetry read
        // (≈ 0.2 µs even when nothing is queued) stays off the command → report path.
        if cycle.step_report(t0) {
            // Only the parts in use (BENCHMARKS.md §3b); a debug build checks that they are
            // the whole report.
            let report = cycle.report();
            self.ports.reports.publish_onto_zeroed(|slot| {
                report.write_used_onto_zeroed(slot);
                debug_assert!(
                    slot == report,
                    "the report has nonzero entries past its dof"
                );
            })?;
        }
        if let Some(t) = self.ports.telemetry.poll_latest()? {
            cycle.offer_telemetry(&t);
        }
        cycle.step_wheels(t0);
        self.ports.wheels.publish(*cycle.wheel_command())?;
        for w in cycle.warnings() {
            self.ports.warnings.publish(*w)?;
        }
        let exec = now_ns().saturating_sub(t0);
        // The next cycle's report and wheel command slots, loaned and written now, while
        // the loop has time (BENCHMARKS.md §3b): not counted in this cycle's execution time.
        self.ports.reports.prepare_next()?;
        self.ports.wheels.prepare_next()?;
        cycle.note_timing(exec, slips);
        self.stats.cycles += 1;
        self.stats.slips += slips;
        self.stats.record_exec(exec);
        if slips > 0 {
            cycle.push_event_rate_limited(
                t0,
                Occurrence::new(EventCode::CycleSlip, Severity::Caution).value(slips as f64),
            );
        }
        Ok(exec)
    }

    /// Peers, queries, events, health; cheap when not due. Returns true if it drained a
    /// "new command" wake-up (the on-command loop must then compute: its WaitSet will not
    /// wake for that command again).
    fn housekeeping(
        &mut self,
        commands: &StreamSubscriber<JointCommand>,
        now: u64,
    ) -> Result<bool, ServiceError> {
        if now < self.next_housekeeping_ns {
            return Ok(false);
        }
        self.next_housekeeping_ns = now + self.config.loop_settings.housekeeping_interval_ns;
        let fresh = commands.drain_wakeups()?;
        // Everything drained since the last housekeeping, by this drain or by the loop (the
        // on-command loop drains after each cycle): a commander's death or departure is in
        // the tally whoever drained it.
        let wake = commands.take_wakeups();
        let dead = self.shell.peers_died(wake.publishers_dead);
        if dead > 0 {
            self.cycle.push_event(
                now,
                Occurrence::new(EventCode::PeerDied, Severity::Warning).value(dead as f64),
            );
            self.cycle.reset_command_sequence();
        }
        let connected = commands.publisher_count();
        let newly = connected.saturating_sub(self.peers_connected);
        // A commander that left (also one replaced by a new one between two housekeepings,
        // which the count alone does not show) frees the sequence numbering.
        if connected < self.peers_connected || wake.publishers_dropped > 0 {
            self.cycle.reset_command_sequence();
        }
        self.peers_connected = connected;
        self.cycle.note_peers(connected, newly);
        let info = self.cycle.model_info();
        self.ports.model_info.serve(|_| info)?;
        for e in self.cycle.events() {
            self.ports.events.publish(*e)?;
        }
        self.cycle.clear_events();
        if now >= self.next_health_ns {
            self.next_health_ns = now + self.config.loop_settings.health_period_ns;
            self.ports.health.publish(*self.cycle.health(now))?;
        }
        Ok(fresh.samples > 0)
    }
}

impl ServiceLoop for Loop<'_> {
    type Error = ServiceError;

    fn shell(&mut self) -> &mut Shell {
        self.shell
    }

    fn push_event(&mut self, now_ns: u64, occurrence: Occurrence) {
        self.cycle.push_event(now_ns, occurrence);
    }

    /// The last events and health, whatever their schedule.
    fn flush(&mut self, now_ns: u64) -> Result<(), ServiceError> {
        self.next_housekeeping_ns = 0;
        self.next_health_ns = 0;
        self.housekeeping(self.commands, now_ns).map(|_| ())
    }
}

/// Runs the service until SIGINT/SIGTERM. Returns the run statistics.
pub fn run(
    model: Model,
    config: &ServiceConfig,
    settings: &IpcSettings,
    options: &RunOptions,
) -> Result<StatsSummary, ServiceError> {
    let mut shell = Shell::join("edm-disturbance", settings, &options.prefix)?;
    let (ports, commands) = shell.open(|bus| Ok((Ports::open(bus)?, bus.subscriber()?)))?;
    let start = now_ns();
    let cycle = DisturbanceCycle::new(model, config, start)?;
    let rss = Arc::new(Mutex::new(RssSummary::default()));
    shell.start_janitor(
        config.loop_settings.dead_node_cleanup_interval_ns,
        sample_rss(rss.clone()),
    )?;

    // The loop thread only (the janitor above keeps the ordinary scheduler).
    if let Some(priority) = config.loop_settings.realtime_priority {
        if config.loop_settings.mode == LoopMode::BusyPoll {
            return Err(ServiceError::BusyPollRealtime);
        }
        let rt = edm_os::enter_realtime(priority, config.loop_settings.lock_memory)?;
        tracing::info!(
            "loop thread at SCHED_FIFO priority {}{}",
            rt.priority,
            if rt.memory_locked {
                ", memory locked"
            } else {
                ""
            }
        );
    }

    let mut state = Loop {
        config,
        shell: &mut shell,
        commands: &commands,
        ports,
        cycle,
        stats: RunStats::new().map_err(ServiceError::Stats)?,
        peers_connected: 0,
        next_housekeeping_ns: 0,
        next_health_ns: 0,
        hybrid_cap_ns: None,
    };
    edm_service::announce_start(&mut state, start, config.loop_settings.period_ns as f64);
    state.housekeeping(&commands, start)?;
    tracing::info!(prefix = %options.prefix, "edm-disturbance running ({} joints)", state.cycle.model().dof());

    let (cpu0, wall0) = (thread_cpu_ns(), now_ns());
    let result = match config.loop_settings.mode {
        LoopMode::Timer => match config.loop_settings.wait {
            WaitStrategy::Waitset => timer_waitset(&mut state, &commands),
            WaitStrategy::Timerfd => timer_direct(&mut state, &commands),
            WaitStrategy::Hybrid => timer_hybrid(&mut state, &commands),
        },
        LoopMode::OnCommand => on_command(&mut state, &commands),
        LoopMode::BusyPoll => busy_poll(&mut state, &commands),
    };
    let loop_cpu = CpuUse::new(
        thread_cpu_ns().saturating_sub(cpu0),
        now_ns().saturating_sub(wall0),
    );
    let end = edm_service::shut_down(&mut state, result)?;
    let health = *state.cycle.health(end);
    let rss = rss.lock().map(|r| *r).unwrap_or_default();
    let summary = state.stats.summary(RunFacts {
        period_ns: config.loop_settings.period_ns,
        duration_s: (end - start) as f64 * 1e-9,
        accepted: health.commands_accepted,
        rejected: health.rejected(),
        rss,
        loop_cpu,
        hybrid_cap_ns: state.hybrid_cap_ns,
    });
    edm_service::write_stats_json(options.stats_json.as_deref(), &summary)?;
    Ok(summary)
}

/// The janitor's tick: a resident-memory sample a second.
fn sample_rss(rss: Arc<Mutex<RssSummary>>) -> impl FnMut(u64) + Send + 'static {
    let mut next_rss = 0u64;
    move |now_ns| {
        if now_ns >= next_rss {
            next_rss = now_ns + 1_000_000_000;
            if let (Some(kib), Ok(mut r)) = (resident_kib(), rss.lock()) {
                r.record(kib);
            }
        }
    }
}

/// Wake lateness bookkeeping for the timer modes.
struct Grid {
    first_ns: u64,
    period_ns: u64,
    expired: u64,
}

impl Grid {
    fn new(timer: &PeriodicTimer) -> Grid {
        Grid {
            first_ns: timer.first_expiry_ns(),
            period_ns: timer.period_ns(),
            expired: 0,
        }
    }
    /// Records `count` expirations; returns how late after the newest one we woke (ns).
    fn advance(&mut self, count: u64, now: u64) -> u64 {
        self.expired += count;
        let nominal = self.first_ns + (self.expired - 1) * self.period_ns;
        now.saturating_sub(nominal)
    }
}

/// One timer-mode cycle: `count` periods ended since the last one, the newest `late_ns`
/// ago.
fn timer_tick(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
    count: u64,
    late_ns: u64,
) -> Result<(), ServiceError> {
    state.stats.record_wake_late(late_ns);
    state.run_cycle(commands, count.saturating_sub(1))?;
    state.housekeeping(commands, now_ns()).map(|_| ())
}

/// Timer mode: a CLOCK_MONOTONIC timerfd and the shutdown wake-up in an iceoryx2 WaitSet,
/// watched by a watchdog (see [`timer_waitset_until_lost`]).
fn timer_waitset(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<(), ServiceError> {
    let period_ns = state.config.loop_settings.period_ns;
    while let Some(quiet_ns) = timer_waitset_until_lost(state, commands)? {
        tracing::error!(
            "the loop's WaitSet delivered no timer expiry for {:.0} ms ({} periods): the loop \
             goes on with a new timer and WaitSet (the old descriptors are left open, not \
             closed: their numbers may belong to other files by now)",
            quiet_ns as f64 * 1e-6,
            quiet_ns / period_ns
        );
    }
    Ok(())
}

/// How long the WaitSet may deliver no timer expiry before the loop takes it for lost (ns):
/// 100 periods, at least 1 s.
fn watchdog_ns(period_ns: u64) -> u64 {
    period_ns.saturating_mul(100).max(1_000_000_000)
}

/// Runs the timer loop until shutdown (`None`) or until its WaitSet delivered no timer
/// expiry for [`watchdog_ns`] (`Some(quiet ns)`). The second was seen twice in about 2 000
/// SIGKILL rounds of the fault-injection test: the loop thread blocked in `epoll_wait` for
/// ever while its timer no longer woke it (cause not found; RELIABILITY.md). The missed
/// periods are counted as slips in one last cycle, the timer and WaitSet are forgotten (a
/// descriptor number that was closed behind our back may be another file's now: closing it
/// again could break that file), and the caller builds new ones.
fn timer_waitset_until_lost(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<Option<u64>, ServiceError> {
    let period_ns = state.config.loop_settings.period_ns;
    let watchdog = watchdog_ns(period_ns);
    let timer = PeriodicTimer::new(period_ns)?;
    let mut grid = Grid::new(&timer);
    let waitset = LoopWaitSet::new()?;
    let tick = waitset.attach(&timer)?;
    let stop = waitset.attach_shutdown()?;
    let mut failure = None;
    let mut last_tick_ns = now_ns();
    while !shutdown_requested() && failure.is_none() {
        let waited = waitset.wait_timeout(
            |id| {
                if id.has_event_from(&tick) {
                    let outcome = timer
                        .read()
                        .map_err(ServiceError::from)
                        .and_then(|e| match e {
                            Some(e) => {
                                last_tick_ns = now_ns();
                                let late = grid.advance(e.count, last_tick_ns);
                                timer_tick(state, commands, e.count, late)
                            }
                            None => Ok(()),
                        });
                    if let Err(e) = outcome {
                        failure = Some(e);
                        return CallbackProgression::Stop;
                    }
                }
                CallbackProgression::Continue
            },
            Duration::from_nanos(watchdog),
        );
        waited?;
        let quiet_ns = now_ns().saturating_sub(last_tick_ns);
        if failure.is_none() && quiet_ns >= watchdog {
            state.run_cycle(commands, quiet_ns / period_ns)?;
            drop((tick, stop));
            std::mem::forget(waitset);
            std::mem::forget(timer);
            return Ok(Some(quiet_ns));
        }
    }
    failure.map_or(Ok(None), Err)
}

/// Timer mode, waiting on the timerfd alone (no iceoryx2 WaitSet, no allocation per wake).
fn timer_direct(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<(), ServiceError> {
    let timer = PeriodicTimer::new(state.config.loop_settings.period_ns)?;
    let mut grid = Grid::new(&timer);
    while !shutdown_requested() {
        match timer.wait() {
            Ok(e) => {
                let late = grid.advance(e.count, now_ns());
                timer_tick(state, commands, e.count, late)?;
            }
            Err(TimerError::Interrupted) => continue,
            Err(e) => return Err(e.into()),
        }
    }
    Ok(())
}

/// Timer mode, hybrid wait: sleep on a timerfd until the margin before each deadline, spin
/// the rest ([`HybridTimer`]); each wait's split into sleep and spin goes into the stats.
fn timer_hybrid(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<(), ServiceError> {
    let l = &state.config.loop_settings;
    let mut timer = HybridTimer::new(l.period_ns, l.hybrid)?;
    state.hybrid_cap_ns = Some(timer.max_margin_ns());
    while !shutdown_requested() {
        match timer.wait() {
            Ok(w) => {
                state.stats.record_hybrid(&w);
                timer_tick(state, commands, w.count, w.late_ns)?;
            }
            Err(TimerError::Interrupted) => continue,
            Err(e) => return Err(e.into()),
        }
    }
    Ok(())
}

/// On-command mode: compute when a command arrives.
///
/// The loop sleeps in one `ppoll` on the command listener and the shutdown eventfd, with the
/// next housekeeping (health, queries, the stale check) as its timeout — not in a WaitSet:
/// iceoryx2 0.10's `wait_and_process_once` allocates and keeps books on every wake-up
/// (BENCHMARKS.md §2, §3b), and a housekeeping timerfd would be one more descriptor to read.
/// On a wake-up it computes and publishes first and drains the listener afterwards, off the
/// command → report path; a command published between the cycle's read of the queue and the
/// drain lost its wake-up to the drain, so the queue is looked at once more before the next
/// wait.
fn on_command(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<(), ServiceError> {
    let shutdown_fd = raw_fd(edm_ipc::shutdown_waker()?);
    let command_fd = raw_fd(commands);
    let stale_ns = state.config.loop_settings.stale_timeout_ns;
    let mut last_step = now_ns();
    while !shutdown_requested() {
        let timeout = state
            .next_housekeeping_ns
            .saturating_sub(now_ns())
            .max(1_000);
        let woke = wait_readable(&[command_fd, shutdown_fd], Some(timeout))?;
        if woke == Woke::Interrupted {
            continue;
        }
        if woke == Woke::Ready {
            if commands.has_samples()? {
                last_step = now_ns();
                state.run_cycle(commands, 0)?;
            }
            // Readable also for wake-ups without a sample (a commander gone): drained either
            // way, or the next ppoll returns at once; housekeeping reads the tally.
            commands.drain_wakeups()?;
        }
        let now = now_ns();
        // No command for a stale timeout: step once so the safe output goes out.
        if now.saturating_sub(last_step) > stale_ns {
            last_step = now;
            state.run_cycle(commands, 0)?;
        }
        state.housekeeping(commands, now)?;
        // A command whose wake-up a drain took (the loop's above or the housekeeping's).
        if commands.has_samples()? {
            last_step = now_ns();
            state.run_cycle(commands, 0)?;
        }
    }
    Ok(())
}

/// Busy-poll mode: spin on the command stream; compute as soon as one is there, and keep
/// the computation warm while none is ([`DisturbanceCycle::keep_warm`]: no output changes).
fn busy_poll(
    state: &mut Loop<'_>,
    commands: &StreamSubscriber<JointCommand>,
) -> Result<(), ServiceError> {
    let mut last_step = now_ns();
    let stale_ns = state.config.loop_settings.stale_timeout_ns;
    while !shutdown_requested() {
        let now = now_ns();
        if commands.has_samples()? || now.saturating_sub(last_step) > stale_ns {
            last_step = now;
            state.run_cycle(commands, 0)?;
        } else {
            state.cycle.keep_warm(now);
        }
        state.housekeeping(commands, now)?;
        std::hint::spin_loop();
    }
    Ok(())
}
