//! `edm command`: stream joint commands into a pipeline at a fixed rate.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use edm_bus::Bus;
use edm_ipc::{IpcNode, shutdown_requested};
use edm_model::Model;
use edm_msgs::JointCommand;
use edm_numeric::{Profile, ProfiledPath, Side};
use edm_os::{PeriodicTimer, TimerError, now_ns};
use edm_simulation::trajectory::{Trajectory, parse_csv};

use crate::ipc_args::PipelineArgs;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Demo {
    /// Every joint swings sinusoidally (amplitude within its limits, a different frequency
    /// per joint).
    Sine,
    /// Rest-to-rest minimum-jerk moves between two configurations, back and forth.
    Minjerk,
}

#[derive(Debug, Args)]
pub(crate) struct CommandArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    /// Model whose joints are commanded. Default: the running disturbance service's (asked
    /// over model_info); a model given here must be the service's, or the command is refused.
    #[arg(long)]
    model: Option<String>,
    /// Joint trajectory CSV: header `t,<joint names…>` (s, rad or m), in any column order.
    /// Optional columns `qd_<joint>` and `qdd_<joint>` give rates and accelerations (then all
    /// columns are interpolated linearly); without them positions are interpolated by a C²
    /// cubic spline and differentiated analytically.
    #[arg(long, conflicts_with = "demo")]
    trajectory: Option<PathBuf>,
    /// A built-in motion instead of a file.
    #[arg(long, value_enum)]
    demo: Option<Demo>,
    /// Commands per second, 0.001 to 20000.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Stop after this many seconds (default: the trajectory's end, or forever for demos).
    #[arg(long)]
    duration: Option<f64>,
    /// Repeat the trajectory until stopped (Ctrl-C).
    #[arg(long = "loop")]
    repeat: bool,
    /// First sequence number.
    #[arg(long, default_value_t = 1)]
    first_sequence: u64,
}

/// Where the commands come from.
enum Source {
    Trajectory(Trajectory),
    Linear(LinearTable),
    Sine {
        amplitude: Vec<f64>,
        center: Vec<f64>,
        omega: Vec<f64>,
    },
}

impl Source {
    fn period(&self) -> Option<f64> {
        match self {
            Source::Trajectory(t) => Some(t.end_time() - t.start_time()),
            Source::Linear(l) => Some(l.times[l.times.len() - 1] - l.times[0]),
            Source::Sine { .. } => None,
        }
    }

    fn start(&self) -> f64 {
        match self {
            Source::Trajectory(t) => t.start_time(),
            Source::Linear(l) => l.times[0],
            Source::Sine { .. } => 0.0,
        }
    }

    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            Source::Trajectory(tr) => tr.sample(t, Side::Right, q, qd, qdd),
            Source::Linear(l) => l.sample(t, q, qd, qdd),
            Source::Sine {
                amplitude,
                center,
                omega,
            } => {
                for j in 0..q.len() {
                    let (s, c) = (omega[j] * t).sin_cos();
                    q[j] = center[j] + amplitude[j] * s;
                    qd[j] = amplitude[j] * omega[j] * c;
                    qdd[j] = -amplitude[j] * omega[j] * omega[j] * s;
                }
            }
        }
    }
}

/// Samples with given rates and accelerations, interpolated linearly per column.
struct LinearTable {
    times: Vec<f64>,
    /// Per row: q, qd, qdd (3n values).
    rows: Vec<Vec<f64>>,
}

impl LinearTable {
    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let n = q.len();
        let k = self
            .times
            .partition_point(|&x| x <= t)
            .clamp(1, self.times.len() - 1);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let a = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let (r0, r1) = (&self.rows[k - 1], &self.rows[k]);
        for j in 0..n {
            let lerp = |c: usize| r0[c] + a * (r1[c] - r0[c]);
            q[j] = lerp(j);
            qd[j] = lerp(n + j);
            qdd[j] = lerp(2 * n + j);
        }
    }
}

fn read_source(args: &CommandArgs, model: &Model) -> anyhow::Result<Source> {
    let names: Vec<&str> = model.joint_names().collect();
    if let Some(path) = &args.trajectory {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let header = text
            .lines()
            .find(|l| !l.trim_start().starts_with('#'))
            .unwrap_or_default();
        if header.split(',').any(|c| c.trim().starts_with("qd_")) {
            return Ok(Source::Linear(
                parse_with_rates(&text, &names).with_context(|| format!("{}", path.display()))?,
            ));
        }
        let spline =
            parse_csv(text.as_bytes(), &names).with_context(|| format!("{}", path.display()))?;
        return Ok(Source::Trajectory(spline.into()));
    }
    let n = model.dof();
    let (lo, hi): (Vec<f64>, Vec<f64>) = model
        .joints()
        .iter()
        .map(|j| j.limits.position.unwrap_or((-1.0, 1.0)))
        .unzip();
    match args.demo {
        Some(Demo::Sine) => {
            let center: Vec<f64> = (0..n).map(|j| 0.5 * (lo[j] + hi[j])).collect();
            let amplitude: Vec<f64> = (0..n).map(|j| (0.25 * (hi[j] - lo[j])).min(0.6)).collect();
            let mut omega: Vec<f64> = (0..n)
                .map(|j| 2.0 * std::f64::consts::PI * (0.2 + 0.07 * j as f64))
                .collect();
            // Keep within the velocity and acceleration limits the service enforces.
            for (j, joint) in model.joints().iter().enumerate() {
                if let Some(v) = joint.limits.velocity {
                    omega[j] = omega[j].min(0.8 * v / amplitude[j]);
                }
                if let Some(a) = joint.limits.acceleration {
                    omega[j] = omega[j].min((0.8 * a / amplitude[j]).sqrt());
                }
            }
            Ok(Source::Sine {
                amplitude,
                center,
                omega,
            })
        }
        Some(Demo::Minjerk) => {
            let a: Vec<f64> = (0..n).map(|j| lo[j] + 0.35 * (hi[j] - lo[j])).collect();
            let b: Vec<f64> = (0..n).map(|j| lo[j] + 0.65 * (hi[j] - lo[j])).collect();
            let path = ProfiledPath::through(
                0.0,
                vec![a.clone(), b, a],
                &[3.0, 3.0],
                Profile::MinimumJerk,
            )?;
            Ok(Source::Trajectory(path.into()))
        }
        None => bail!("give --trajectory CSV or --demo sine|minjerk"),
    }
}

/// CSV with `t`, every joint, and `qd_<joint>`, `qdd_<joint>` for every joint.
fn parse_with_rates(text: &str, names: &[&str]) -> anyhow::Result<LinearTable> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = rdr.headers()?.clone();
    let n = names.len();
    let col = |name: &str| header.iter().position(|h| h == name);
    let t_col = col("t").context("the header has no 't' column")?;
    let mut cols = Vec::with_capacity(3 * n);
    for prefix in ["", "qd_", "qdd_"] {
        for name in names {
            let key = format!("{prefix}{name}");
            cols.push(col(&key).with_context(|| format!("the header has no '{key}' column (with rates, every joint needs q, qd_ and qdd_ columns)"))?);
        }
    }
    let mut times = Vec::new();
    let mut rows = Vec::new();
    for (i, record) in rdr.records().enumerate() {
        let record = record?;
        let value = |c: usize| -> anyhow::Result<f64> {
            let text = record.get(c).unwrap_or("");
            let v: f64 = text
                .parse()
                .with_context(|| format!("row {}: '{text}' is not a number", i + 1))?;
            anyhow::ensure!(v.is_finite(), "row {}: value not finite", i + 1);
            Ok(v)
        };
        let t = value(t_col)?;
        if let Some(&prev) = times.last() {
            anyhow::ensure!(
                t > prev,
                "row {}: time {t} s does not increase (previous {prev} s)",
                i + 1
            );
        }
        times.push(t);
        rows.push(
            cols.iter()
                .map(|&c| value(c))
                .collect::<anyhow::Result<Vec<f64>>>()?,
        );
    }
    anyhow::ensure!(times.len() >= 2, "the trajectory needs at least two rows");
    Ok(LinearTable { times, rows })
}

/// The slowest `--rate` (Hz): one command every 1000 s (slower, a period beyond the timer's
/// range would never send the second command).
const MIN_RATE_HZ: f64 = 0.001;
/// The fastest `--rate` (Hz).
const MAX_RATE_HZ: f64 = 20_000.0;

pub(crate) fn run(args: CommandArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&args.rate),
        "--rate {}: must be in [{MIN_RATE_HZ}, {MAX_RATE_HZ}] Hz",
        edm_numeric::display::readable(args.rate)
    );
    let settings = args.pipeline.settings()?;
    let result = stream(&args, &settings);
    crate::ipc_args::release(&settings);
    result
}

fn stream(args: &CommandArgs, settings: &edm_ipc::IpcSettings) -> anyhow::Result<()> {
    let node = IpcNode::create("edm-command", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let model =
        crate::service_model::resolve(&bus, args.model.as_deref(), edm_bus::DEFAULT_QUERY_TIMEOUT)?;
    let n = model.dof();
    anyhow::ensure!(
        n <= edm_msgs::MAX_JOINTS,
        "the model has {n} joints; commands carry at most {}",
        edm_msgs::MAX_JOINTS
    );
    let source = read_source(args, &model)?;
    let publisher = bus.open(Bus::publisher::<JointCommand>)?;
    let period_ns = (1e9 / args.rate).round() as u64;
    let timer = PeriodicTimer::new(period_ns)?;
    let duration = match (args.duration, args.repeat, source.period()) {
        (Some(d), _, _) => Some(d),
        (None, false, Some(p)) => Some(p),
        _ => None,
    };
    eprintln!(
        "streaming {} joint commands at {} Hz to edm/{}/joint_command{}",
        model.name(),
        args.rate,
        args.pipeline.prefix,
        duration
            .map(|d| format!(" for {d:.3} s"))
            .unwrap_or_else(|| " until Ctrl-C".into())
    );
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut sequence = args.first_sequence;
    let start = now_ns();
    let mut sent = 0u64;
    while !shutdown_requested() {
        // One clock reading: the sample's time is its stamp.
        let now = now_ns();
        let elapsed = (now - start) as f64 * 1e-9;
        if duration.is_some_and(|d| elapsed > d) {
            break;
        }
        let mut t = source.start() + elapsed;
        if args.repeat
            && let Some(p) = source.period()
            && p > 0.0
        {
            t = source.start() + elapsed % p;
        }
        source.sample(t, &mut q, &mut qd, &mut qdd);
        let cmd =
            JointCommand::new(sequence, now, &q, &qd, &qdd).context("building the command")?;
        publisher.publish(cmd)?;
        sequence += 1;
        sent += 1;
        match timer.wait() {
            Ok(_) | Err(TimerError::Interrupted) => {}
            Err(e) => return Err(e.into()),
        }
    }
    eprintln!(
        "sent {sent} commands (sequence {}..{})",
        args.first_sequence,
        sequence.saturating_sub(1)
    );
    drop(publisher);
    drop(bus);
    drop(node);
    Ok(())
}
