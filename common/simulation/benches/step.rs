//! Cost of one simulator step for the 7-DOF model at a 1 ms step, and the real-time factor.
//!
//! `cargo bench -p edm-simulation --bench step` (criterion medians per step), then three 60 s
//! simulated runs per mode timed by the wall clock and by the thread's CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`: on a machine shared with other work the wall clock also counts
//! the time the thread waited for a core; the CPU time does not): real-time factor =
//! simulated / measured time, the median of the three.
#![allow(clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group};

#[path = "shared/modes.rs"]
mod modes;
use modes::{CASES, MODEL, simulator};

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("step_1ms/{MODEL}"));
    for (name, mode, arm) in CASES {
        let mut sim = simulator(mode, arm);
        group.bench_function(name, |b| {
            b.iter(|| {
                sim.step().unwrap();
                black_box(sim.state().time_s)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_step);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // A criterion filter (a name fragment) limits the wall-clock runs too (profiling one mode).
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    println!(
        "\nreal-time factor, {MODEL}, 1 ms step, 60 s simulated per mode, median of 3 runs \
         (wall clock | thread CPU time):"
    );
    for (name, mode, arm) in CASES {
        if filter.as_ref().is_some_and(|f| !name.contains(f.as_str())) {
            continue;
        }
        let (mut wall, mut cpu) = (Vec::new(), Vec::new());
        for _ in 0..3 {
            let mut sim = simulator(mode, arm);
            let (start, cpu_start) = (Instant::now(), thread_cpu_s());
            while sim.time() < 60.0 - 1e-9 {
                sim.step().unwrap();
            }
            cpu.push(thread_cpu_s() - cpu_start);
            wall.push(start.elapsed().as_secs_f64());
        }
        let (wall, cpu) = (median(&mut wall), median(&mut cpu));
        println!(
            "  {name:<24} {:>7.2} µs/step, {:>6.0}x real time | {:>7.2} µs/step, {:>6.0}x",
            wall / 60_000.0 * 1e6,
            60.0 / wall,
            cpu / 60_000.0 * 1e6,
            60.0 / cpu
        );
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The calling thread's CPU time (s).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the kernel knows.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
