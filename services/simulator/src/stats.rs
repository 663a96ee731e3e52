//! Run statistics (`--stats-json`): distributions of the step's execution time, the
//! real-time lag and the lockstep waits. Recording never allocates (histograms are sized at
//! creation).

use edm_service::Percentiles;
use hdrhistogram::Histogram;
use serde::Serialize;

use crate::core::Counters;

/// What the loop records while it runs.
#[derive(Debug)]
pub struct RunStats {
    /// `Simulator::step` alone (ns).
    pub step_ns: Histogram<u64>,
    /// Real time: a whole tick (inputs, the steps it owes, outputs) (ns).
    pub tick_ns: Histogram<u64>,
    /// Real time: wall clock minus simulated time at each publish (ns, ≥ 0).
    pub lag_ns: Histogram<u64>,
    /// Lockstep: joint command received → its wheel command there (ns).
    pub wheel_wait_ns: Histogram<u64>,
    /// Lockstep: joint command's stamp → state published (ns).
    pub command_to_state_ns: Histogram<u64>,
    /// Real time: timer periods that ended without being served (summed slips).
    pub slipped_periods: u64,
    /// Real time: ticks that found more than one period expired.
    pub overruns: u64,
    /// Real time: steps owed beyond the catch-up limit of a tick, left for later ticks.
    pub deferred_steps: u64,
}

fn histogram() -> Result<Histogram<u64>, hdrhistogram::CreationError> {
    // 1 ns .. 100 s at 3 significant digits.
    Histogram::new_with_bounds(1, 100_000_000_000, 3)
}

impl RunStats {
    pub fn new() -> Result<RunStats, hdrhistogram::CreationError> {
        Ok(RunStats {
            step_ns: histogram()?,
            tick_ns: histogram()?,
            lag_ns: histogram()?,
            wheel_wait_ns: histogram()?,
            command_to_state_ns: histogram()?,
            slipped_periods: 0,
            overruns: 0,
            deferred_steps: 0,
        })
    }

    /// Records `value` (ns) into `h`, saturating at the histogram's range.
    pub fn record(h: &mut Histogram<u64>, value: u64) {
        h.saturating_record(value.max(1));
    }
}

/// The summary written at exit and logged.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// `realtime` or `lockstep`.
    pub mode: &'static str,
    /// The simulator step (s).
    pub step_s: f64,
    /// Real time: simulated seconds per wall-clock second asked for.
    pub speed: f64,
    /// Wall-clock time from the first step to the end (s).
    pub wall_s: f64,
    /// Simulated time at the end (s).
    pub sim_time_s: f64,
    /// Simulated / wall-clock time over the stepping part of the run.
    pub real_time_factor: f64,
    pub counters: Counters,
    pub step_ns: Percentiles,
    pub tick_ns: Percentiles,
    pub lag_ns: Percentiles,
    pub wheel_wait_ns: Percentiles,
    pub command_to_state_ns: Percentiles,
    pub slipped_periods: u64,
    pub overruns: u64,
    pub deferred_steps: u64,
    /// Events lost because the queue was full.
    pub dropped_events: u64,
    /// The final state's largest attitude error from the reference (rad), and the relative
    /// momentum drift the simulator measured (`Metrics::momentum_drift`).
    pub max_attitude_error_rad: f64,
    pub momentum_drift: f64,
}

impl RunStats {
    #[allow(clippy::too_many_arguments)]
    pub fn summary(
        &self,
        mode: &'static str,
        step_s: f64,
        speed: f64,
        wall_s: f64,
        sim_time_s: f64,
        counters: Counters,
        dropped_events: u64,
        metrics: &edm_simulation::Metrics,
    ) -> RunSummary {
        RunSummary {
            mode,
            step_s,
            speed,
            wall_s,
            sim_time_s,
            real_time_factor: if wall_s > 0.0 {
                sim_time_s / wall_s
            } else {
                0.0
            },
            counters,
            step_ns: Percentiles::of(&self.step_ns),
            tick_ns: Percentiles::of(&self.tick_ns),
            lag_ns: Percentiles::of(&self.lag_ns),
            wheel_wait_ns: Percentiles::of(&self.wheel_wait_ns),
            command_to_state_ns: Percentiles::of(&self.command_to_state_ns),
            slipped_periods: self.slipped_periods,
            overruns: self.overruns,
            deferred_steps: self.deferred_steps,
            dropped_events,
            max_attitude_error_rad: metrics.max_attitude_error_rad,
            momentum_drift: metrics.momentum_drift(),
        }
    }
}
