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
    pub cycles: u64,
    pub slips: u64,
}

/// The summary written at exit (`--stats-json`).
#[derive(Debug, Clone, Serialize)]
pub struct StatsSummary {
    pub cycles: u64,
    pub cycle_slips: u64,
    pub period_ns: u64,
    pub duration_s: f64,
    pub exec_ns: Percentiles,
    /// Timer mode: how late the loop woke after each period's nominal end.
    pub wake_late_ns: Percentiles,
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
            cycles: 0,
            slips: 0,
        })
    }

    pub fn record_exec(&mut self, ns: u64) {
        self.exec_ns.saturating_record(ns.max(1));
    }

    pub fn record_wake_late(&mut self, ns: u64) {
        self.wake_late_ns.saturating_record(ns.max(1));
    }

    pub fn summary(
        &self,
        period_ns: u64,
        duration_s: f64,
        accepted: u64,
        rejected: u64,
        rss: RssSummary,
    ) -> StatsSummary {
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
        }
    }
}

/// This process's resident set size (KiB), from `/proc/self/statm`.
pub fn resident_kib() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    Some(pages * u64::try_from(page).ok()? / 1024)
}
