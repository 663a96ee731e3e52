//! `edm bench kernel`: the kernel's entry points timed in-process; `edm bench latency`
//! (in [`crate::bench_latency`]): a running service measured over shared memory;
//! `edm bench stalls` (in [`crate::bench_stalls`]): the machine's own stalls of a CPU.

use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use edm_dynamics::{
    JointState, KernelError, Workspace,
    articulated::{BaseLoad, forward_dynamics, inverse_dynamics},
    crba::mass_matrix,
    disturbance::disturbance_matrix,
    evaluate,
    rnea::bias_forces,
};
use edm_model::Model;
use serde_json::json;

use crate::Format;

#[derive(Debug, Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the kernel: the per-cycle evaluation (A, B, Z2, SVD, null basis, wheel terms) and,
    /// as stages to compare with other libraries, Z alone, the full H, the bias, the O(n)
    /// forward dynamics (`aba`) and the hybrid inverse dynamics the simulator uses.
    ///
    /// For each stage: a warm-up, then each call timed separately on varying joint states
    /// (a smooth sweep, so branch predictors see realistic input); prints the median and the
    /// tails. Build with --release for meaningful numbers; a few hundred iterations make a
    /// smoke run.
    Kernel(KernelArgs),
    /// Command-to-report latency: of a running disturbance service (`--transport iceoryx2`,
    /// start it first, e.g. `edm-disturbance --prefix bench --mode on-command`), of the
    /// socket baseline (`uds`), or both side by side.
    ///
    /// `--transport both` starts the two services it compares (the real edm-disturbance over
    /// iceoryx2, and the same cycle behind a Unix datagram socket in a child process), one
    /// after the other, and prints the ratio per percentile.
    Latency(crate::bench_latency::LatencyArgs),
    /// How often and how long this machine takes a CPU away from a thread that wants all of
    /// it (the hypervisor's steal, interrupts): spins on `--cpu` reading the clock and
    /// records every gap, with /proc/stat's steal time meanwhile. Each gap is time no loop
    /// on that CPU can use, so it states the fewest slips a loop at each `--rate` that keeps
    /// the CPU busy would have counted there (compare `tools/bench-service.sh`'s slips; a
    /// loop that sleeps also waits for the host to give its halted vCPU back, which this
    /// cannot see).
    Stalls(crate::bench_stalls::StallArgs),
    /// The socket baseline's server (started by `edm bench latency`).
    #[command(hide = true)]
    UdsServe(crate::bench_latency::uds::UdsServeArgs),
}

#[derive(Debug, Args)]
pub(crate) struct KernelArgs {
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Timed calls per stage (1 to 100000000).
    #[arg(long, default_value_t = 200_000)]
    iterations: usize,
    /// Untimed calls per stage first (at most 100000000).
    #[arg(long, default_value_t = 20_000)]
    warmup: usize,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

pub(crate) fn run(command: BenchCommand) -> anyhow::Result<()> {
    match command {
        BenchCommand::Kernel(a) => kernel(&a),
        BenchCommand::Latency(a) => crate::bench_latency::run(a),
        BenchCommand::Stalls(a) => crate::bench_stalls::run(a),
        BenchCommand::UdsServe(a) => crate::bench_latency::uds::serve(a),
    }
}

/// What `edm bench kernel` times, in this order.
const STAGES: [(&str, &str); 6] = [
    (
        "cycle",
        "evaluate: A, B, Z, SVD of Z2, rank, null basis, wheel terms",
    ),
    (
        "z",
        "disturbance_matrix: forward kinematics, A, B, Z = -A^-1 B",
    ),
    ("mass_matrix", "crba::mass_matrix: the full (6+n)x(6+n) H"),
    ("bias", "rnea::bias_forces: C(q, nu) nu, zero acceleration"),
    (
        "aba",
        "articulated::forward_dynamics: nu_dot from (q, nu, tau), floating base, O(n)",
    ),
    (
        "hybrid",
        "articulated::inverse_dynamics: base acceleration and efforts from (q, nu, qdd)",
    ),
];

/// The median and tails of one stage's per-call times (ns).
#[derive(Debug, Clone, Copy)]
struct Timing {
    median: u64,
    p99: u64,
    p999: u64,
    max: u64,
}

/// The joint state of sample `k`: a smooth sweep (rad, rad/s, rad/s²).
fn set_state(k: usize, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
    let t = k as f64 * 1e-3;
    for j in 0..q.len() {
        let w = 0.5 + 0.1 * j as f64;
        q[j] = 0.8 * (w * t + j as f64).sin();
        qd[j] = 0.8 * w * (w * t + j as f64).cos();
        qdd[j] = -0.8 * w * w * (w * t + j as f64).sin();
    }
}

/// Times `stage` (one of [`STAGES`]) on the sweep: `warmup` untimed calls, then `iterations`
/// calls timed one by one.
fn time_stage(
    model: &Model,
    stage: &str,
    iterations: usize,
    warmup: usize,
) -> anyhow::Result<Timing> {
    let n = model.dof();
    let mut ws = Workspace::new(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // ν = [v, ω, q̇] for the bias: a slowly moving spacecraft and the sweep's joint rates.
    let mut nu = vec![0.0; 6 + n];
    nu[..6].copy_from_slice(&[0.01, -0.02, 0.03, 0.02, -0.01, 0.015]);
    let call = |ws: &mut Workspace, q: &[f64], qd: &[f64], qdd: &[f64], nu: &mut [f64]| match stage
    {
        "cycle" => evaluate(model, ws, JointState { q, qd, qdd }),
        "z" => disturbance_matrix(model, ws, q),
        "mass_matrix" => mass_matrix(model, ws, q),
        // The sweep's accelerations serve as efforts (N·m): any smooth input will do.
        "aba" => {
            nu[6..].copy_from_slice(qd);
            forward_dynamics(model, ws, q, nu, qdd, &BaseLoad::NONE)
        }
        "hybrid" => {
            nu[6..].copy_from_slice(qd);
            inverse_dynamics(model, ws, q, nu, qdd, &BaseLoad::NONE)
        }
        _ => {
            nu[6..].copy_from_slice(qd);
            bias_forces(model, ws, q, nu)
        }
    };
    let context = || format!("kernel stage {stage}");
    for k in 0..warmup {
        set_state(k, &mut q, &mut qd, &mut qdd);
        call(&mut ws, &q, &qd, &qdd, &mut nu).with_context(context)?;
    }
    let mut samples = vec![0u64; iterations];
    for (k, sample) in samples.iter_mut().enumerate() {
        set_state(k, &mut q, &mut qd, &mut qdd);
        let start = Instant::now();
        let r: Result<(), KernelError> = call(&mut ws, &q, &qd, &qdd, &mut nu);
        *sample = start.elapsed().as_nanos() as u64;
        r.with_context(context)?;
    }
    samples.sort_unstable();
    let pick = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
    Ok(Timing {
        median: pick(0.5),
        p99: pick(0.99),
        p999: pick(0.999),
        max: samples[samples.len() - 1],
    })
}

/// The most `--iterations` (and `--warmup`) per stage: 800 MB of samples, a few minutes.
const MAX_ITERATIONS: usize = 100_000_000;

fn kernel(args: &KernelArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_ITERATIONS).contains(&args.iterations),
        "--iterations {}: must be in 1..={MAX_ITERATIONS} (each stage keeps every sample, 8 \
         bytes each)",
        args.iterations
    );
    anyhow::ensure!(
        args.warmup <= MAX_ITERATIONS,
        "--warmup {}: at most {MAX_ITERATIONS}",
        args.warmup
    );
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let mut timings = Vec::with_capacity(STAGES.len());
    for (stage, _) in STAGES {
        timings.push(time_stage(&model, stage, args.iterations, args.warmup)?);
    }
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    match args.format {
        Format::Json => {
            let stages: serde_json::Map<String, serde_json::Value> = STAGES
                .iter()
                .zip(&timings)
                .map(|((stage, what), t)| {
                    let v = json!({
                        "median_ns": t.median, "p99_ns": t.p99, "p999_ns": t.p999,
                        "max_ns": t.max, "description": what,
                    });
                    (stage.to_string(), v)
                })
                .collect();
            let cycle = timings[0];
            // The top-level figures are the per-cycle evaluation's (as before the stages).
            println!(
                "{}",
                json!({
                    "model": model.name(), "dof": n, "iterations": args.iterations,
                    "median_ns": cycle.median, "p99_ns": cycle.p99, "p999_ns": cycle.p999,
                    "max_ns": cycle.max, "build": profile, "stages": stages,
                })
            )
        }
        Format::Text => {
            println!(
                "kernel, model {} (n = {n}), {} iterations per stage, {profile} build \
                 (each time includes ~20 ns of clock reads)",
                model.name(),
                args.iterations
            );
            for ((stage, what), t) in STAGES.iter().zip(&timings) {
                println!(
                    "  {stage:<12} median {:>6} ns, p99 {:>6} ns, p99.9 {:>6} ns, max {:>9} ns  ({what})",
                    t.median, t.p99, t.p999, t.max
                );
            }
        }
    }
    Ok(())
}
