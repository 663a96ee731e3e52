//! `edm bench latency`: command-to-report latency of a running disturbance service.

use clap::Args;
use edm_bus::Bus;
use edm_ipc::{IpcNode, shutdown_requested};
use edm_msgs::{DisturbanceReport, JointCommand};
use edm_os::{PeriodicTimer, TimerError, now_ns};
use hdrhistogram::Histogram;
use serde_json::json;

use crate::Format;
use crate::ipc_args::PipelineArgs;

#[derive(Debug, Args)]
pub(crate) struct LatencyArgs {
    #[command(flatten)]
    pipeline: PipelineArgs,
    /// The service's model (to build valid commands).
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Commands per second.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Seconds to measure (after one second of warm-up).
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// Publishes stamped commands at a fixed rate and, for each report that comes back, records
/// `now − command stamp`: the time from publishing a command to holding the service's report
/// for it (both clocks are this machine's CLOCK_MONOTONIC). Spins on the report stream between
/// commands, so the measurement adds no wake-up latency of its own.
pub(crate) fn run(args: LatencyArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.rate.is_finite() && args.rate > 0.0 && args.rate <= 20_000.0,
        "--rate must be in (0, 20000] Hz"
    );
    anyhow::ensure!(
        args.duration.is_finite() && args.duration > 0.0,
        "--duration must be positive"
    );
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let settings = args.pipeline.settings()?;
    let result = measure(&args, &settings, n);
    crate::ipc_args::release(&settings);
    result
}

fn measure(args: &LatencyArgs, settings: &edm_ipc::IpcSettings, n: usize) -> anyhow::Result<()> {
    let node = IpcNode::create("edm-bench-latency", settings)?;
    let bus = Bus::new(&node, &args.pipeline.prefix)?;
    let commands = bus.publisher::<JointCommand>()?;
    let reports = bus.subscriber::<DisturbanceReport>()?;
    let period_ns = (1e9 / args.rate).round() as u64;
    let timer = PeriodicTimer::new(period_ns)?;
    let mut histogram = Histogram::<u64>::new_with_bounds(1, 10_000_000_000, 3)?;
    let warmup_end = now_ns() + 1_000_000_000;
    let end = warmup_end + (args.duration * 1e9) as u64;
    let (mut sent, mut received) = (0u64, 0u64);
    let mut sequence = 1u64;
    let zeros = vec![0.0; n];
    while !shutdown_requested() && now_ns() < end {
        let t = sequence as f64 * 1e-3;
        let q: Vec<f64> = (0..n).map(|j| 0.2 * (t + j as f64).sin()).collect();
        let stamp = now_ns();
        let cmd = JointCommand::new(sequence, stamp, &q, &zeros, &zeros)
            .ok_or_else(|| anyhow::anyhow!("the model has more joints than a command carries"))?;
        commands.publish(cmd)?;
        let measuring = stamp >= warmup_end;
        sent += u64::from(measuring);
        // Until the next period: every report that arrives (for this or an earlier command)
        // is timed against the stamp it carries.
        let deadline = stamp + period_ns;
        while now_ns() < deadline {
            reports.poll_all(|r| {
                if r.command_stamp_ns >= warmup_end {
                    received += 1;
                    histogram.saturating_record(now_ns().saturating_sub(r.command_stamp_ns).max(1));
                }
            })?;
            std::hint::spin_loop();
        }
        sequence += 1;
        match timer.wait() {
            Ok(_) | Err(TimerError::Interrupted) => {}
            Err(e) => return Err(e.into()),
        }
    }
    // Stragglers.
    let straggle_end = now_ns() + 20_000_000;
    while now_ns() < straggle_end {
        reports.poll_all(|r| {
            if r.command_stamp_ns >= warmup_end {
                received += 1;
                histogram.saturating_record(now_ns().saturating_sub(r.command_stamp_ns).max(1));
            }
        })?;
    }
    let lost = sent.saturating_sub(received);
    let q = |p: f64| histogram.value_at_quantile(p) as f64 / 1000.0;
    match args.format {
        Format::Json => println!(
            "{}",
            json!({
                "rate_hz": args.rate, "sent": sent, "received": received, "lost": lost,
                "latency_us": {"p50": q(0.5), "p90": q(0.9), "p99": q(0.99), "p999": q(0.999), "max": histogram.max() as f64 / 1000.0},
            })
        ),
        Format::Text => {
            println!(
                "{sent} commands at {} Hz, {received} reports, {lost} lost (latest-value streams drop reports a slow reader misses)",
                args.rate
            );
            println!(
                "command → report latency: p50 {:.1} µs, p90 {:.1} µs, p99 {:.1} µs, p99.9 {:.1} µs, max {:.1} µs",
                q(0.5),
                q(0.9),
                q(0.99),
                q(0.999),
                histogram.max() as f64 / 1000.0
            );
        }
    }
    Ok(())
}
