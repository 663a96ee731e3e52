//! The process loop: the plan server, the joint-command publisher, the stream timer, shutdown.
//!
//! Idle, the loop sleeps in an iceoryx2 WaitSet on the plan server and the shutdown wake-up;
//! the shell's janitor thread ([`edm_service::Shell`]) removes dead nodes' resources, also
//! while a trajectory is streamed. While a trajectory is
//! streamed, it sleeps on a `CLOCK_MONOTONIC` timerfd at the stream's period, publishes one
//! [`JointCommand`] per tick (skipping samples only after missed ticks, to stay on the time
//! grid) and answers requests between ticks; a new request stops the running stream first.

use std::time::Instant;

use edm_ipc::{
    CallbackProgression, IpcSettings, PublishError, RpcServeError, StreamPublisher,
    shutdown_requested,
};
use edm_model::Model;
use edm_msgs::{JointCommand, PlanRequest, PlanResponse};
use edm_os::{PeriodicTimer, TimerError, now_ns};
use edm_service::{LoopWaitSet, Shell, ShellError};

use crate::planning::{PlanFailure, Planner};
use crate::request::PlanSpec;
use crate::response;
use crate::stream::TrajectoryStream;

/// Default stream and sample rate (Hz).
pub const DEFAULT_RATE_HZ: f64 = 1000.0;

/// The janitor's dead-node cleanup period (ns).
pub const DEAD_NODE_CLEANUP_NS: u64 = 1_000_000_000;

/// What went wrong while running.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Shell(#[from] ShellError),
    #[error("the stream timer")]
    Timer(#[from] TimerError),
    #[error("publishing a joint command")]
    Publish(#[from] PublishError),
    #[error("answering a plan request")]
    Serve(#[from] RpcServeError),
}

/// Options of one run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Namespace of the pipeline's topics.
    pub prefix: String,
    /// Stream rate when a request gives none (Hz).
    pub default_rate_hz: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            prefix: edm_service::DEFAULT_PREFIX.into(),
            default_rate_hz: DEFAULT_RATE_HZ,
        }
    }
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunSummary {
    pub requests: u64,
    pub planned: u64,
    pub failed: u64,
    pub streams_completed: u64,
    /// Streams stopped by a newer request.
    pub streams_preempted: u64,
    pub commands_sent: u64,
    /// Samples not sent because timer ticks were missed.
    pub samples_skipped: u64,
}

/// The loop's state between requests and ticks.
struct State {
    planner: Planner,
    options: RunOptions,
    stream: Option<TrajectoryStream>,
    /// A stream planned during the last `serve`, to start once the responses are out.
    starting: Option<TrajectoryStream>,
    /// Sequence of the next joint command (strictly increasing over the whole run).
    next_sequence: u64,
    summary: RunSummary,
}

impl State {
    /// Plans one request and answers it.
    fn handle(&mut self, req: &PlanRequest) -> PlanResponse {
        self.summary.requests += 1;
        if let Some(old) = self.stream.take().or_else(|| self.starting.take()) {
            let (sent, _) = old.progress();
            self.summary.streams_preempted += 1;
            tracing::info!(sent, "a new request stops the running stream");
        }
        let started = Instant::now();
        let outcome = PlanSpec::parse(req, self.planner.model(), self.options.default_rate_hz)
            .map_err(PlanFailure::from)
            .and_then(|spec| self.planner.plan(&spec).map(|p| (spec, p)));
        let ms = started.elapsed().as_secs_f64() * 1e3;
        match outcome {
            Ok((spec, plan)) => {
                self.summary.planned += 1;
                let first = if spec.stream {
                    let first = self.next_sequence;
                    self.next_sequence += plan.trajectory.len() as u64;
                    self.starting = Some(TrajectoryStream::new(plan.trajectory.clone(), first));
                    first
                } else {
                    0
                };
                tracing::info!(
                    request = req.request_id,
                    method = ?spec.method,
                    samples = plan.trajectory.len(),
                    disturbance_rad = plan.metrics.rotational_disturbance_rad,
                    stream = spec.stream,
                    "planned in {ms:.1} ms: {}",
                    plan.summary
                );
                response::planned(req.request_id, &plan, first)
            }
            Err(failure) => {
                self.summary.failed += 1;
                tracing::warn!(
                    request = req.request_id,
                    status = ?failure.status(),
                    "not planned ({ms:.1} ms): {}",
                    edm_process::error_chain(&failure)
                );
                response::failed(req.request_id, &failure)
            }
        }
    }
}

/// Runs the planner until SIGINT/SIGTERM; returns its counters. A signal during start-up
/// (which interrupts iceoryx2 while it opens a service) is a clean stop, not an error.
pub fn run(
    model: Model,
    settings: &IpcSettings,
    options: &RunOptions,
) -> Result<RunSummary, ServiceError> {
    match serve_until_shutdown(model, settings, options) {
        Err(e @ ServiceError::Shell(_)) if shutdown_requested() => {
            tracing::info!(
                "shutdown requested during start-up ({})",
                edm_process::error_chain(&e)
            );
            Ok(RunSummary::default())
        }
        other => other,
    }
}

fn serve_until_shutdown(
    model: Model,
    settings: &IpcSettings,
    options: &RunOptions,
) -> Result<RunSummary, ServiceError> {
    let mut shell = Shell::join("edm-planner", settings, &options.prefix)?;
    // The publisher first: once clients see the server, every port exists.
    let (commands, server) = shell.open(|bus| {
        let commands: StreamPublisher<JointCommand> = bus.publisher()?;
        Ok((commands, bus.plan_server()?))
    })?;
    shell.start_janitor(DEAD_NODE_CLEANUP_NS, |_| {})?;
    let waitset = LoopWaitSet::new()?;
    let request_guard = waitset.attach(&server)?;
    let _stop = waitset.attach_shutdown()?;
    tracing::info!(
        prefix = %options.prefix,
        "edm-planner running ({} joints, default rate {} Hz)",
        model.dof(),
        options.default_rate_hz
    );
    let mut state = State {
        planner: Planner::new(model),
        options: options.clone(),
        stream: None,
        starting: None,
        next_sequence: 1,
        summary: RunSummary::default(),
    };
    let mut timer: Option<PeriodicTimer> = None;
    while !shutdown_requested() {
        if let (Some(t), Some(stream)) = (&timer, &mut state.stream) {
            let ticks = match t.wait() {
                Ok(e) => e.count,
                Err(TimerError::Interrupted) => continue,
                Err(e) => return Err(e.into()),
            };
            if let Some(cmd) = stream.advance(ticks, now_ns()) {
                commands.publish(cmd)?;
                state.summary.commands_sent += 1;
            }
            if stream.done() {
                let (sent, skipped) = stream.progress();
                state.summary.streams_completed += 1;
                state.summary.samples_skipped += skipped;
                tracing::info!(sent, skipped, "stream complete");
                state.stream = None;
                timer = None;
            }
            server.serve(|req| state.handle(req))?;
        } else {
            let mut asked = false;
            waitset.wait(|id| {
                asked |= id.has_event_from(&request_guard);
                CallbackProgression::Continue
            })?;
            if asked {
                server.serve(|req| state.handle(req))?;
            }
        }
        // A stream planned while serving starts now, after its response went out: the first
        // command at once, the rest on the timer.
        if let Some(mut stream) = state.starting.take() {
            if let Some(cmd) = stream.advance(1, now_ns()) {
                commands.publish(cmd)?;
                state.summary.commands_sent += 1;
            }
            if stream.done() {
                state.summary.streams_completed += 1;
                timer = None;
            } else {
                timer = Some(PeriodicTimer::new(stream.period_ns())?);
                state.stream = Some(stream);
            }
        }
    }
    if let Some(stream) = &state.stream {
        tracing::info!(
            sent = stream.progress().0,
            "shutdown stops the running stream"
        );
    }
    Ok(state.summary)
}
