//! The hybrid period wait: sleep on a one-shot timerfd until `margin` before the next
//! deadline, then spin on `CLOCK_MONOTONIC` for the rest.
//!
//! A blocked thread wakes late (on the VMs this project runs on: 25–45 µs median, tails past
//! 100 µs), so a loop that sleeps until its deadline is late every period and slips whenever
//! the lateness exceeds a period. Sleeping until `deadline − margin` absorbs every wake-up
//! later by less than `margin` in a short spin; the margin follows the measured lateness of
//! the sleeps ([`MarginEstimator`]: a high quantile of the recent wake-ups, capped at a
//! fraction of the period so the loop never spins for more than it sleeps unless told to).
//! The spin costs CPU: [`HybridWake::spun_ns`] says how much, every period.
//!
//! Nothing here allocates: the estimator's histogram is a fixed array, the timerfd is armed
//! with `timerfd_settime`, the wait is one `poll`.

use crate::clock::now_ns;
use crate::timer::TimerError;
use crate::{PeriodicTimer, raw_fd};

/// Width of one bucket of the lateness histogram (ns).
pub const BUCKET_NS: u64 = 1_000;
/// Buckets of the lateness histogram; the last one holds everything later.
pub const BUCKETS: usize = 512;

/// How the hybrid wait chooses its margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridSettings {
    /// The quantile of the measured sleep lateness the margin covers (default 0.999: a slip
    /// is a rare event, so the margin covers the tail; on this project's VM a 1 kHz loop
    /// slipped 0.13–0.50 % at 0.99 — the idle vCPU's occasional 0.3–0.9 ms wake-ups — and
    /// 0.011–0.030 % at 0.999, at 11–25 % of a core either way; at 10 kHz the two are
    /// alike; BENCHMARKS.md §3a).
    pub quantile: f64,
    /// The margin never exceeds this fraction of the period (0 < f ≤ 1): the most of each
    /// period the loop may spin.
    pub max_spin_fraction: f64,
    /// Added to the quantile (ns): the spin itself and the reading of the clock.
    pub guard_ns: u64,
    /// Wake-ups per re-estimate of the margin.
    pub window: u32,
}

impl Default for HybridSettings {
    fn default() -> Self {
        HybridSettings {
            quantile: 0.999,
            max_spin_fraction: 0.5,
            guard_ns: 2_000,
            window: 1_000,
        }
    }
}

/// Why the hybrid wait cannot be set up.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HybridError {
    #[error("hybrid wait: quantile {0} must be in (0, 1)")]
    Quantile(f64),
    #[error("hybrid wait: max spin fraction {0} must be in (0, 1]")]
    SpinFraction(f64),
    #[error("hybrid wait: the estimation window must hold at least one wake-up")]
    Window,
    #[error("hybrid wait: the sleep timer")]
    Timer(#[from] TimerError),
}

impl HybridSettings {
    /// Checks the settings (see the field documentation for the ranges).
    pub fn validate(&self) -> Result<(), HybridError> {
        if !(self.quantile > 0.0 && self.quantile < 1.0) {
            return Err(HybridError::Quantile(self.quantile));
        }
        if !(self.max_spin_fraction > 0.0 && self.max_spin_fraction <= 1.0) {
            return Err(HybridError::SpinFraction(self.max_spin_fraction));
        }
        if self.window == 0 {
            return Err(HybridError::Window);
        }
        Ok(())
    }
}

/// The margin from the measured lateness of the sleeps: a histogram of 1 µs buckets
/// (0 … 511 µs, the last bucket open-ended), re-read every `window` wake-ups at the
/// configured quantile, then halved so that old wake-ups fade (exponential forgetting with
/// a half-life of one window). Fixed size, no allocation.
#[derive(Debug, Clone)]
pub struct MarginEstimator {
    buckets: [u32; BUCKETS],
    total: u64,
    since: u32,
    settings: HybridSettings,
    max_margin_ns: u64,
    margin_ns: u64,
}

impl MarginEstimator {
    /// Starts at the largest margin allowed for `period_ns` (the safe side) until the first
    /// window of wake-ups has been measured.
    pub fn new(period_ns: u64, settings: HybridSettings) -> Result<Self, HybridError> {
        settings.validate()?;
        let max_margin_ns = (period_ns as f64 * settings.max_spin_fraction) as u64;
        Ok(MarginEstimator {
            buckets: [0; BUCKETS],
            total: 0,
            since: 0,
            settings,
            max_margin_ns,
            margin_ns: max_margin_ns,
        })
    }

    /// The current margin (ns): sleep until `deadline − margin`, spin the rest.
    pub fn margin_ns(&self) -> u64 {
        self.margin_ns
    }

    /// The largest margin the settings allow (ns).
    pub fn max_margin_ns(&self) -> u64 {
        self.max_margin_ns
    }

    /// Records how late (ns) one sleep woke after its target; re-estimates every window.
    pub fn record(&mut self, late_ns: u64) {
        let b = ((late_ns / BUCKET_NS) as usize).min(BUCKETS - 1);
        self.buckets[b] = self.buckets[b].saturating_add(1);
        self.total += 1;
        self.since += 1;
        if self.since >= self.settings.window {
            self.since = 0;
            self.margin_ns = self.estimate();
            self.total = 0;
            for c in &mut self.buckets {
                *c /= 2;
                self.total += u64::from(*c);
            }
        }
    }

    /// The upper edge of the bucket holding the quantile, plus the guard, capped.
    fn estimate(&self) -> u64 {
        let need = (self.settings.quantile * self.total as f64).ceil() as u64;
        let mut seen = 0u64;
        let mut edge = BUCKETS as u64 * BUCKET_NS;
        for (i, c) in self.buckets.iter().enumerate() {
            seen += u64::from(*c);
            if seen >= need.max(1) {
                edge = (i as u64 + 1) * BUCKET_NS;
                break;
            }
        }
        (edge + self.settings.guard_ns).min(self.max_margin_ns)
    }
}

/// Where a wait that found periods missed lost the time: which part of the loop was still
/// running when the period after the one it should have served ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipCause {
    /// The loop came back to wait only after that: its last cycle (computation,
    /// publishing, housekeeping) ran past the deadline — or its thread was stalled while it
    /// ran (on a VM, the vCPU taken away in mid-cycle).
    Overran,
    /// The sleep woke only after that: the timer's wake-up was late by more than a period
    /// (the guest's scheduler, or the host running the halted vCPU late).
    WokeLate,
    /// The spin was still spinning then: the thread was stalled while it spun (at
    /// SCHED_FIFO nothing in the guest preempts it for that long, so on a VM: the host).
    StalledInSpin,
}

impl SlipCause {
    /// The cause of a slip that became certain at `slip_point_ns` (the end of the period
    /// after the deadline being waited for), from when the wait was entered and, if it
    /// slept, when the sleep woke (all `CLOCK_MONOTONIC` ns).
    pub fn of(entered_ns: u64, woke_ns: Option<u64>, slip_point_ns: u64) -> SlipCause {
        if entered_ns >= slip_point_ns {
            SlipCause::Overran
        } else if woke_ns.is_some_and(|w| w >= slip_point_ns) {
            SlipCause::WokeLate
        } else {
            SlipCause::StalledInSpin
        }
    }
}

/// What one hybrid wait did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HybridWake {
    /// Grid periods that ended since the previous wait (≥ 1), as [`crate::Expirations`]:
    /// `count − 1` of them were missed.
    pub count: u64,
    /// How late (ns) the wait returned after the newest of those deadlines.
    pub late_ns: u64,
    /// Whether the wait slept at all (false when less than the margin was left).
    pub slept: bool,
    /// How late (ns) the sleep woke after its target `deadline − margin` (0 if it did not
    /// sleep).
    pub sleep_late_ns: u64,
    /// Time (ns) spent spinning after the sleep, until the deadline.
    pub spun_ns: u64,
    /// The margin (ns) this wait used.
    pub margin_ns: u64,
    /// With slips (`count > 1`): where the loop lost the time; `None` otherwise.
    pub cause: Option<SlipCause>,
}

impl HybridWake {
    /// Periods that ended without being served: `count − 1`.
    pub fn slips(&self) -> u64 {
        self.count.saturating_sub(1)
    }
}

/// A periodic wait on the absolute grid `first_expiry_ns + k · period_ns` that sleeps on a
/// one-shot timerfd until shortly before each deadline and spins the rest.
#[derive(Debug)]
pub struct HybridTimer {
    /// Re-armed one-shot (an absolute expiry per period) for the sleep part.
    sleep: PeriodicTimer,
    sleep_fd: i32,
    first_expiry_ns: u64,
    period_ns: u64,
    /// Grid points accounted for so far (served or counted as missed).
    accounted: u64,
    estimator: MarginEstimator,
}

impl HybridTimer {
    /// The first deadline one period from now.
    pub fn new(period_ns: u64, settings: HybridSettings) -> Result<Self, HybridError> {
        Self::starting_at(now_ns().saturating_add(period_ns), period_ns, settings)
    }

    /// Deadlines at `first_expiry_ns + k · period_ns` (absolute `CLOCK_MONOTONIC` ns).
    pub fn starting_at(
        first_expiry_ns: u64,
        period_ns: u64,
        settings: HybridSettings,
    ) -> Result<Self, HybridError> {
        if period_ns == 0 {
            return Err(TimerError::ZeroPeriod.into());
        }
        let estimator = MarginEstimator::new(period_ns, settings)?;
        // Disarmed until the first wait arms it (a far-future first expiry, re-armed anyway).
        let sleep = PeriodicTimer::one_shot_disarmed()?;
        let sleep_fd = raw_fd(&sleep);
        Ok(HybridTimer {
            sleep,
            sleep_fd,
            first_expiry_ns,
            period_ns,
            accounted: 0,
            estimator,
        })
    }

    /// The period (ns).
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The first deadline (absolute ns); deadline `k` (1-based) is at
    /// `first_expiry_ns + (k − 1) · period_ns`.
    pub fn first_expiry_ns(&self) -> u64 {
        self.first_expiry_ns
    }

    /// The current margin (ns).
    pub fn margin_ns(&self) -> u64 {
        self.estimator.margin_ns()
    }

    /// The largest margin allowed (ns).
    pub fn max_margin_ns(&self) -> u64 {
        self.estimator.max_margin_ns()
    }

    /// Waits for the next deadline not yet accounted for: sleeps until `deadline − margin`
    /// (if that is still ahead), spins until the deadline, then counts every deadline that
    /// has passed. A signal during the sleep returns [`TimerError::Interrupted`] with
    /// nothing counted (check the shutdown flag, then wait again).
    pub fn wait(&mut self) -> Result<HybridWake, TimerError> {
        let deadline = self.first_expiry_ns + self.accounted * self.period_ns;
        let margin = self.estimator.margin_ns();
        let target = deadline.saturating_sub(margin);
        let mut slept = false;
        let mut sleep_late_ns = 0;
        let entered = now_ns();
        let mut woke_at = None;
        if entered < target {
            self.sleep.arm_once_at(target)?;
            self.sleep_until_fired()?;
            let woke = now_ns();
            slept = true;
            woke_at = Some(woke);
            sleep_late_ns = woke.saturating_sub(target);
            self.estimator.record(sleep_late_ns);
        }
        let spin_start = now_ns();
        let mut now = spin_start;
        while now < deadline {
            core::hint::spin_loop();
            now = now_ns();
        }
        let spun_ns = now - spin_start;
        // Every grid point in (previous accounted, now] is this wake-up's.
        let passed = (now - self.first_expiry_ns) / self.period_ns + 1;
        let count = passed - self.accounted;
        self.accounted = passed;
        let newest = self.first_expiry_ns + (passed - 1) * self.period_ns;
        // A slip is certain once the period after `deadline` has ended too.
        let cause = (count > 1).then(|| SlipCause::of(entered, woke_at, deadline + self.period_ns));
        Ok(HybridWake {
            count,
            late_ns: now - newest,
            slept,
            sleep_late_ns,
            spun_ns,
            margin_ns: margin,
            cause,
        })
    }

    fn sleep_until_fired(&self) -> Result<(), TimerError> {
        loop {
            if self.sleep.read()?.is_some() {
                return Ok(());
            }
            match crate::wait_readable(&[self.sleep_fd], None) {
                Ok(crate::Woke::Interrupted) => return Err(TimerError::Interrupted),
                Ok(_) => {}
                Err(e) => return Err(TimerError::Wait(e.0)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const US: u64 = 1_000;

    #[test]
    fn bad_settings_are_refused() {
        let bad = [
            HybridSettings {
                quantile: 1.0,
                ..Default::default()
            },
            HybridSettings {
                quantile: f64::NAN,
                ..Default::default()
            },
            HybridSettings {
                max_spin_fraction: 0.0,
                ..Default::default()
            },
            HybridSettings {
                max_spin_fraction: 1.5,
                ..Default::default()
            },
            HybridSettings {
                window: 0,
                ..Default::default()
            },
        ];
        for s in bad {
            assert!(MarginEstimator::new(100 * US, s).is_err(), "{s:?}");
        }
        assert_eq!(
            HybridTimer::new(0, HybridSettings::default()).unwrap_err(),
            HybridError::Timer(TimerError::ZeroPeriod)
        );
    }

    /// The margin is the bucket edge at the quantile of what was recorded (computed here by
    /// sorting), plus the guard, and never more than the cap.
    #[test]
    fn the_margin_follows_the_recorded_quantile() {
        let settings = HybridSettings {
            quantile: 0.9,
            max_spin_fraction: 0.5,
            guard_ns: 500,
            window: 100,
        };
        let mut e = MarginEstimator::new(1_000 * US, settings).unwrap();
        assert_eq!(e.margin_ns(), 500 * US, "starts at the cap");
        // 100 wake-ups late by 0..99 µs plus 0.3 µs: the 90th is 89.3 µs → bucket 89.
        let mut late: Vec<u64> = (0..100).map(|i| i * US + 300).collect();
        late.reverse();
        for &l in &late {
            e.record(l);
        }
        late.sort_unstable();
        let q = late[(0.9 * 100.0_f64).ceil() as usize - 1];
        assert_eq!(e.margin_ns(), (q / US + 1) * US + 500);
        // Much later wake-ups: the cap holds.
        for _ in 0..100 {
            e.record(900 * US);
        }
        assert_eq!(e.margin_ns(), 500 * US);
        // Then punctual wake-ups: the old ones fade by halving, the margin comes down.
        for _ in 0..1_000 {
            e.record(3 * US);
        }
        assert_eq!(e.margin_ns(), 4 * US + 500);
    }

    /// Over many waits, the counts add up to the grid points that passed and every wait
    /// returns at or after its deadline.
    #[test]
    fn every_deadline_is_counted_once_and_never_early() {
        let period = 200 * US;
        let mut t = HybridTimer::new(period, HybridSettings::default()).unwrap();
        let first = t.first_expiry_ns();
        let mut total = 0;
        for _ in 0..300 {
            let w = t.wait().unwrap();
            let now = now_ns();
            assert!(w.count >= 1);
            total += w.count;
            let newest = first + (total - 1) * period;
            assert!(now >= newest, "returned before its deadline");
            assert!(
                w.late_ns < period,
                "late_ns is measured from the newest deadline"
            );
            assert!(w.margin_ns <= t.max_margin_ns());
            if !w.slept {
                assert_eq!(w.sleep_late_ns, 0);
            }
        }
        let before = now_ns();
        let expected = (before - first) / period + 1;
        // Everything due up to the last wait's return was counted; at most the ones since.
        assert!(total <= expected);
    }

    #[test]
    fn a_missed_deadline_is_counted_as_a_slip() {
        let period = 500 * US;
        let mut t = HybridTimer::new(period, HybridSettings::default()).unwrap();
        let w0 = t.wait().unwrap();
        // Busy until 2.5 periods past the next deadline: the next wait finds at least three
        // deadlines passed.
        let next = t.first_expiry_ns() + w0.count * period;
        crate::sleep_until_ns(next + 2 * period + period / 2).unwrap();
        let w = t.wait().unwrap();
        assert!(w.count >= 3, "{w:?}");
        assert_eq!(w.slips(), w.count - 1);
        assert!(!w.slept, "no sleep once the deadline has passed");
        assert_eq!(w.spun_ns, 0);
        // The loop was busy past the next deadline: its cycle overran.
        assert_eq!(w.cause, Some(SlipCause::Overran), "{w:?}");
        assert_eq!(w0.cause.is_some(), w0.count > 1, "{w0:?}");
    }

    #[test]
    fn a_slip_is_blamed_on_the_part_of_the_loop_running_when_it_became_certain() {
        let point = 10_000;
        assert_eq!(SlipCause::of(10_000, None, point), SlipCause::Overran);
        assert_eq!(
            SlipCause::of(12_000, Some(13_000), point),
            SlipCause::Overran
        );
        assert_eq!(
            SlipCause::of(2_000, Some(10_000), point),
            SlipCause::WokeLate
        );
        assert_eq!(
            SlipCause::of(2_000, Some(9_999), point),
            SlipCause::StalledInSpin
        );
        assert_eq!(SlipCause::of(9_999, None, point), SlipCause::StalledInSpin);
    }
}
