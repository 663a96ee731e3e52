//! The process loop: the plan server, the joint-command publisher, the stream timer, the
//! planning worker, shutdown.
//!
//! Planning runs on the [`Worker`] thread; the loop only takes requests, hands one to the
//! worker and answers it when the worker is done. While a plan is computed the loop answers
//! every other request at once — `busy`, or `cancelled` for the plan a cancel request stops —
//! and a SIGINT/SIGTERM ends it at once (the request being planned is answered `cancelled`).
//! Idle, the loop sleeps in an iceoryx2 WaitSet on the plan server and the shutdown wake-up;
//! planning, it wakes every [`WORKER_POLL`] to collect the result. The shell's janitor thread
//! ([`edm_service::Shell`]) removes dead nodes' resources. While a trajectory is streamed,
//! it sleeps on a `CLOCK_MONOTONIC` timerfd at the stream's period, publishes one
//! [`JointCommand`] per tick (skipping samples only after missed ticks, to stay on the time
//! grid) and takes requests between ticks; a new plan request stops the running stream first.

use std::time::Duration;

use edm_ipc::{
    CallbackProgression, HeldRequest, IpcSettings, PublishError, RpcServeError, RpcServer,
    StreamPublisher, shutdown_requested,
};
use edm_model::Model;
use edm_msgs::{JointCommand, PlanRequest, PlanResponse};
use edm_os::{PeriodicTimer, TimerError, now_ns};
use edm_service::{LoopWaitSet, Shell, ShellError};

use crate::planning::{PlanFailure, Planner};
use crate::request::Action;
use crate::response;
use crate::stream::TrajectoryStream;
use crate::worker::{Done, Worker, WorkerError};

/// Default stream and sample rate (Hz).
pub const DEFAULT_RATE_HZ: f64 = 1000.0;

/// The janitor's dead-node cleanup period (ns).
pub const DEAD_NODE_CLEANUP_NS: u64 = 1_000_000_000;

/// How often the loop looks for the worker's result while a plan is computed.
pub const WORKER_POLL: Duration = Duration::from_millis(1);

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
    #[error(transparent)]
    Worker(#[from] WorkerError),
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
    /// Requests answered `busy` (another plan was being computed).
    pub busy: u64,
    /// Plans cancelled (by a cancel request or the shutdown).
    pub cancelled: u64,
    pub streams_completed: u64,
    /// Streams stopped by a newer request.
    pub streams_preempted: u64,
    pub commands_sent: u64,
    /// Samples not sent because timer ticks were missed.
    pub samples_skipped: u64,
}

type Server = RpcServer<PlanRequest, PlanResponse>;
type Held = HeldRequest<PlanRequest, PlanResponse>;

/// What the worker is doing.
enum Work {
    Idle,
    /// Planning the held request.
    Planning {
        held: Held,
        request_id: u64,
    },
    /// Finishing a cancelled plan, whose result is dropped.
    Discarding {
        request_id: u64,
    },
}

/// The loop's state between requests and ticks.
struct State {
    model: Model,
    worker: Worker,
    work: Work,
    options: RunOptions,
    stream: Option<TrajectoryStream>,
    /// A stream planned since the last tick, to start once its response is out.
    starting: Option<TrajectoryStream>,
    /// Sequence of the next joint command (strictly increasing over the whole run).
    next_sequence: u64,
    summary: RunSummary,
}

impl State {
    fn stop_stream(&mut self, why: &str) {
        if let Some(old) = self.stream.take().or_else(|| self.starting.take()) {
            let (sent, _) = old.progress();
            self.summary.streams_preempted += 1;
            tracing::info!(sent, "{why} stops the running stream");
        }
    }

    /// Takes every pending request: answers it at once, or hands it to the worker.
    fn take_requests(&mut self, server: &Server) -> Result<(), ServiceError> {
        while let Some(held) = server.take()? {
            self.summary.requests += 1;
            let req = *held.payload();
            match Action::parse(&req, &self.model, self.options.default_rate_hz) {
                Err(e) => {
                    let failure = PlanFailure::from(e);
                    self.summary.failed += 1;
                    tracing::warn!(
                        request = req.request_id,
                        "invalid request: {}",
                        edm_process::error_chain(&failure)
                    );
                    server.answer(held, response::failed(req.request_id, &failure))?;
                }
                Ok(Action::Cancel) => {
                    self.stop_stream("a cancel request");
                    let note = match std::mem::replace(&mut self.work, Work::Idle) {
                        Work::Planning {
                            held: planning,
                            request_id,
                        } => {
                            self.summary.cancelled += 1;
                            let by = format!("by request {}", req.request_id);
                            server.answer(planning, response::cancelled(request_id, &by))?;
                            self.work = Work::Discarding { request_id };
                            format!("request {request_id}")
                        }
                        other => {
                            self.work = other;
                            "nothing: no plan was being computed".to_owned()
                        }
                    };
                    tracing::info!(request = req.request_id, "cancel request: cancelled {note}");
                    server.answer(held, response::cancelled(req.request_id, &note))?;
                }
                Ok(Action::Plan(spec)) => match &self.work {
                    Work::Planning { request_id, .. } | Work::Discarding { request_id } => {
                        self.summary.busy += 1;
                        let busy = response::busy(req.request_id, *request_id);
                        server.answer(held, busy)?;
                    }
                    Work::Idle => {
                        self.stop_stream("a new request");
                        self.worker.submit(*spec)?;
                        self.work = Work::Planning {
                            held,
                            request_id: req.request_id,
                        };
                    }
                },
            }
        }
        Ok(())
    }

    /// Answers the worker's result, if it is there.
    fn collect(&mut self, server: &Server) -> Result<(), ServiceError> {
        let Some(done) = self.worker.try_done()? else {
            return Ok(());
        };
        match std::mem::replace(&mut self.work, Work::Idle) {
            Work::Planning { held, .. } => {
                let response = self.answer_done(done);
                server.answer(held, response)?;
            }
            Work::Discarding { request_id } => {
                tracing::info!(
                    request = request_id,
                    "the cancelled plan finished ({:.1} ms); its result is dropped",
                    done.ms
                );
            }
            Work::Idle => {}
        }
        Ok(())
    }

    fn answer_done(&mut self, done: Done) -> PlanResponse {
        let Done { spec, outcome, ms } = done;
        match outcome {
            Ok(plan) => {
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
                    request = spec.request_id,
                    method = ?spec.problem.method,
                    samples = plan.trajectory.len(),
                    disturbance_rad = plan.metrics.rotational_disturbance_rad,
                    stream = spec.stream,
                    "planned in {ms:.1} ms: {}",
                    plan.summary
                );
                response::planned(spec.request_id, &plan, first)
            }
            Err(failure) => {
                self.summary.failed += 1;
                tracing::warn!(
                    request = spec.request_id,
                    status = ?failure.status(),
                    "not planned ({ms:.1} ms): {}",
                    edm_process::error_chain(&failure)
                );
                response::failed(spec.request_id, &failure)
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
        worker: Worker::start(Planner::new(model.clone()))?,
        model,
        work: Work::Idle,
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
            state.take_requests(&server)?;
        } else {
            let mut asked = false;
            let mut on_event = |id: edm_ipc::WaitSetAttachmentId<edm_ipc::Ipc>| {
                asked |= id.has_event_from(&request_guard);
                CallbackProgression::Continue
            };
            if matches!(state.work, Work::Idle) {
                waitset.wait(&mut on_event)?;
            } else {
                waitset.wait_timeout(&mut on_event, WORKER_POLL)?;
            }
            if asked {
                state.take_requests(&server)?;
            }
        }
        state.collect(&server)?;
        // A stream planned since the last tick starts now, after its response went out: the
        // first command at once, the rest on the timer.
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
    if let Work::Planning { held, request_id } = std::mem::replace(&mut state.work, Work::Idle) {
        state.summary.cancelled += 1;
        tracing::info!(
            request = request_id,
            "shutdown cancels the plan being computed"
        );
        server.answer(
            held,
            response::cancelled(request_id, "by the planner's shutdown"),
        )?;
    }
    Ok(state.summary)
}
