//! Run statistics for benchmarks: execution-time distribution, slips, resident memory.
//! Recording is allocation-free (the histogram is sized at creation).

use edm_service::Percentiles;
use hdrhistogram::Histogram;
use serde::Serialize;

/// Distribution of the loop's execution time and what else a benchmark reports.
#[derive(Debug)]
pub struct RunStats {
    exec_ns: Histogram<u64>,
    wake_late_ns: Histogram<u64>,
    spin_ns: Histogram<u64>,
    sleep_late_ns: Histogram<u64>,
    pub cycles: u64,
    pub slips: u64,
    /// Hybrid wait: wake-ups that slept before spinning.
    pub sleeps: u64,
    /// Hybrid wait: the margin (ns) of the first and the last wait, and its range.
    pub margin_ns: MarginRange,
    /// Hybrid wait: the waits that found periods missed and the slips they counted, by
    /// cause.
    slips_by_cause: SlipsByCause,
}

/// Waits that found periods missed, and the slips they counted.
#[derive(Debug, Clone, Copy, Serialize, Default, PartialEq, Eq)]
pub struct SlipTally {
    pub waits: u64,
    pub slips: u64,
}

/// The hybrid wait's slips by where the loop lost the time (`edm_os::SlipCause`); the
/// three `slips` add up to the run's `cycle_slips`.
#[derive(Debug, Clone, Copy, Serialize, Default, PartialEq, Eq)]
pub struct SlipsByCause {
    /// The loop came back to wait a period or more after its deadline (its cycle ran long,
    /// or its thread was stalled while it ran).
    pub overran: SlipTally,
    /// The sleep woke a period or more after its deadline.
    pub woke_late: SlipTally,
    /// The thread was stalled for a period or more while it spun.
    pub stalled_in_spin: SlipTally,
}

impl SlipsByCause {
    fn tally_mut(&mut self, cause: edm_os::SlipCause) -> &mut SlipTally {
        match cause {
            edm_os::SlipCause::Overran => &mut self.overran,
            edm_os::SlipCause::WokeLate => &mut self.woke_late,
            edm_os::SlipCause::StalledInSpin => &mut self.stalled_in_spin,
        }
    }
}

/// The hybrid wait's margin over a run (ns).
#[derive(Debug, Clone, Copy, Serialize, Default, PartialEq, Eq)]
pub struct MarginRange {
    pub first: u64,
    pub min: u64,
    pub max: u64,
    pub last: u64,
}

impl MarginRange {
    fn record(&mut self, ns: u64, first: bool) {
        if first {
            *self = MarginRange {
                first: ns,
                min: ns,
                max: ns,
                last: ns,
            };
        }
        self.min = self.min.min(ns);
        self.max = self.max.max(ns);
        self.last = ns;
    }
}

/// What the loop thread cost: its CPU time over the wall time of the loop (1.0 = a whole
/// core; spinning counts, sleeping does not).
#[derive(Debug, Clone, Copy, Serialize, Default, PartialEq)]
pub struct CpuUse {
    pub cpu_ns: u64,
    pub wall_ns: u64,
    pub fraction: f64,
}

impl CpuUse {
    pub fn new(cpu_ns: u64, wall_ns: u64) -> CpuUse {
        CpuUse {
            cpu_ns,
            wall_ns,
            fraction: if wall_ns == 0 {
                0.0
            } else {
                cpu_ns as f64 / wall_ns as f64
            },
        }
    }
}

/// `wait = "hybrid"`: how the waits split into sleeping and spinning.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct HybridSummary {
    /// Waits that slept before spinning (the others found less than the margin left).
    pub sleeps: u64,
    /// How late each sleep woke after its target (deadline − margin).
    pub sleep_late_ns: Percentiles,
    /// The spin after each wait's sleep, until the deadline.
    pub spin_ns: Percentiles,
    pub margin_ns: MarginRange,
    /// The cap on the margin (`hybrid_max_spin_fraction` × period).
    pub max_margin_ns: u64,
    pub slips_by_cause: SlipsByCause,
}

/// The summary written at exit (`--stats-json`).
#[derive(Debug, Clone, Serialize)]
pub struct StatsSummary {
    pub cycles: u64,
    pub cycle_slips: u64,
    pub period_ns: u64,
    pub duration_s: f64,
    pub exec_ns: Percentiles,
    /// Timer mode: how late the loop woke after each period's nominal end (one entry per
    /// cycle: its `count` equals `cycles`).
    pub wake_late_ns: Percentiles,
    /// The loop thread's CPU use over the loop (every mode).
    pub loop_cpu: CpuUse,
    /// `wait = "hybrid"` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hybrid: Option<HybridSummary>,
    pub commands_accepted: u64,
    pub commands_rejected: u64,
    pub rss_kib: RssSummary,
}

/// Resident set size samples (KiB) taken once a second by the housekeeping thread.
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct RssSummary {
    pub first: u64,
    pub min: u64,
    pub max: u64,
    pub last: u64,
    pub samples: u64,
}

impl RssSummary {
    pub fn record(&mut self, kib: u64) {
        if self.samples == 0 {
            self.first = kib;
            self.min = kib;
        }
        self.min = self.min.min(kib);
        self.max = self.max.max(kib);
        self.last = kib;
        self.samples += 1;
    }
}

impl RunStats {
    pub fn new() -> Result<RunStats, hdrhistogram::CreationError> {
        // 1 ns .. 10 s at 3 significant digits: fixed memory, no allocation when recording.
        Ok(RunStats {
            exec_ns: Histogram::new_with_bounds(1, 10_000_000_000, 3)?,
            wake_late_ns: Histogram::new_with_bounds(1, 10_000_000_000, 3)?,
            spin_ns: Histogram::new_with_bounds(1, 10_000_000_000, 3)?,
            sleep_late_ns: Histogram::new_with_bounds(1, 10_000_000_000, 3)?,
            cycles: 0,
            slips: 0,
            sleeps: 0,
            margin_ns: MarginRange::default(),
            slips_by_cause: SlipsByCause::default(),
        })
    }

    pub fn record_exec(&mut self, ns: u64) {
        self.exec_ns.saturating_record(ns.max(1));
    }

    pub fn record_wake_late(&mut self, ns: u64) {
        self.wake_late_ns.saturating_record(ns.max(1));
    }

    /// One hybrid wait (no allocation).
    pub fn record_hybrid(&mut self, w: &edm_os::HybridWake) {
        let first = self.spin_ns.is_empty();
        self.spin_ns.saturating_record(w.spun_ns.max(1));
        if w.slept {
            self.sleeps += 1;
            self.sleep_late_ns.saturating_record(w.sleep_late_ns.max(1));
        }
        self.margin_ns.record(w.margin_ns, first);
        if let Some(cause) = w.cause {
            let tally = self.slips_by_cause.tally_mut(cause);
            tally.waits += 1;
            tally.slips += w.slips();
        }
    }

    /// The summary; `hybrid_cap_ns` is `Some(max margin)` when the hybrid wait ran.
    pub fn summary(&self, run: RunFacts) -> StatsSummary {
        let RunFacts {
            period_ns,
            duration_s,
            accepted,
            rejected,
            rss,
            loop_cpu,
            hybrid_cap_ns,
        } = run;
        StatsSummary {
            cycles: self.cycles,
            cycle_slips: self.slips,
            period_ns,
            duration_s,
            exec_ns: Percentiles::of(&self.exec_ns),
            wake_late_ns: Percentiles::of(&self.wake_late_ns),
            commands_accepted: accepted,
            commands_rejected: rejected,
            rss_kib: rss,
            loop_cpu,
            hybrid: hybrid_cap_ns.map(|cap| HybridSummary {
                sleeps: self.sleeps,
                sleep_late_ns: Percentiles::of(&self.sleep_late_ns),
                spin_ns: Percentiles::of(&self.spin_ns),
                margin_ns: self.margin_ns,
                max_margin_ns: cap,
                slips_by_cause: self.slips_by_cause,
            }),
        }
    }
}

/// What the summary needs beside the histograms.
#[derive(Debug, Clone, Copy)]
pub struct RunFacts {
    pub period_ns: u64,
    pub duration_s: f64,
    pub accepted: u64,
    pub rejected: u64,
    pub rss: RssSummary,
    pub loop_cpu: CpuUse,
    pub hybrid_cap_ns: Option<u64>,
}

/// This process's resident set size (KiB), from `/proc/self/statm`.
pub fn resident_kib() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    Some(pages * u64::try_from(page).ok()? / 1024)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_os::{HybridWake, SlipCause};

    fn wake(count: u64, cause: Option<SlipCause>) -> HybridWake {
        HybridWake {
            count,
            late_ns: 10,
            slept: true,
            sleep_late_ns: 20,
            spun_ns: 30,
            margin_ns: 40,
            cause,
        }
    }

    #[test]
    fn slips_are_tallied_under_the_cause_each_wait_gives() {
        let mut s = RunStats::new().unwrap();
        for w in [
            wake(1, None),
            wake(3, Some(SlipCause::WokeLate)),
            wake(2, Some(SlipCause::Overran)),
            wake(5, Some(SlipCause::WokeLate)),
            wake(2, Some(SlipCause::StalledInSpin)),
        ] {
            s.record_hybrid(&w);
        }
        let facts = RunFacts {
            period_ns: 1_000_000,
            duration_s: 1.0,
            accepted: 0,
            rejected: 0,
            rss: RssSummary::default(),
            loop_cpu: CpuUse::default(),
            hybrid_cap_ns: Some(500_000),
        };
        let by = s.summary(facts).hybrid.unwrap().slips_by_cause;
        assert_eq!(by.overran, SlipTally { waits: 1, slips: 1 });
        assert_eq!(by.woke_late, SlipTally { waits: 2, slips: 6 });
        assert_eq!(by.stalled_in_spin, SlipTally { waits: 1, slips: 1 });
        // Without the hybrid wait there is no hybrid summary at all.
        let facts = RunFacts {
            hybrid_cap_ns: None,
            ..facts
        };
        assert!(s.summary(facts).hybrid.is_none());
    }
}
