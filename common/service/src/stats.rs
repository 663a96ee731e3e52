//! The run statistics file (`--stats-json`) and the percentiles every service reports in it.

use std::path::Path;

use hdrhistogram::Histogram;
use serde::Serialize;

use crate::error::ShellError;

/// Writes `summary` as pretty-printed JSON to `path` (nothing when `None`).
pub fn write_stats_json(path: Option<&Path>, summary: &impl Serialize) -> Result<(), ShellError> {
    let Some(path) = path else {
        return Ok(());
    };
    let text = serde_json::to_string_pretty(summary).map_err(ShellError::StatsJson)?;
    std::fs::write(path, text).map_err(|source| ShellError::StatsFile {
        path: path.display().to_string(),
        source,
    })
}

/// Percentiles of one recorded distribution, in the histogram's unit (the services record
/// nanoseconds). All zero for an empty histogram.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Percentiles {
    pub count: u64,
    pub p50: u64,
    pub p90: u64,
    pub p99: u64,
    pub p999: u64,
    pub max: u64,
    pub mean: f64,
}

impl Percentiles {
    /// Reads the percentiles of `h` (no allocation).
    pub fn of(h: &Histogram<u64>) -> Percentiles {
        if h.is_empty() {
            return Percentiles::default();
        }
        Percentiles {
            count: h.len(),
            p50: h.value_at_quantile(0.5),
            p90: h.value_at_quantile(0.9),
            p99: h.value_at_quantile(0.99),
            p999: h.value_at_quantile(0.999),
            max: h.max(),
            mean: h.mean(),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn percentiles_of_a_known_distribution() {
        let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000, 3).unwrap();
        assert_eq!(Percentiles::of(&h), Percentiles::default());
        for v in 1..=1000 {
            h.record(v).unwrap();
        }
        let p = Percentiles::of(&h);
        assert_eq!(
            (p.count, p.p50, p.p90, p.p99, p.max),
            (1000, 500, 900, 990, 1000)
        );
        assert!((p.mean - 500.5).abs() < 0.5, "mean {}", p.mean);
    }

    #[test]
    fn writes_the_json_and_names_an_unwritable_path() {
        let dir = std::env::temp_dir().join(format!("edm-service-stats-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.json");
        write_stats_json(Some(&path), &serde_json::json!({"cycles": 3})).unwrap();
        let back: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(back["cycles"], 3);
        write_stats_json(None, &1).unwrap();
        let bad = dir.join("missing").join("s.json");
        let e = write_stats_json(Some(&bad), &1).unwrap_err();
        assert!(e.to_string().contains(&bad.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
