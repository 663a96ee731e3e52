//! The process loop: ports, the real-time and lockstep modes, housekeeping, shutdown.
//!
//! Per step (the hot path): read the commands that arrived (`poll_all`: no syscall), hand
//! them to the [`SimCore`], step, publish the wheel telemetry and then the state (telemetry
//! first, so a commander that reacts to the state finds the telemetry already at the
//! service). Every `housekeeping_interval` instead: drain the command stream's wake-ups (new
//! or dead commanders), publish queued events, hand late subscribers the last state. The
//! shell's janitor thread ([`edm_service::Shell`]) removes dead iceoryx2 nodes' resources; it
//! shares one atomic with the loop.
//!
//! Nothing in this loop allocates per step except iceoryx2 0.10's publish (48 B per loan,
//! notes/ipc.md). Lockstep waits in `ppoll` ([`crate::wait`]), not in an iceoryx2 WaitSet
//! (which allocates per wake-up); real time waits on a timerfd.

use std::collections::VecDeque;
use std::path::PathBuf;

use edm_ipc::{
    IpcSettings, PublishError, RpcClient, ShutdownError, StreamPublisher, StreamReceiveError,
    StreamSubscriber, shutdown_requested, shutdown_waker,
};
use edm_model::Model;
use edm_msgs::{
    Event, EventCode, JointCommand, ModelInfoRequest, ModelInfoResponse, Severity, SimState,
    WheelCommand, WheelTelemetry,
};
use edm_os::{PeriodicTimer, TimerError, now_ns};
use edm_service::{ServiceLoop, Shell, ShellError};
use edm_simulation::{SimConfig, SimError};
use edm_wheels::WheelClusterConfig;
use serde::Serialize;

use crate::core::{CoreError, CoreOptions, SimCore};
use crate::events::{FAILED_STEP, Occurrence};
use crate::stats::{RunStats, RunSummary};
use edm_os::{WaitError, Woke, raw_fd, wait_readable};

/// Joint commands queued inside the process in lockstep (beyond the stream's own 32).
pub const LOCKSTEP_QUEUE: usize = 256;

/// How the simulation is paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Steps paced by the wall clock (a timerfd at `step_s / speed`).
    Realtime,
    /// One step per joint command, after its wheel command (see the crate docs).
    Lockstep,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Realtime => "realtime",
            Mode::Lockstep => "lockstep",
        }
    }
}

/// When real time starts stepping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPolicy {
    /// At the first accepted joint command, which places the arm (t = 0 there).
    OnCommand,
    /// At once, the arm held at `q = 0`; commands must then start near it (prescribed arm).
    Now,
}

impl StartPolicy {
    pub fn name(self) -> &'static str {
        match self {
            StartPolicy::OnCommand => "on-command",
            StartPolicy::Now => "now",
        }
    }
}

/// Options of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Namespace of the pipeline's topics (`edm/<prefix>/…`).
    pub prefix: String,
    pub mode: Mode,
    pub core: CoreOptions,
    /// Lockstep: how long a step waits for its wheel command (ns).
    pub wheel_timeout_ns: u64,
    /// Real time: no joint command for this long holds the arm; no wheel command for this
    /// long applies the timeout action (ns).
    pub stale_timeout_ns: u64,
    /// Real time: simulated seconds per wall-clock second (1 = real time).
    pub speed: f64,
    /// Real time: most steps one tick takes to catch up after a late wake-up; the rest are
    /// owed to later ticks (and show as lag).
    pub max_catchup_steps: u64,
    pub start: StartPolicy,
    /// Real time: a joint command is moved along its own motion from its stamp to the
    /// simulation's present by at most this much (s).
    pub max_extrapolation_s: f64,
    /// Events, peers, late subscribers (ns).
    pub housekeeping_interval_ns: u64,
    /// The helper thread's dead-node cleanup period (ns).
    pub dead_node_cleanup_interval_ns: u64,
    /// Write the run summary here at exit.
    pub stats_json: Option<PathBuf>,
    /// The wheels were chosen here and take the service's wheel commands: compare them with
    /// the disturbance service's once it answers (a difference ends the run).
    pub wheels_check: Option<WheelsCheck>,
}

/// The simulator's own wheel cluster, to be compared with the disturbance service's.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsCheck {
    /// Its name in messages (`pyramid4`, a file, `inline`).
    pub name: String,
    pub cluster: WheelClusterConfig,
}

/// How long the one wheel query may hold the loop.
const WHEELS_QUERY_TIMEOUT: core::time::Duration = core::time::Duration::from_millis(500);

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            prefix: edm_service::DEFAULT_PREFIX.into(),
            mode: Mode::Realtime,
            core: CoreOptions::default(),
            wheel_timeout_ns: 200_000_000,
            stale_timeout_ns: 100_000_000,
            speed: 1.0,
            max_catchup_steps: 10,
            start: StartPolicy::OnCommand,
            max_extrapolation_s: 0.05,
            housekeeping_interval_ns: 10_000_000,
            dead_node_cleanup_interval_ns: edm_service::DEFAULT_DEAD_NODE_CLEANUP_NS,
            stats_json: None,
            wheels_check: None,
        }
    }
}

/// What went wrong while running.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("run options: {0}")]
    Options(String),
    #[error(transparent)]
    Shell(#[from] ShellError),
    #[error("building the simulator")]
    Core(#[from] CoreError),
    #[error("simulator step {step} (t = {time_s} s) failed")]
    Step {
        step: u64,
        time_s: f64,
        #[source]
        source: SimError,
    },
    #[error("the loop timer")]
    Timer(#[from] TimerError),
    #[error("waiting")]
    Wait(#[from] WaitError),
    #[error("the shutdown wake-up")]
    Shutdown(#[from] ShutdownError),
    #[error("receiving")]
    Receive(#[from] StreamReceiveError),
    #[error("publishing")]
    Publish(#[from] PublishError),
    #[error("creating the statistics histograms")]
    Stats(#[source] hdrhistogram::CreationError),
    #[error(transparent)]
    Wheels(#[from] crate::service_wheels::WheelsError),
}

impl RunOptions {
    /// Checks the numbers; `step_s` is the simulator step (s).
    pub fn validate(&self, step_s: f64) -> Result<(), RunError> {
        let bad = |m: String| Err(RunError::Options(m));
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad(format!("speed {} must be positive and finite", self.speed));
        }
        let period = step_s / self.speed;
        if self.mode == Mode::Realtime && period < 1e-5 {
            return bad(format!(
                "a real-time period of {period:e} s (step {step_s} s / speed {}) is below 10 µs",
                self.speed
            ));
        }
        if self.max_catchup_steps == 0 {
            return bad("max_catchup_steps must be ≥ 1".into());
        }
        if !(self.max_extrapolation_s.is_finite() && self.max_extrapolation_s >= 0.0) {
            return bad("max_extrapolation_s must be ≥ 0 and finite".into());
        }
        if self.housekeeping_interval_ns == 0 || self.dead_node_cleanup_interval_ns == 0 {
            return bad("intervals must be > 0".into());
        }
        Ok(())
    }
}

struct Ports {
    joint: StreamSubscriber<JointCommand>,
    /// Only when the wheels take the service's wheel commands.
    wheel: Option<StreamSubscriber<WheelCommand>>,
    state: StreamPublisher<SimState>,
    /// Only when the simulation has wheels.
    telemetry: Option<StreamPublisher<WheelTelemetry>>,
    events: StreamPublisher<Event>,
    /// Asks the disturbance service for its wheels until it answered once
    /// ([`RunOptions::wheels_check`]).
    model_info: Option<RpcClient<ModelInfoRequest, ModelInfoResponse>>,
}

struct Loop<'a> {
    options: &'a RunOptions,
    shell: &'a mut Shell,
    ports: Ports,
    core: SimCore,
    stats: RunStats,
    joint_publishers: usize,
    next_housekeeping_ns: u64,
    /// Wall-clock time of simulated t = 0 (ns).
    origin_ns: Option<u64>,
}

impl Loop<'_> {
    /// Publishes the telemetry, then the state.
    fn publish_outputs(&mut self, lag_ns: i64) -> Result<u64, RunError> {
        let now = now_ns();
        if let Some(t) = &self.ports.telemetry {
            t.publish(*self.core.telemetry_message(now))?;
        }
        self.ports
            .state
            .publish(*self.core.state_message(now, lag_ns))?;
        Ok(now)
    }

    fn wheel_commands_in(&mut self) -> Result<(), RunError> {
        if let Some(w) = &self.ports.wheel {
            w.drain_wakeups()?;
            let core = &mut self.core;
            let now = now_ns();
            w.poll_all(|wc| core.offer_wheel_command(wc, now))?;
        }
        Ok(())
    }

    fn step(&mut self) -> Result<(), RunError> {
        let t0 = now_ns();
        let result = self.core.step(t0);
        let t1 = now_ns();
        RunStats::record(&mut self.stats.step_ns, t1.saturating_sub(t0));
        result.map_err(|source| {
            let sim = self.core.simulator();
            RunError::Step {
                step: sim.steps(),
                time_s: sim.time(),
                source,
            }
        })
    }

    /// Peers, events, late subscribers; cheap when not due (`force`: now).
    fn housekeeping(&mut self, now: u64, force: bool) -> Result<(), RunError> {
        if !force && now < self.next_housekeeping_ns {
            return Ok(());
        }
        self.next_housekeeping_ns = now + self.options.housekeeping_interval_ns;
        self.ports.joint.drain_wakeups()?;
        let wake = self.ports.joint.take_wakeups();
        let dead = self.shell.peers_died(wake.publishers_dead);
        if dead > 0 {
            self.core.push_event(
                now,
                Occurrence::new(EventCode::PeerDied, Severity::Warning).value(dead as f64),
            );
            self.core.reset_sequence();
        }
        let connected = self.ports.joint.publisher_count();
        if connected < self.joint_publishers || wake.publishers_dropped > 0 {
            // A commander left (also one replaced between two housekeepings): the next one
            // may start its sequence again. Nothing else resets it.
            self.core.reset_sequence();
        }
        self.joint_publishers = connected;
        for e in self.core.events() {
            log_event(e);
            self.ports.events.publish(*e)?;
        }
        self.core.clear_events();
        self.ports.state.deliver_history()?;
        if let Some(t) = &self.ports.telemetry {
            t.deliver_history()?;
        }
        self.ports.events.deliver_history()?;
        self.check_wheels()
    }

    /// Once the disturbance service is up: its wheel cluster must be ours.
    fn check_wheels(&mut self) -> Result<(), RunError> {
        let (Some(client), Some(check)) = (&self.ports.model_info, &self.options.wheels_check)
        else {
            return Ok(());
        };
        if client.server_count() == 0 {
            return Ok(());
        }
        match client.call(ModelInfoRequest { reserved: 0 }, WHEELS_QUERY_TIMEOUT) {
            Ok(info) => {
                crate::service_wheels::check(&check.name, &check.cluster, &info)?;
                tracing::info!(
                    "wheel cluster {} is the disturbance service's ({})",
                    check.name,
                    info.wheel_cluster()
                );
            }
            Err(e) => tracing::warn!(
                "could not ask the disturbance service for its wheels ({}); the cluster {} is \
                 not checked",
                edm_process::error_chain(&e),
                check.name
            ),
        }
        self.ports.model_info = None;
        Ok(())
    }

    /// A failed step: say so on the event stream before the error ends the run.
    fn report_failure(&mut self, e: &RunError) {
        if let RunError::Step { step, .. } = e {
            self.core.push_event(
                now_ns(),
                Occurrence::new(EventCode::ComputeFailed, Severity::Fatal)
                    .detail(FAILED_STEP)
                    .sequence(self.core.last_sequence().unwrap_or(0))
                    .value(*step as f64),
            );
        }
    }
}

fn log_event(e: &Event) {
    let code = EventCode::from_code(e.code).map_or("unknown", EventCode::name);
    let severity = Severity::from_code(e.severity).unwrap_or(Severity::Info);
    match severity {
        Severity::Info => tracing::info!(
            code,
            detail = e.detail,
            sequence = e.sequence,
            value = e.value,
            "event"
        ),
        Severity::Caution | Severity::Warning | Severity::Saturated => tracing::warn!(
            code,
            detail = e.detail,
            sequence = e.sequence,
            value = e.value,
            "event"
        ),
        Severity::Fatal => tracing::error!(
            code,
            detail = e.detail,
            sequence = e.sequence,
            value = e.value,
            "event"
        ),
    }
}

impl ServiceLoop for Loop<'_> {
    type Error = RunError;

    fn shell(&mut self) -> &mut Shell {
        self.shell
    }

    fn push_event(&mut self, now_ns: u64, occurrence: Occurrence) {
        self.core.push_event(now_ns, occurrence);
    }

    fn flush(&mut self, now_ns: u64) -> Result<(), RunError> {
        self.housekeeping(now_ns, true)
    }
}

/// Runs the simulator process until SIGINT/SIGTERM (or a failed step). Returns the run
/// summary (also written to `options.stats_json`).
pub fn run(
    model: Model,
    sim_config: &SimConfig,
    settings: &IpcSettings,
    options: &RunOptions,
) -> Result<RunSummary, RunError> {
    options.validate(sim_config.integrator.step_s)?;
    let core = SimCore::new(model, sim_config, options.core)?;
    let mut shell = Shell::join("edm-sim", settings, &options.prefix)?;
    let ports = shell.open(|bus| {
        Ok(Ports {
            joint: bus.subscriber()?,
            wheel: if core.uses_wheel_commands() {
                Some(bus.subscriber()?)
            } else {
                None
            },
            state: bus.publisher()?,
            telemetry: if core.wheel_count() > 0 {
                Some(bus.publisher()?)
            } else {
                None
            },
            events: bus.publisher()?,
            model_info: if options.wheels_check.is_some() {
                Some(bus.model_info_client()?)
            } else {
                None
            },
        })
    })?;
    shell.start_janitor(options.dead_node_cleanup_interval_ns, |_| {})?;
    let mut state = Loop {
        options,
        shell: &mut shell,
        ports,
        core,
        stats: RunStats::new().map_err(RunError::Stats)?,
        joint_publishers: 0,
        next_housekeeping_ns: 0,
        origin_ns: None,
    };
    let start = now_ns();
    edm_service::announce_start(&mut state, start, sim_config.integrator.step_s * 1e9);
    // The initial state: a commander can see the simulator is up before it sends anything.
    let result = state
        .publish_outputs(0)
        .and_then(|_| state.housekeeping(start, true))
        .and_then(|()| {
            tracing::info!(prefix = %options.prefix, mode = options.mode.name(), "edm-sim running");
            match options.mode {
                Mode::Lockstep => lockstep(&mut state),
                Mode::Realtime => realtime(&mut state),
            }
        });
    if let Err(e) = &result {
        state.report_failure(e);
    }
    let end = edm_service::shut_down(&mut state, result)?;

    let sim = state.core.simulator();
    let origin = state.origin_ns.unwrap_or(end);
    let summary = state.stats.summary(
        options.mode.name(),
        sim.step_s(),
        options.speed,
        end.saturating_sub(origin) as f64 * 1e-9,
        sim.time(),
        *state.core.counters(),
        state.core.dropped_events(),
        sim.metrics(),
    );
    edm_service::write_stats_json(options.stats_json.as_deref(), &summary)?;
    Ok(summary)
}

/// Lockstep: one step per joint command, after its wheel command (crate docs).
fn lockstep(state: &mut Loop<'_>) -> Result<(), RunError> {
    let shutdown_fd = raw_fd(shutdown_waker()?);
    let joint_fd = raw_fd(&state.ports.joint);
    let wheel_fd = state.ports.wheel.as_ref().map(raw_fd);
    let mut queue: VecDeque<JointCommand> = VecDeque::with_capacity(LOCKSTEP_QUEUE);
    let mut overflowed = 0u64;
    while !shutdown_requested() {
        let Some(cmd) = queue.pop_front() else {
            let now = now_ns();
            let timeout = state.next_housekeeping_ns.saturating_sub(now).max(1_000);
            if wait_readable(&[joint_fd, shutdown_fd], Some(timeout))? == Woke::Interrupted {
                continue;
            }
            state.ports.joint.drain_wakeups()?;
            state.ports.joint.poll_all(|c| {
                if queue.len() == LOCKSTEP_QUEUE {
                    queue.pop_front();
                    overflowed += 1;
                }
                queue.push_back(*c);
            })?;
            if overflowed > 0 {
                state.core.push_event_rate_limited(
                    now,
                    Occurrence::new(EventCode::CycleSlip, Severity::Warning).detail(1),
                );
                overflowed = 0;
            }
            state.housekeeping(now_ns(), false)?;
            continue;
        };
        let received = now_ns();
        if state.core.offer_joint_command(&cmd, received, 0.0).is_err() {
            state.housekeeping(received, false)?;
            continue;
        }
        if state.core.uses_wheel_commands()
            && !wait_for_wheel_command(state, cmd.sequence, received, wheel_fd, shutdown_fd)?
        {
            break; // shutdown while waiting
        }
        state.step()?;
        let published = state.publish_outputs(0)?;
        if cmd.stamp_ns > 0 && cmd.stamp_ns <= published {
            RunStats::record(
                &mut state.stats.command_to_state_ns,
                published - cmd.stamp_ns,
            );
        }
        if state.origin_ns.is_none() {
            state.origin_ns = Some(received);
        }
        state.housekeeping(published, false)?;
    }
    Ok(())
}

/// Lockstep: waits until the wheel command for joint command `sequence` is there (or a
/// newer one, or the timeout passed, or no service publishes wheel commands), then sets the
/// step's wheel torque. Returns false on shutdown.
fn wait_for_wheel_command(
    state: &mut Loop<'_>,
    sequence: u64,
    received: u64,
    wheel_fd: Option<i32>,
    shutdown_fd: i32,
) -> Result<bool, RunError> {
    let deadline = received.saturating_add(state.options.wheel_timeout_ns);
    loop {
        state.wheel_commands_in()?;
        let now = now_ns();
        let answered = state.core.wheel_answer(sequence) != crate::core::WheelAnswer::Pending;
        let no_source = state
            .ports
            .wheel
            .as_ref()
            .is_none_or(|w| w.publisher_count() == 0);
        if answered || no_source || now >= deadline {
            if answered {
                RunStats::record(&mut state.stats.wheel_wait_ns, now.saturating_sub(received));
            }
            let waited = now.saturating_sub(received) as f64 * 1e-9;
            state.core.use_wheel_answer(sequence, now, waited);
            return Ok(true);
        }
        if shutdown_requested() {
            return Ok(false);
        }
        let until_housekeeping = state.next_housekeeping_ns.saturating_sub(now).max(1_000);
        let timeout = (deadline - now).min(until_housekeeping);
        let fds = [wheel_fd.unwrap_or(-1), shutdown_fd];
        wait_readable(&fds, Some(timeout))?;
        state.housekeeping(now_ns(), false)?;
    }
}

/// Real time: a timerfd at `step_s / speed`; each tick takes the commands that arrived and
/// the steps it owes (up to `max_catchup_steps`), then publishes once.
fn realtime(state: &mut Loop<'_>) -> Result<(), RunError> {
    let options = state.options;
    let step_s = state.core.simulator().step_s();
    let period_ns = ((step_s / options.speed) * 1e9).round().max(1.0) as u64;
    let timer = PeriodicTimer::new(period_ns)?;
    let first_expiry = timer.first_expiry_ns();
    let mut expired = 0u64;
    // Timer expirations at simulated t = 0.
    let mut origin_expired = 0u64;
    if options.start == StartPolicy::Now {
        state.origin_ns = Some(first_expiry.saturating_sub(period_ns));
    }
    while !shutdown_requested() {
        let count = match timer.wait() {
            Ok(e) => e.count,
            Err(TimerError::Interrupted) => continue,
            Err(e) => return Err(e.into()),
        };
        let tick = now_ns();
        expired += count;
        if count > 1 {
            state.stats.overruns += 1;
            state.stats.slipped_periods += count - 1;
            state.core.push_event_rate_limited(
                tick,
                Occurrence::new(EventCode::CycleSlip, Severity::Caution),
            );
        }
        // Inputs.
        let nominal = first_expiry + (expired - 1) * period_ns;
        let max_s = options.max_extrapolation_s;
        let (core, origin) = (&mut state.core, &mut state.origin_ns);
        let started_before = origin.is_some();
        state.ports.joint.poll_all(|c| {
            let o = *origin.get_or_insert(nominal);
            let steps = core.simulator().steps();
            let present = o.saturating_add(steps.saturating_mul(period_ns));
            let s = (present as f64 - c.stamp_ns as f64) * 1e-9;
            let accepted = core
                .offer_joint_command(c, tick, s.clamp(-max_s, max_s))
                .is_ok();
            // Before the start, a refused first command does not start the clock.
            if !accepted && !started_before && core.last_accept_ns().is_none() {
                *origin = None;
            }
        })?;
        if !started_before && state.origin_ns.is_some() {
            origin_expired = expired;
        }
        state.wheel_commands_in()?;
        let Some(origin_ns) = state.origin_ns else {
            state.housekeeping(tick, false)?;
            continue;
        };
        if let Some(last) = state.core.last_accept_ns()
            && tick.saturating_sub(last) > options.stale_timeout_ns
        {
            let now = now_ns();
            state.core.hold_arm(now).map_err(|source| RunError::Step {
                step: state.core.simulator().steps(),
                time_s: state.core.simulator().time(),
                source,
            })?;
        }
        // The steps this tick owes.
        let owed = expired.saturating_sub(origin_expired);
        let behind = owed.saturating_sub(state.core.simulator().steps());
        let n = behind.min(options.max_catchup_steps);
        state.stats.deferred_steps += behind - n;
        for _ in 0..n {
            let now = now_ns();
            state
                .core
                .use_latest_wheel_command(now, options.stale_timeout_ns);
            state.step()?;
        }
        if n > 0 {
            let steps = state.core.simulator().steps();
            let now = now_ns();
            let sim_wall = origin_ns.saturating_add(steps.saturating_mul(period_ns));
            let lag = now as i64 - sim_wall as i64;
            let published = state.publish_outputs(lag)?;
            RunStats::record(&mut state.stats.lag_ns, lag.max(0) as u64);
            RunStats::record(&mut state.stats.tick_ns, published.saturating_sub(tick));
        }
        state.housekeeping(now_ns(), false)?;
    }
    Ok(())
}
