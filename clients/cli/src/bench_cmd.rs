//! `edm bench kernel`: the per-cycle evaluation timed in-process; `edm bench latency`
//! (in [`crate::bench_latency`]): a running service measured over shared memory.

use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use edm_dynamics::{JointState, Workspace, evaluate};
use serde_json::json;

use crate::Format;

#[derive(Debug, Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the per-cycle kernel evaluation (A, B, Z2, SVD, null basis, wheel terms).
    ///
    /// Runs a warm-up, then times each evaluation separately on varying joint states
    /// (a smooth sweep, so branch predictors see realistic input) and prints the median and
    /// the 99th percentile. Build with --release for meaningful numbers.
    Kernel(KernelArgs),
    /// Command-to-report latency of a running disturbance service (start it first, e.g.
    /// `edm-disturbance --prefix bench --mode on-command`).
    Latency(crate::bench_latency::LatencyArgs),
}

#[derive(Debug, Args)]
pub(crate) struct KernelArgs {
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Timed evaluations.
    #[arg(long, default_value_t = 200_000)]
    iterations: usize,
    /// Untimed evaluations first.
    #[arg(long, default_value_t = 20_000)]
    warmup: usize,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

pub(crate) fn run(command: BenchCommand) -> anyhow::Result<()> {
    match command {
        BenchCommand::Kernel(a) => kernel(&a),
        BenchCommand::Latency(a) => crate::bench_latency::run(a),
    }
}

fn kernel(args: &KernelArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.iterations > 0, "--iterations must be positive");
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let set_state = |k: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]| {
        let t = k as f64 * 1e-3;
        for j in 0..n {
            let w = 0.5 + 0.1 * j as f64;
            q[j] = 0.8 * (w * t + j as f64).sin();
            qd[j] = 0.8 * w * (w * t + j as f64).cos();
            qdd[j] = -0.8 * w * w * (w * t + j as f64).sin();
        }
    };
    for k in 0..args.warmup {
        set_state(k, &mut q, &mut qd, &mut qdd);
        evaluate(
            &model,
            &mut ws,
            JointState {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            },
        )
        .context("kernel evaluation")?;
    }
    let mut samples = vec![0u64; args.iterations];
    for (k, sample) in samples.iter_mut().enumerate() {
        set_state(k, &mut q, &mut qd, &mut qdd);
        let start = Instant::now();
        let r = evaluate(
            &model,
            &mut ws,
            JointState {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            },
        );
        *sample = start.elapsed().as_nanos() as u64;
        r.context("kernel evaluation")?;
    }
    samples.sort_unstable();
    let pick = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
    let (median, p99, p999, max) = (
        pick(0.5),
        pick(0.99),
        pick(0.999),
        samples[samples.len() - 1],
    );
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    match args.format {
        Format::Json => println!(
            "{}",
            json!({
                "model": model.name(), "dof": n, "iterations": args.iterations,
                "median_ns": median, "p99_ns": p99, "p999_ns": p999, "max_ns": max,
                "build": profile,
            })
        ),
        Format::Text => {
            println!(
                "kernel evaluation, model {} (n = {n}), {} iterations, {profile} build",
                model.name(),
                args.iterations
            );
            println!(
                "  median {median} ns, p99 {p99} ns, p99.9 {p999} ns, max {max} ns (each includes ~20 ns of clock reads)"
            );
        }
    }
    Ok(())
}
