//! `edm bench stalls`: how often, and for how long, this machine takes a CPU away from a
//! thread that wants all of it — the floor under any periodic loop's slips on that CPU.
//!
//! One thread, pinned to `--cpu` (at `SCHED_FIFO` with `--rt-priority`, as the service's
//! loop runs), reads `CLOCK_MONOTONIC` back to back for `--seconds`. Consecutive reads are
//! ≈ 20–40 ns apart; a longer gap is time the thread did not run: the hypervisor running
//! another guest on this vCPU (steal), an interrupt or softirq of this guest, or (at the
//! ordinary scheduler) another thread of this guest. Nothing the loop does can recover such
//! time, so each gap sets a floor under the slips a loop at rate `f` counts on that CPU
//! while it keeps the CPU busy (busy-poll, the hybrid wait's spin, its computation),
//! however short its computation ([`SlipFloor`]). A loop that sleeps is not stalled while
//! its vCPU is halted, but then waits for the host to give the vCPU back: the meter cannot
//! see that delay, so for a sleeping loop the floor is the busy part's only.

use anyhow::Context;
use clap::Args;
use edm_os::{enter_realtime, now_ns, thread_cpu_ns};
use hdrhistogram::Histogram;
use serde_json::json;

use crate::Format;
use crate::bench_latency::pin_current;

#[derive(Debug, Args)]
pub(crate) struct StallArgs {
    /// The CPU to measure: the one the loop runs on (pin the loop there too).
    #[arg(long, default_value_t = 0)]
    cpu: usize,
    /// How long to spin (s, more than 0 and at most 3600). The CPU is fully busy meanwhile.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Loop rates (Hz, 1 to 1000000; comma-separated or repeated) whose fewest possible
    /// slips to state.
    #[arg(long, value_delimiter = ',', default_values_t = [1000, 10000])]
    rate: Vec<u64>,
    /// Spin at SCHED_FIFO with this priority (1-99), as `edm-disturbance --rt-priority`
    /// does (needs CAP_SYS_NICE). 0: the ordinary scheduler, so this guest's other threads
    /// count as stalls too.
    #[arg(long, default_value_t = 0)]
    rt_priority: i32,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// The longest run allowed (s).
const MAX_SECONDS: f64 = 3600.0;
/// The highest rate accepted (Hz): a 1 µs period.
const MAX_RATE_HZ: u64 = 1_000_000;
/// Gaps shorter than this are the clock read and the loop themselves, not stalls (ns).
const STALL_FLOOR_NS: u64 = 1_000;
/// Stall lengths counted separately (ns): 10 µs, 100 µs, 1 ms.
const THRESHOLDS_NS: [u64; 3] = [10_000, 100_000, 1_000_000];
/// The longest stalls listed with the time they began.
const LONGEST_KEPT: usize = 8;

/// The fewest slips a loop with period `period_ns` must count if it keeps the stalled CPU
/// busy through the stalls.
///
/// A loop counts `k − 1` slips when its wait returns `k` grid points after the last one it
/// served (the timerfd and hybrid waits of `edm_os`). A stall of `g` ns spans at least
/// `⌊g / period⌋` grid points, all of which the loop sees at its first read after the
/// stall, so it adds at least `⌊g / period⌋ − 1` slips; stalls between two reads add up
/// (each interval's grid points are distinct, and the read consumes one point in all).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SlipFloor {
    pub(crate) rate_hz: u64,
    period_ns: u64,
    pub(crate) slips: u64,
}

impl SlipFloor {
    pub(crate) fn new(rate_hz: u64) -> SlipFloor {
        SlipFloor {
            rate_hz,
            period_ns: 1_000_000_000 / rate_hz,
            slips: 0,
        }
    }

    #[inline(always)]
    pub(crate) fn add_stall(&mut self, gap_ns: u64) {
        self.slips += (gap_ns / self.period_ns).saturating_sub(1);
    }
}

/// What one spin saw.
#[derive(Debug)]
struct Spin {
    wall_ns: u64,
    /// The thread's CPU time over the spin (ns): the guest's view of how long it ran.
    cpu_ns: u64,
    reads: u64,
    /// Gaps of at least [`STALL_FLOOR_NS`] (ns).
    stalls: Histogram<u64>,
    /// Per threshold of [`THRESHOLDS_NS`]: how many stalls reached it and their total (ns).
    over: [(u64, u64); 3],
    /// The longest stalls: (start since the spin began, length), both ns; longest first.
    longest: [(u64, u64); LONGEST_KEPT],
    floors: Vec<SlipFloor>,
}

/// Spins for `duration_ns`, recording every gap between clock reads of at least
/// [`STALL_FLOOR_NS`]. The histogram is sized before the spin (1 µs to an hour, saturating
/// beyond), so recording a stall does not resize it.
fn spin(duration_ns: u64, mut floors: Vec<SlipFloor>) -> anyhow::Result<Spin> {
    let mut stalls = Histogram::<u64>::new_with_bounds(STALL_FLOOR_NS, 3_600_000_000_000, 3)
        .context("creating the stall histogram")?;
    let mut over = [(0u64, 0u64); 3];
    let mut longest = [(0u64, 0u64); LONGEST_KEPT];
    let mut reads = 0u64;
    let cpu_start = thread_cpu_ns();
    let start = now_ns();
    let end = start + duration_ns;
    let mut previous = start;
    loop {
        let now = now_ns();
        reads += 1;
        let gap = now - previous;
        if gap >= STALL_FLOOR_NS {
            stalls.saturating_record(gap);
            for (&threshold, (count, total)) in THRESHOLDS_NS.iter().zip(over.iter_mut()) {
                if gap >= threshold {
                    *count += 1;
                    *total += gap;
                }
            }
            for floor in floors.iter_mut() {
                floor.add_stall(gap);
            }
            keep_longest(&mut longest, previous - start, gap);
        }
        previous = now;
        if now >= end {
            break;
        }
    }
    Ok(Spin {
        wall_ns: previous - start,
        cpu_ns: thread_cpu_ns() - cpu_start,
        reads,
        stalls,
        over,
        longest,
        floors,
    })
}

/// Inserts `(at, gap)` into `longest` (longest first) if it is longer than the shortest kept.
fn keep_longest(longest: &mut [(u64, u64); LONGEST_KEPT], at: u64, gap: u64) {
    if gap <= longest[LONGEST_KEPT - 1].1 {
        return;
    }
    let slot = longest
        .iter()
        .position(|&(_, g)| gap > g)
        .unwrap_or(LONGEST_KEPT - 1);
    longest.copy_within(slot..LONGEST_KEPT - 1, slot + 1);
    longest[slot] = (at, gap);
}

/// Time (ms) `/proc/stat` accounts to `cpu` as steal and as interrupt + softirq, or `None`
/// if the line is missing or malformed. `ticks_per_s` is `CLK_TCK`.
pub(crate) fn cpu_times_ms(stat: &str, cpu: usize, ticks_per_s: f64) -> Option<(f64, f64)> {
    let name = format!("cpu{cpu}");
    let line = stat
        .lines()
        .find(|l| l.split_whitespace().next() == Some(&name))?;
    // cpuN user nice system idle iowait irq softirq steal …
    let fields: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .map(|f| f.parse::<f64>().ok())
        .collect::<Option<_>>()?;
    let ms = |ticks: f64| ticks * 1000.0 / ticks_per_s;
    Some((ms(*fields.get(7)?), ms(fields.get(5)? + fields.get(6)?)))
}

fn read_cpu_times_ms(cpu: usize) -> Option<(f64, f64)> {
    // SAFETY: sysconf takes an integer name and touches no memory of ours.
    let ticks = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    cpu_times_ms(&stat, cpu, if ticks > 0 { ticks as f64 } else { 100.0 })
}

fn check(args: &StallArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= MAX_SECONDS,
        "--seconds {}: must be more than 0 and at most {MAX_SECONDS}",
        args.seconds
    );
    anyhow::ensure!(!args.rate.is_empty(), "--rate: give at least one rate");
    for &rate in &args.rate {
        anyhow::ensure!(
            (1..=MAX_RATE_HZ).contains(&rate),
            "--rate {rate}: must be 1 to {MAX_RATE_HZ} Hz"
        );
    }
    anyhow::ensure!(
        (0..=99).contains(&args.rt_priority),
        "--rt-priority {}: must be 0 (ordinary scheduler) or 1-99 (SCHED_FIFO)",
        args.rt_priority
    );
    Ok(())
}

pub(crate) fn run(args: StallArgs) -> anyhow::Result<()> {
    check(&args)?;
    let StallArgs {
        cpu,
        seconds,
        rate,
        rt_priority,
        format,
    } = args;
    // The spin runs on a thread of its own, so the pinning and the scheduling class apply
    // to it alone.
    let spun = std::thread::spawn(move || -> anyhow::Result<(Spin, Option<(f64, f64)>)> {
        pin_current(cpu)
            .map_err(anyhow::Error::msg)
            .context("--cpu")?;
        if rt_priority > 0 {
            enter_realtime(rt_priority, false).context("--rt-priority")?;
        }
        let floors = rate.iter().map(|&r| SlipFloor::new(r)).collect();
        let before = read_cpu_times_ms(cpu);
        eprintln!("edm bench stalls: spinning on CPU {cpu} for {seconds} s");
        let spin = spin((seconds * 1e9) as u64, floors)?;
        let accounted = before
            .zip(read_cpu_times_ms(cpu))
            .map(|((s0, i0), (s1, i1))| (s1 - s0, i1 - i0));
        Ok((spin, accounted))
    })
    .join()
    .map_err(|_| anyhow::anyhow!("the spinning thread panicked"))??;
    let (spin, accounted) = spun;
    print_report(&spin, accounted, cpu, rt_priority, format);
    Ok(())
}

fn print_report(
    spin: &Spin,
    accounted: Option<(f64, f64)>,
    cpu: usize,
    rt_priority: i32,
    format: Format,
) {
    let seconds = spin.wall_ns as f64 * 1e-9;
    let us = |ns: u64| ns as f64 / 1e3;
    let periods = |f: &SlipFloor| (seconds * f.rate_hz as f64).floor().max(1.0);
    let clocksource =
        std::fs::read_to_string("/sys/devices/system/clocksource/clocksource0/current_clocksource")
            .map(|s| s.trim().to_string())
            .ok();
    let h = &spin.stalls;
    let q = |quantile: f64| {
        if h.is_empty() {
            0.0
        } else {
            us(h.value_at_quantile(quantile))
        }
    };
    match format {
        Format::Json => {
            let over: Vec<_> = THRESHOLDS_NS
                .iter()
                .zip(&spin.over)
                .map(|(&t, &(count, total))| {
                    json!({"at_least_us": us(t), "count": count, "total_ms": total as f64 / 1e6})
                })
                .collect();
            let longest: Vec<_> = spin
                .longest
                .iter()
                .filter(|&&(_, g)| g > 0)
                .map(|&(at, g)| json!({"at_s": at as f64 * 1e-9, "us": us(g)}))
                .collect();
            let rates: Vec<_> = spin
                .floors
                .iter()
                .map(|f| {
                    json!({"hz": f.rate_hz, "periods": periods(f), "min_slips": f.slips,
                           "min_slip_percent": 100.0 * f.slips as f64 / periods(f)})
                })
                .collect();
            println!(
                "{}",
                json!({
                    "cpu": cpu, "seconds": seconds, "rt_priority": rt_priority,
                    "clocksource": clocksource, "reads": spin.reads,
                    "read_ns_mean": spin.wall_ns as f64 / spin.reads.max(1) as f64,
                    "cpu_time_fraction": spin.cpu_ns as f64 / spin.wall_ns.max(1) as f64,
                    "stalls_us": {"count": h.len(), "p50": q(0.5), "p90": q(0.9),
                                  "p99": q(0.99), "p999": q(0.999), "max": us(h.max())},
                    "over": over, "longest": longest,
                    "steal_ms": accounted.map(|a| a.0), "irq_ms": accounted.map(|a| a.1),
                    "rates": rates,
                })
            );
        }
        Format::Text => {
            let scheduler = if rt_priority > 0 {
                format!("SCHED_FIFO {rt_priority}")
            } else {
                "the ordinary scheduler".to_string()
            };
            println!(
                "stalls on CPU {cpu}: {seconds:.1} s spinning at {scheduler}, a clock read every \
                 {:.0} ns ({}), the thread's CPU time {:.2} % of the wall time",
                spin.wall_ns as f64 / spin.reads.max(1) as f64,
                clocksource.as_deref().unwrap_or("clock source unknown"),
                100.0 * spin.cpu_ns as f64 / spin.wall_ns.max(1) as f64
            );
            println!(
                "  stalls >= 1 us: {} (p50 {:.1} us, p99 {:.1} us, p99.9 {:.1} us, max {:.1} us)",
                h.len(),
                q(0.5),
                q(0.99),
                q(0.999),
                us(h.max())
            );
            for (&t, &(count, total)) in THRESHOLDS_NS.iter().zip(&spin.over) {
                println!(
                    "  stalls >= {:>4} us: {count:>7}, {:.3} ms in all",
                    us(t),
                    total as f64 / 1e6
                );
            }
            let longest: Vec<String> = spin
                .longest
                .iter()
                .filter(|&&(_, g)| g > 0)
                .map(|&(at, g)| format!("{:.2} ms at {:.1} s", g as f64 / 1e6, at as f64 * 1e-9))
                .collect();
            if !longest.is_empty() {
                println!("  longest: {}", longest.join(", "));
            }
            match accounted {
                Some((steal, irq)) => println!(
                    "  /proc/stat on CPU {cpu} meanwhile: steal {steal:.0} ms, irq + softirq \
                     {irq:.0} ms (tick-sampled)"
                ),
                None => println!("  /proc/stat: no steal or irq time for CPU {cpu}"),
            }
            for f in &spin.floors {
                println!(
                    "  a {} Hz loop keeping this CPU busy would have slipped at least {} \
                     times ({:.4} % of {:.0} periods), however short its computation",
                    f.rate_hz,
                    f.slips,
                    100.0 * f.slips as f64 / periods(f),
                    periods(f)
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stall_holds_back_all_but_one_of_the_grid_points_it_spans() {
        let mut f = SlipFloor::new(1000);
        f.add_stall(999_999); // under a period: the loop may still be on time
        assert_eq!(f.slips, 0);
        f.add_stall(1_999_999); // one point spanned at least, which the read consumes
        assert_eq!(f.slips, 0);
        f.add_stall(2_000_000);
        assert_eq!(f.slips, 1);
        f.add_stall(3_500_000);
        assert_eq!(f.slips, 3);
        let mut fast = SlipFloor::new(10_000);
        fast.add_stall(3_500_000);
        assert_eq!(fast.slips, 34);
    }

    #[test]
    fn the_longest_stalls_stay_sorted_and_keep_their_start() {
        let mut longest = [(0, 0); LONGEST_KEPT];
        for (at, gap) in [(1, 5), (2, 9), (3, 7), (4, 1), (5, 9), (6, 12)] {
            keep_longest(&mut longest, at, gap);
        }
        assert_eq!(
            &longest[..6],
            &[(6, 12), (2, 9), (5, 9), (3, 7), (1, 5), (4, 1)]
        );
        for k in 0..20 {
            keep_longest(&mut longest, 100 + k, 2 + k % 3);
        }
        let gaps: Vec<u64> = longest.iter().map(|&(_, g)| g).collect();
        assert_eq!(gaps, [12, 9, 9, 7, 5, 4, 4, 4]);
    }

    #[test]
    fn proc_stat_gives_steal_and_interrupt_time_of_the_cpu_named() {
        let stat = "cpu  10 0 5 100 1 2 3 40 0 0\n\
                    cpu0 5 0 2 50 0 1 1 10 0 0\n\
                    cpu1 5 0 3 50 1 1 2 30 0 0\n\
                    intr 123\n";
        assert_eq!(cpu_times_ms(stat, 1, 100.0), Some((300.0, 30.0)));
        assert_eq!(cpu_times_ms(stat, 0, 100.0), Some((100.0, 20.0)));
        assert_eq!(cpu_times_ms(stat, 2, 100.0), None);
        assert_eq!(cpu_times_ms("cpu0 1 2 x\n", 0, 100.0), None);
        assert_eq!(cpu_times_ms("cpu0 1 2 3\n", 0, 100.0), None);
    }

    #[test]
    fn a_short_spin_sees_no_stall_shorter_than_the_floor_and_counts_its_reads() {
        let spin = spin(2_000_000, vec![SlipFloor::new(1000)]).unwrap();
        assert!(spin.reads > 100, "{} reads in 2 ms", spin.reads);
        assert!(spin.wall_ns >= 2_000_000);
        assert!(spin.stalls.is_empty() || spin.stalls.min() >= STALL_FLOOR_NS);
        assert!(spin.over[2].0 <= spin.over[1].0 && spin.over[1].0 <= spin.over[0].0);
    }
}
