//! The recorder's loop: joins the pipeline through the service shell, wakes on its own 2 ms
//! timer (subscribers without listeners, so no publish of the pipeline notifies it; a signal
//! wakes it at once), takes every sample's bytes into the spool ([`crate::spool`]:
//! preallocated slots over a bounded `crossbeam` channel), and never blocks. The writer
//! thread runs at `SCHED_IDLE` (nice 19 where that is refused): JSON encoding, zstd and file
//! I/O use only CPU time the pipeline's processes do not want, so a recorded pipeline is not
//! slowed by them; a writer that fails ends the run at once with its error. Latest-value
//! samples give way at half the spool's bound, queued ones only at the bound (counted,
//! reported).
//! On SIGINT / SIGTERM, `--duration` or `--count` the receiving stops, the spool drains
//! (progress on a terminal) and the file is finished.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::Duration;

use edm_ipc::{IpcSettings, StreamReceiveError, shutdown_requested};
use edm_msgs::{ModelInfoRequest, Occurrence, Topic};
use edm_os::{Background, PeriodicTimer, TimerError, now_ns};
use edm_recording::metadata::{ConfigSource, ModelSource, RecordingMetadata, SourceError};
use edm_recording::{RecordingError, RecordingWriter, WriteSummary};
use edm_service::{LoopWaitSet, ServiceLoop, Shell, ShellError};

use crate::receive::{Clock, Ports, TopicCounts};
use crate::spool::{SpoolGauge, SpoolLimits, SpoolReceiver, SpoolSender, SpoolStats, spool};

/// The receive thread's period (ns): it takes every queued sample of every topic this often.
/// Taking a few samples per topic each time costs far less than waking once per sample
/// (≈ 3 000 wake-ups a second at 1 kHz); the shallowest recorder queue, 64 reports, holds
/// 6.4 ms at 10 kHz, so nothing queued is missed while the thread is scheduled within 4 ms.
pub const RECEIVE_PERIOD_NS: u64 = 2_000_000;

/// What went wrong (each cause once).
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Shell(#[from] ShellError),
    #[error(transparent)]
    Bus(#[from] edm_bus::BusError),
    #[error("receiving")]
    Receive(#[from] StreamReceiveError),
    #[error("the loop tick")]
    Timer(#[from] TimerError),
    #[error(transparent)]
    Source(#[from] SourceError),
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("starting the writer thread")]
    Thread(#[source] std::io::Error),
    #[error("the writer thread panicked")]
    WriterPanicked,
}

/// What to record and for how long.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    pub path: PathBuf,
    /// Topic namespace of the pipeline.
    pub prefix: String,
    /// The stream topics to record.
    pub topics: Vec<Topic>,
    /// Stop after this many seconds.
    pub duration_s: Option<f64>,
    /// Stop after this many messages.
    pub count: Option<u64>,
    /// The model the service runs (a file or a built-in name): stored for `replay --check`.
    pub model: Option<String>,
    /// The service's configuration file (`None`: its built-in default, when `model` is set).
    pub config: Option<PathBuf>,
    /// Progress on stderr (only when it is a terminal).
    pub progress: bool,
    /// The command line, for the metadata.
    pub command_line: String,
    /// The spool's bounds.
    pub spool: SpoolLimits,
}

/// What a recording run did.
#[derive(Debug, Clone, Default)]
pub struct RecordSummary {
    pub counts: Vec<(Topic, TopicCounts)>,
    pub written: WriteSummary,
    /// From the start of receipt to its end (s).
    pub seconds: f64,
    /// From the end of receipt until the spool was written (s).
    pub drain_seconds: f64,
    /// How full the spool was, at the end of receipt.
    pub spool: SpoolStats,
    /// The writer thread's scheduling class (`None`: the thread did not start).
    pub writer_class: Option<Background>,
}

impl RecordSummary {
    /// Samples lost anywhere: dropped for a full queue, or skipped in a sequence.
    pub fn lost(&self, topic: Topic) -> u64 {
        self.counts
            .iter()
            .filter(|(t, _)| *t == topic)
            .map(|(_, c)| c.dropped + c.gaps.map_or(0, |g| g.missed))
            .sum()
    }
}

struct Recorder<'s> {
    shell: &'s mut Shell,
}

impl ServiceLoop for Recorder<'_> {
    type Error = RecordError;
    fn shell(&mut self) -> &mut Shell {
        self.shell
    }
    /// A recorder is a passive observer: it publishes nothing, its events go to the log.
    fn push_event(&mut self, _now_ns: u64, occurrence: Occurrence) {
        tracing::debug!(?occurrence, "recorder event");
    }
    fn flush(&mut self, _now_ns: u64) -> Result<(), RecordError> {
        Ok(())
    }
}

fn metadata(
    options: &RecordOptions,
    clock: &Clock,
    model_info_json: Option<String>,
) -> Result<RecordingMetadata, RecordError> {
    let model = options
        .model
        .as_deref()
        .map(ModelSource::resolve)
        .transpose()?;
    let config = if model.is_some() || options.config.is_some() {
        Some(ConfigSource::resolve(options.config.as_deref())?)
    } else {
        None
    };
    Ok(RecordingMetadata {
        command_line: options.command_line.clone(),
        prefix: options.prefix.clone(),
        clock_offset_ns: clock.offset_ns(),
        model,
        config,
        model_info_json,
    })
}

/// Asks the disturbance service for its model information (if one runs), as JSON.
fn model_info(shell: &Shell) -> Option<String> {
    let client = shell.open(|bus| bus.model_info_client()).ok()?;
    if client.server_count() == 0 {
        return None;
    }
    let info = client
        .call(ModelInfoRequest { reserved: 0 }, Duration::from_secs(1))
        .ok()?;
    let codec = edm_recording::codec::model_info_codec();
    let mut out = Vec::new();
    // SAFETY: ModelInfoResponse is repr(C) plain data whose described fields tile it
    // without padding (edm_msgs::describe tests), so all its bytes are initialised.
    let bytes = unsafe {
        core::slice::from_raw_parts(
            (&info as *const edm_msgs::ModelInfoResponse).cast::<u8>(),
            size_of::<edm_msgs::ModelInfoResponse>(),
        )
    };
    codec.encode_into(bytes, &mut out);
    String::from_utf8(out).ok()
}

/// What the writer thread returns: its scheduling class and the finished file's summary.
type WriterResult = (Background, Result<WriteSummary, RecordingError>);

fn spawn_writer(
    mut writer: RecordingWriter,
    rx: SpoolReceiver,
) -> Result<JoinHandle<WriterResult>, RecordError> {
    std::thread::Builder::new()
        .name("edm-record-writer".into())
        .spawn(move || {
            // The lowest class before any work: encoding and compression (zstd runs in this
            // thread: no worker threads) must never take CPU time the pipeline wants.
            let class = edm_os::enter_background();
            if class != Background::Idle {
                tracing::warn!("the writer thread could not enter SCHED_IDLE: {class:?}");
            }
            let r = rx
                .drain(|s| writer.write(s.topic, s.log_time_ns, s.publish_time_ns, s.payload()))
                .and_then(|()| writer.finish());
            (class, r)
        })
        .map_err(RecordError::Thread)
}

/// Waits for the writer to drain the spool, with a progress line on a terminal.
fn wait_for_drain(
    handle: JoinHandle<WriterResult>,
    gauge: &SpoolGauge,
    progress: bool,
) -> Result<WriterResult, RecordError> {
    let written_at_start = gauge.written();
    let mut last = now_ns();
    let mut printed = false;
    while !handle.is_finished() {
        std::thread::sleep(Duration::from_millis(20));
        let now = now_ns();
        if progress && now.saturating_sub(last) >= 250_000_000 {
            eprint!(
                "\r  draining the spool: {:.1} MB left, {} samples written since the stop   ",
                gauge.in_flight_bytes() as f64 / 1e6,
                gauge.written() - written_at_start
            );
            let _ = std::io::stderr().flush();
            last = now;
            printed = true;
        }
    }
    if printed {
        eprintln!();
    }
    handle.join().map_err(|_| RecordError::WriterPanicked)
}

/// The payload size of each recorded topic (bytes).
fn payload_sizes(topics: &[Topic]) -> Vec<(Topic, usize)> {
    topics
        .iter()
        .filter_map(|t| edm_recording::codec::describe_topic(*t).map(|d| (*t, d.size)))
        .collect()
}

/// Records until SIGINT/SIGTERM, `--duration` or `--count`; the file is finished (summary,
/// index, footer) in every case but a crash.
pub fn record(
    settings: &IpcSettings,
    options: &RecordOptions,
) -> Result<RecordSummary, RecordError> {
    let mut shell = Shell::join("edm-record", settings, &options.prefix)?;
    shell.start_janitor(edm_service::DEFAULT_DEAD_NODE_CLEANUP_NS, |_| {})?;
    let clock = Clock::measure();
    let meta = metadata(options, &clock, model_info(&shell))?;
    if let (Some(info), Some(m)) = (&meta.model_info_json, &meta.model) {
        tracing::info!("service model info {info}; recording model {}", m.spec);
    }
    let writer = RecordingWriter::create(&options.path, &options.topics, &meta)?;
    let (mut tx, rx, gauge) = spool(&payload_sizes(&options.topics), options.spool);
    let handle = spawn_writer(writer, rx)?;
    // The subscribers last, right before the loop takes from them: from the moment a
    // publisher sees them, samples queue (and a latest-value queue overflows within a few
    // cycles).
    let ports = shell.open(|bus| Ports::open(&options.topics, bus))?;

    let start = now_ns();
    let mut state = Recorder { shell: &mut shell };
    edm_service::announce_start(&mut state, start, 0.0);
    let result = receive_loop(&ports, &clock, &mut tx, options, start);
    let spool_stats = tx.stats();
    // The writer drains what is spooled, then finishes the file.
    drop(tx);
    let end = edm_service::shut_down(&mut state, result.map(|_| ()));
    let progress = options.progress && std::io::stderr().is_terminal();
    if progress {
        eprintln!();
    }
    let stopped = now_ns();
    let (class, written) = wait_for_drain(handle, &gauge, progress)?;
    let drain_seconds = now_ns().saturating_sub(stopped) as f64 * 1e-9;
    let end = end?;
    Ok(RecordSummary {
        counts: ports.counts(),
        written: written?,
        seconds: end.saturating_sub(start) as f64 * 1e-9,
        drain_seconds,
        spool: spool_stats,
        writer_class: Some(class),
    })
}

fn receive_loop(
    ports: &Ports,
    clock: &Clock,
    spool: &mut SpoolSender,
    options: &RecordOptions,
    start: u64,
) -> Result<(), RecordError> {
    // Paced by its own timer, not woken by the pipeline: the subscribers have no listeners,
    // so recording adds no wake-up to any producer's publish.
    let waitset = LoopWaitSet::new()?;
    let tick = PeriodicTimer::new(RECEIVE_PERIOD_NS)?;
    let tick_guard = waitset.attach(&tick)?;
    let _stop = waitset.attach_shutdown()?;
    let progress = options.progress && std::io::stderr().is_terminal();
    let deadline = options
        .duration_s
        .map(|d| start.saturating_add((d.max(0.0) * 1e9) as u64));
    let mut taken: u64 = 0;
    let mut last_report = (start, 0u64);
    let mut failure: Option<RecordError> = None;
    loop {
        if shutdown_requested()
            || failure.is_some()
            || deadline.is_some_and(|d| now_ns() >= d)
            || options.count.is_some_and(|c| taken >= c)
        {
            break;
        }
        waitset.wait(|id| {
            if id.has_event_from(&tick_guard) {
                let _ = tick.read();
            }
            CallbackProgression::Continue
        })?;
        match ports.take_all(clock, spool) {
            Ok(n) => taken += n as u64,
            Err(e) => failure = Some(e.into()),
        }
        if spool.writer_gone() {
            // Writing failed (a full disk, a removed directory): stop receiving now; the
            // writer's error, not a count of samples lost at the spool's bound, is the result.
            break;
        }
        if progress {
            let now = now_ns();
            if now.saturating_sub(last_report.0) >= 500_000_000 {
                let rate = (taken - last_report.1) as f64 / ((now - last_report.0) as f64 * 1e-9);
                let bytes = std::fs::metadata(&options.path)
                    .map(|m| m.len())
                    .unwrap_or(0);
                eprint!(
                    "\r  recording {}: {taken} messages, {rate:.0} msg/s, {:.1} MB, \
                     {:.1} MB spooled   ",
                    options.path.display(),
                    bytes as f64 / 1e6,
                    spool.stats().in_flight_bytes as f64 / 1e6
                );
                let _ = std::io::stderr().flush();
                last_report = (now, taken);
            }
        }
    }
    failure.map_or(Ok(()), Err)
}

use edm_ipc::CallbackProgression;
