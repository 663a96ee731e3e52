//! How long a generated-input test runs: a fixed, small number of cases in CI (seconds), or
//! a long mode for hours by environment variable.

use std::time::{Duration, Instant};

/// Seconds a generated-input test runs instead of its CI count (unset: the CI count).
pub const ENV_LONG_FUZZ_SECS: &str = "EDM_LONG_FUZZ_SECS";

/// The case numbers a generated-input test runs: `0..ci_cases`, or, when
/// [`ENV_LONG_FUZZ_SECS`] is set to `S`, as many as fit in `S` seconds (at least
/// `ci_cases`). The seeded generator goes on from where the CI cases stop, so the long mode
/// tries new inputs; a failure names its case number and replays from the seed.
pub fn cases(ci_cases: u64) -> impl Iterator<Item = u64> {
    let long = std::env::var(ENV_LONG_FUZZ_SECS)
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map(Duration::from_secs_f64);
    let started = Instant::now();
    (0..).take_while(move |&k| match long {
        None => k < ci_cases,
        Some(budget) => k < ci_cases || started.elapsed() < budget,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_the_variable_the_ci_count_runs() {
        if std::env::var_os(ENV_LONG_FUZZ_SECS).is_none() {
            assert_eq!(cases(7).count(), 7);
            assert_eq!(cases(0).count(), 0);
        }
    }
}
