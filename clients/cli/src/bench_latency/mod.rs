//! `edm bench latency`: command → report latency of the disturbance service over iceoryx2,
//! beside the same cycle behind Unix datagram sockets.
//!
//! One commander ([`drive`]) for both transports: stamp a command, send it, wait for its
//! report (blocking in `event` mode, spinning in `poll` mode), record `held − stamp`, then
//! wait for the next send at `--rate` (0: at once): asleep on a timer, or — in poll mode
//! with `--pin`, on a CPU of its own — spinning ([`Pacer`]). Each report also
//! carries when the service started and finished computing, so every sample splits into
//! *to the service* (send, the service's wake-up, its input handling), *compute* and *back*
//! (the report's send, the commander's wake-up and read).

mod children;
mod link;
mod model;
mod output;
pub(crate) mod uds;

use std::io::IsTerminal;
use std::os::unix::net::UnixDatagram;
use std::path::Path;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use edm_bus::Bus;
use edm_ipc::{IpcNode, IpcSettings, shutdown_requested};
use edm_msgs::JointCommand;
use edm_numeric::display::readable;
use edm_os::{PeriodicTimer, TimerError, now_ns};
use hdrhistogram::Histogram;

use crate::Format;
use crate::ipc_args::PipelineArgs;
pub(crate) use children::pin_current;
use children::{Service, sibling};
use link::{IceoryxLink, Link, UdsLink};

/// Which transport(s) to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Transport {
    /// A running `edm-disturbance` on `--prefix` (or, with `both`, one started here).
    Iceoryx2,
    /// The baseline: the same cycle behind a Unix datagram socket, in a child process.
    Uds,
    /// Both, each started here and stopped afterwards, one after the other.
    Both,
}

/// How both ends wait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Mode {
    /// Block: the service in on-command mode (WaitSet on the command event) / a blocking
    /// `recv`; the commander blocks on the report's event / `recv`.
    Event,
    /// Spin: the service in busy-poll mode / a non-blocking `recv` loop; the commander spins
    /// on the report queue / socket until its report is there (and, with `--pin`, on its own
    /// CPU until the next send).
    Poll,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Event => "event",
            Mode::Poll => "poll",
        }
    }
}

#[derive(Debug, Args)]
pub(crate) struct LatencyArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[arg(long, value_enum, default_value_t = Transport::Iceoryx2)]
    transport: Transport,
    #[arg(long, value_enum, default_value_t = Mode::Event)]
    mode: Mode,
    /// Pin the commander to the first CPU and the services it starts to the second
    /// (`--pin 0,1`). A running service (`--transport iceoryx2`) is not moved.
    #[arg(long)]
    pin: Option<String>,
    /// Commands per second, 1 to 100000; 0 = back to back (the next as soon as the report
    /// is held).
    /// Between commands the commander sleeps on a timer; in poll mode with `--pin` it
    /// spins on its own CPU instead (a polling client on a dedicated core).
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Measured commands per transport (after the warm-up).
    #[arg(long, default_value_t = 100_000)]
    samples: u64,
    /// Unmeasured commands first.
    #[arg(long, default_value_t = 1_000)]
    warmup: u64,
    /// The model. With a running service: optional, its model is asked for (model_info)
    /// and a different one is refused. Otherwise the model the started services run.
    #[arg(long)]
    model: Option<String>,
    /// A report not held this long after its command (ms) counts as lost.
    #[arg(long, default_value_t = 100.0)]
    timeout_ms: f64,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// A gap in the spinning commander's clock reads at least this long (ns) is a stall of its
/// CPU (the host's or an interrupt): reads are ≈ 35 ns apart otherwise (`edm bench stalls`).
pub(crate) const PACING_STALL_NS: u64 = 5_000;

/// What one transport measured (ns histograms).
#[derive(Debug)]
pub(crate) struct Measured {
    pub sent: u64,
    pub received: u64,
    pub total: Histogram<u64>,
    pub to_service: Histogram<u64>,
    pub compute: Histogram<u64>,
    pub back: Histogram<u64>,
    /// With a spinning pacer: the totals of the samples sent after the commander's CPU was
    /// stalled (a gap of [`PACING_STALL_NS`] or more) while it paced, and of the others.
    pub pacing: Option<PacingSplit>,
}

/// The samples of a spinning pacer, split by whether its CPU stalled before the send.
#[derive(Debug)]
pub(crate) struct PacingSplit {
    pub after_stall: PacingClass,
    pub clean: PacingClass,
}

/// One class of [`PacingSplit`]: its samples' whole time and time to the service (ns).
#[derive(Debug)]
pub(crate) struct PacingClass {
    pub total: Histogram<u64>,
    pub to_service: Histogram<u64>,
}

/// A latency histogram: 1 ns to 10 s at 3 significant digits.
fn histogram() -> Result<Histogram<u64>, hdrhistogram::CreationError> {
    Histogram::<u64>::new_with_bounds(1, 10_000_000_000, 3)
}

impl Measured {
    /// Empty histograms; with `paced`, the split of a spinning pacer too.
    fn new(paced: bool) -> anyhow::Result<Measured> {
        let h = histogram;
        let class = || -> anyhow::Result<PacingClass> {
            Ok(PacingClass {
                total: h()?,
                to_service: h()?,
            })
        };
        let pacing = if paced {
            Some(PacingSplit {
                after_stall: class()?,
                clean: class()?,
            })
        } else {
            None
        };
        Ok(Measured {
            sent: 0,
            received: 0,
            total: h()?,
            to_service: h()?,
            compute: h()?,
            back: h()?,
            pacing,
        })
    }
}

/// The slowest `--rate` (Hz) other than 0: a slower one would take hours for a useful
/// number of samples (and a period beyond the timer's range never fires).
const MIN_RATE_HZ: f64 = 1.0;
/// The fastest `--rate` (Hz): the service's loop runs at most this often.
const MAX_RATE_HZ: f64 = 100_000.0;

/// The CPUs of `--pin A,B`: (commander, services).
fn parse_pin(pin: &str) -> anyhow::Result<(usize, usize)> {
    let parts: Vec<&str> = pin.split(',').map(str::trim).collect();
    let cpu = |s: &str| {
        s.parse::<usize>()
            .with_context(|| format!("--pin {pin}: {s:?} is not a CPU number"))
    };
    match parts.as_slice() {
        [a, b] => Ok((cpu(a)?, cpu(b)?)),
        _ => anyhow::bail!("--pin {pin}: expected two CPUs, commander then service (e.g. 0,1)"),
    }
}

pub(crate) fn run(args: LatencyArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.rate == 0.0 || (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&args.rate),
        "--rate {}: give 0 (back to back) or {MIN_RATE_HZ} to {MAX_RATE_HZ} Hz",
        readable(args.rate)
    );
    anyhow::ensure!(
        (1..=100_000_000).contains(&args.samples),
        "--samples {}: must be in 1..=100000000",
        args.samples
    );
    anyhow::ensure!(
        args.warmup <= 10_000_000,
        "--warmup {}: at most 10000000",
        args.warmup
    );
    anyhow::ensure!(
        args.timeout_ms.is_finite() && args.timeout_ms > 0.0 && args.timeout_ms <= 60_000.0,
        "--timeout-ms {}: must be in (0, 60000]",
        args.timeout_ms
    );
    let pin = args.pin.as_deref().map(parse_pin).transpose()?;
    if let Some((commander, _)) = pin {
        pin_current(commander).map_err(anyhow::Error::msg)?;
    }
    let settings = args.pipeline.settings()?;
    let result = measure_all(&args, &settings, pin.map(|p| p.1));
    crate::ipc_args::release(&settings);
    let (model_name, results) = result?;
    output::print(&args, &model_name, pin, &results)
}

fn measure_all(
    args: &LatencyArgs,
    settings: &IpcSettings,
    service_cpu: Option<usize>,
) -> anyhow::Result<(String, Vec<(Transport, Measured)>)> {
    let mut results = Vec::new();
    match args.transport {
        Transport::Iceoryx2 => {
            let (name, m) = iceoryx2(args, settings, &args.pipeline.prefix, None)?;
            results.push((Transport::Iceoryx2, m));
            Ok((name, results))
        }
        Transport::Uds => {
            let model = started_model(args)?;
            results.push((Transport::Uds, sockets(args, &model, service_cpu)?));
            Ok((model, results))
        }
        Transport::Both => {
            let model = started_model(args)?;
            let prefix = format!("lat{}", std::process::id());
            let dir = scratch_dir()?;
            let log = dir.path.join("edm-disturbance.log");
            let service = start_disturbance(args, settings, &model, &prefix, service_cpu, &log)?;
            let (_, iox) = iceoryx2(args, settings, &prefix, Some((service, &log)))?;
            results.push((Transport::Iceoryx2, iox));
            results.push((Transport::Uds, sockets(args, &model, service_cpu)?));
            Ok((model, results))
        }
    }
}

/// The model the started services run: `--model`, or the built-in default.
fn started_model(args: &LatencyArgs) -> anyhow::Result<String> {
    let spec = args
        .model
        .clone()
        .unwrap_or_else(|| edm_model::builtin::DEFAULT_MODEL.to_owned());
    // Fail here, naming the model, rather than in a child.
    crate::load_model(&spec)?;
    Ok(spec)
}

/// A temporary directory removed on drop.
struct Scratch {
    path: std::path::PathBuf,
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

fn scratch_dir() -> anyhow::Result<Scratch> {
    let path = std::env::temp_dir().join(format!("edm-bench-latency-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    std::fs::create_dir_all(&path).with_context(|| format!("creating {}", path.display()))?;
    Ok(Scratch { path })
}

fn start_disturbance(
    args: &LatencyArgs,
    settings: &IpcSettings,
    model: &str,
    prefix: &str,
    cpu: Option<usize>,
    log: &Path,
) -> anyhow::Result<Service> {
    let mode = match args.mode {
        Mode::Event => "on-command",
        Mode::Poll => "busy-poll",
    };
    let root = settings.root_path().display().to_string();
    Service::start(
        &sibling("edm-disturbance")?,
        &["--model", model, "--prefix", prefix, "--mode", mode],
        &[
            ("EDM_IPC_PREFIX", settings.prefix()),
            ("EDM_IPC_ROOT", root.as_str()),
        ],
        cpu,
        log,
    )
}

/// iceoryx2: the service on `prefix` (started by us when `started` holds it and its log).
fn iceoryx2(
    args: &LatencyArgs,
    settings: &IpcSettings,
    prefix: &str,
    started: Option<(Service, &Path)>,
) -> anyhow::Result<(String, Measured)> {
    let node = IpcNode::create("edm-bench-latency", settings)?;
    let bus = Bus::new(&node, prefix)?;
    let mut started = started;
    let info = model::ask(&bus, prefix, &mut started)?;
    let name = model::check(args.model.as_deref(), &info)?;
    let commands = model::commands(&info);
    let mut link = IceoryxLink {
        commands: bus.publisher::<JointCommand>()?,
        reports: bus.subscriber()?,
        mode: args.mode,
        undrained: false,
    };
    // Let the service see the new commander before the first command.
    std::thread::sleep(Duration::from_millis(50));
    announce("iceoryx2", args);
    let measured = drive(&mut link, &commands, args);
    drop(link);
    drop(bus);
    drop(node);
    // Stop the started service (if any) before the domain is released.
    drop(started);
    Ok((name, measured?))
}

/// The socket baseline: our socket, the server in a child process, the same commands.
fn sockets(args: &LatencyArgs, model: &str, cpu: Option<usize>) -> anyhow::Result<Measured> {
    let dir = scratch_dir()?;
    let ours = dir.path.join("commander.sock");
    let theirs = dir.path.join("server.sock");
    let socket = UnixDatagram::bind(&ours).context("binding the commander's socket")?;
    let exe = std::env::current_exe().context("locating edm")?;
    let mode = args.mode.name();
    let (ours_s, theirs_s) = (ours.display().to_string(), theirs.display().to_string());
    let mut server = Service::start(
        &exe,
        &[
            "bench",
            "uds-serve",
            "--socket",
            &theirs_s,
            "--peer",
            &ours_s,
            "--model",
            model,
            "--mode",
            mode,
        ],
        &[],
        cpu,
        &dir.path.join("uds-serve.log"),
    )?;
    let up = now_ns() + 10_000_000_000;
    while !theirs.exists() {
        if let Some(status) = server.exited() {
            let log = std::fs::read_to_string(dir.path.join("uds-serve.log")).unwrap_or_default();
            anyhow::bail!("the socket baseline server exited ({status}): {log}");
        }
        anyhow::ensure!(
            now_ns() < up,
            "the socket baseline server did not start in 10 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    socket.connect(&theirs)?;
    let mut link = UdsLink::new(socket, args.mode)?;
    let commands = model::commands_for(crate::load_model(model)?)?;
    announce("uds", args);
    let measured = drive(&mut link, &commands, args);
    let _ = link.socket.send(&[]);
    drop(server);
    measured
}

/// On a terminal, one line before a transport's run: what is measured and, paced, for about
/// how long (a long paced run prints nothing else until its table). Nothing is drawn during
/// the run, which would cost CPU time beside the commander.
fn announce(transport: &str, args: &LatencyArgs) {
    if !std::io::stderr().is_terminal() {
        return;
    }
    let commands = args.warmup + args.samples;
    let length = if args.rate > 0.0 {
        format!(", about {:.0} s", commands as f64 / args.rate)
    } else {
        String::new()
    };
    eprintln!(
        "measuring {transport} ({} mode, {}): {} warm-up + {} timed commands{length}",
        args.mode.name(),
        if args.rate > 0.0 {
            format!("{} Hz", args.rate)
        } else {
            "back to back".to_string()
        },
        args.warmup,
        args.samples
    );
}

/// The commander: warm-up, then `--samples` timed commands.
fn drive(
    link: &mut dyn Link,
    commands: &[JointCommand],
    args: &LatencyArgs,
) -> anyhow::Result<Measured> {
    let mut pacer = Pacer::new(args)?;
    let mut m = Measured::new(matches!(pacer, Pacer::Spin { .. }))?;
    let timeout_ns = (args.timeout_ms * 1e6) as u64;
    let mut sequence = 0u64;
    // The longest gap in the pacer's clock reads before this send (ns; 0 unless it spins).
    let mut paced_gap_ns = 0u64;
    for i in 0..args.warmup + args.samples {
        if shutdown_requested() {
            break;
        }
        sequence += 1;
        let mut command = commands[i as usize % commands.len()];
        command.sequence = sequence;
        command.stamp_ns = now_ns();
        link.send(&command)?;
        let measuring = i >= args.warmup;
        m.sent += u64::from(measuring);
        if let Some((r, held)) = link.receive(sequence, command.stamp_ns + timeout_ns)?
            && measuring
        {
            m.received += 1;
            let total = held.saturating_sub(command.stamp_ns);
            let started = r.compute_stamp_ns.saturating_sub(r.compute_time_ns);
            m.total.saturating_record(total.max(1));
            m.to_service
                .saturating_record(started.saturating_sub(command.stamp_ns).max(1));
            m.compute.saturating_record(r.compute_time_ns.max(1));
            m.back
                .saturating_record(held.saturating_sub(r.compute_stamp_ns).max(1));
            if let Some(split) = &mut m.pacing {
                let to_service = started.saturating_sub(command.stamp_ns).max(1);
                let class = if paced_gap_ns >= PACING_STALL_NS {
                    &mut split.after_stall
                } else {
                    &mut split.clean
                };
                class.total.saturating_record(total.max(1));
                class.to_service.saturating_record(to_service);
            }
        }
        link.prepare_next()?;
        paced_gap_ns = pacer.wait()?;
    }
    Ok(m)
}

/// When the commander sends its next command: at once (`--rate 0`), or at the next tick of
/// `--rate`, waited for asleep on a timer or, in poll mode on a core of its own (`--pin`),
/// spinning on the clock. Spinning keeps the commander's core awake and its caches warm,
/// as a polling client on a dedicated core is; it never spins on the service's core (an
/// unpinned commander may share it, so it sleeps).
enum Pacer {
    BackToBack,
    Sleep(PeriodicTimer),
    Spin { period_ns: u64, next_ns: u64 },
}

impl Pacer {
    fn new(args: &LatencyArgs) -> anyhow::Result<Pacer> {
        if args.rate <= 0.0 {
            return Ok(Pacer::BackToBack);
        }
        let period_ns = (1e9 / args.rate).round() as u64;
        Ok(if args.mode == Mode::Poll && args.pin.is_some() {
            Pacer::Spin {
                period_ns,
                next_ns: now_ns() + period_ns,
            }
        } else {
            Pacer::Sleep(PeriodicTimer::new(period_ns)?)
        })
    }

    /// Returns at the next tick (a tick already past: at once, and the grid moves on), with
    /// the longest gap (ns) between two of its clock reads when it spins (0 otherwise): a
    /// stall of the commander's CPU just before the send.
    fn wait(&mut self) -> anyhow::Result<u64> {
        let mut longest_gap = 0;
        match self {
            Pacer::BackToBack => {}
            Pacer::Sleep(timer) => match timer.wait() {
                Ok(_) | Err(TimerError::Interrupted) => {}
                Err(e) => return Err(e.into()),
            },
            Pacer::Spin { period_ns, next_ns } => {
                let (now, gap) = spin_until(*next_ns, now_ns, shutdown_requested);
                longest_gap = gap;
                *next_ns = tick_after(*next_ns, *period_ns, now);
            }
        }
        Ok(longest_gap)
    }
}

/// Spins on `clock` until it reads `deadline_ns` or later (or `stop` says so); returns the
/// last reading and the longest gap between two consecutive readings (ns).
fn spin_until(
    deadline_ns: u64,
    mut clock: impl FnMut() -> u64,
    stop: impl Fn() -> bool,
) -> (u64, u64) {
    let mut now = clock();
    let mut longest_gap = 0;
    while now < deadline_ns && !stop() {
        std::hint::spin_loop();
        let read = clock();
        longest_gap = longest_gap.max(read.saturating_sub(now));
        now = read;
    }
    (now, longest_gap)
}

/// The tick after `tick` on its grid of `period_ns`: the next one, or — when `now_ns` is
/// already past that (the commander was late by a period or more) — the first one after
/// `now_ns`, so a late send is not followed by a burst of catch-up sends.
fn tick_after(tick: u64, period_ns: u64, now_ns: u64) -> u64 {
    let next = tick + period_ns;
    if next > now_ns {
        next
    } else {
        now_ns + period_ns - (now_ns - next) % period_ns
    }
}

#[cfg(test)]
mod tests {
    use super::{spin_until, tick_after};

    #[test]
    fn the_spinning_pacer_reports_its_longest_gap_between_clock_reads() {
        let readings = [100, 135, 170, 10_170, 10_205, 12_000, 12_040];
        let mut it = readings.iter().copied();
        let (now, gap) = spin_until(12_000, || it.next().unwrap(), || false);
        assert_eq!((now, gap), (12_000, 10_000));
        let mut it = readings.iter().copied();
        assert_eq!(spin_until(150, || it.next().unwrap(), || false), (170, 35));
        // Already past: no spin, no gap.
        let mut it = readings.iter().copied();
        assert_eq!(spin_until(50, || it.next().unwrap(), || false), (100, 0));
        // Asked to stop: returns at once.
        let mut it = readings.iter().copied();
        assert_eq!(spin_until(12_000, || it.next().unwrap(), || true), (100, 0));
    }

    #[test]
    fn a_late_commander_skips_to_the_next_tick_after_now_on_the_same_grid() {
        let p = 1_000_000;
        assert_eq!(
            tick_after(5 * p, p, 5 * p + 10),
            6 * p,
            "on time: the next tick"
        );
        assert_eq!(tick_after(5 * p, p, 6 * p - 1), 6 * p);
        assert_eq!(
            tick_after(5 * p, p, 6 * p),
            7 * p,
            "exactly at it: the one after"
        );
        assert_eq!(
            tick_after(5 * p, p, 8 * p + 3),
            9 * p,
            "late by periods: no burst"
        );
        for now in [6 * p + 1, 7 * p + p / 2, 20 * p - 1] {
            let t = tick_after(5 * p, p, now);
            assert!(
                t > now && t - now <= p && t.is_multiple_of(p),
                "{now} -> {t}"
            );
        }
    }
}
