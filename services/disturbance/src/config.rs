//! Service settings: parsed from TOML, validated, then used (F´ style: load, validate,
//! activate). Unknown keys are errors.

use std::path::{Path, PathBuf};

use edm_os::HybridSettings;
use edm_wheels::cluster::WheelConfig;
use edm_wheels::{ClusterError, WheelCluster, WheelClusterConfig};
use serde::Deserialize;

/// The built-in default configuration and the wheel files it may name.
pub const DEFAULT_CONFIG: &str = include_str!("../../../configs/disturbance/default.toml");
const BUILTIN_WHEELS: &[(&str, &str)] = &[
    (
        "pyramid4.toml",
        include_str!("../../../configs/wheels/pyramid4.toml"),
    ),
    (
        "three_orthogonal.toml",
        include_str!("../../../configs/wheels/three_orthogonal.toml"),
    ),
];

/// When the loop computes.
/// The slowest loop or health rate (Hz): one cycle every 1000 s. Slower, the period would
/// leave the timer's range and the loop would never run.
pub const MIN_RATE_HZ: f64 = 0.001;
/// The fastest loop rate (Hz).
pub const MAX_LOOP_RATE_HZ: f64 = 20_000.0;
/// Busy-poll mode: the default idle time after which the last computation is rehearsed (µs).
pub const DEFAULT_KEEP_WARM_US: f64 = 20.0;

/// The longest `loop.keep_warm_us` accepted (µs): one second.
pub const MAX_KEEP_WARM_US: f64 = 1e6;

/// The fastest health rate (Hz).
pub const MAX_HEALTH_RATE_HZ: f64 = 1000.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoopMode {
    Timer,
    OnCommand,
    BusyPoll,
}

/// How the timer loop waits for its next period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WaitStrategy {
    Waitset,
    Timerfd,
    /// Sleep on a timerfd until a margin before the deadline, spin the rest
    /// ([`edm_os::HybridTimer`]).
    Hybrid,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct LoopFile {
    mode: LoopMode,
    rate_hz: f64,
    wait: WaitStrategy,
    stale_timeout_ms: f64,
    stale_from_stamp: bool,
    health_rate_hz: f64,
    event_min_interval_ms: f64,
    housekeeping_interval_ms: f64,
    dead_node_cleanup_interval_ms: f64,
    realtime_priority: i32,
    lock_memory: bool,
    hybrid_quantile: f64,
    hybrid_max_spin_fraction: f64,
    keep_warm_us: f64,
}

impl Default for LoopFile {
    fn default() -> Self {
        LoopFile {
            mode: LoopMode::Timer,
            rate_hz: 1000.0,
            wait: WaitStrategy::Waitset,
            stale_timeout_ms: 100.0,
            stale_from_stamp: true,
            health_rate_hz: 10.0,
            event_min_interval_ms: 200.0,
            housekeeping_interval_ms: 10.0,
            dead_node_cleanup_interval_ms: 250.0,
            realtime_priority: 0,
            lock_memory: true,
            hybrid_quantile: HybridSettings::default().quantile,
            hybrid_max_spin_fraction: HybridSettings::default().max_spin_fraction,
            keep_warm_us: DEFAULT_KEEP_WARM_US,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct LimitsFile {
    check_position: bool,
    check_velocity: bool,
    check_acceleration: bool,
    default_velocity_max: Option<f64>,
    default_acceleration_max: Option<f64>,
}

impl Default for LimitsFile {
    fn default() -> Self {
        let d = LimitSettings::default();
        LimitsFile {
            check_position: d.check_position,
            check_velocity: d.check_velocity,
            check_acceleration: d.check_acceleration,
            default_velocity_max: d.default_velocity_max,
            default_acceleration_max: d.default_acceleration_max,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelsFile {
    file: Option<String>,
    #[serde(default)]
    wheel: Vec<WheelConfig>,
    initial_momentum_nms: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct SaturationFile {
    caution: f64,
    warning: f64,
    hysteresis: f64,
}

impl Default for SaturationFile {
    fn default() -> Self {
        SaturationFile {
            caution: 0.7,
            warning: 0.85,
            hysteresis: 0.05,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    #[serde(default, rename = "loop")]
    loop_: LoopFile,
    #[serde(default)]
    limits: LimitsFile,
    wheels: WheelsFile,
    #[serde(default)]
    saturation: SaturationFile,
}

/// Configuration errors name the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: {key} = {value}: {rule}")]
    Invalid {
        file: String,
        key: &'static str,
        value: String,
        rule: &'static str,
    },
    #[error(
        "{file}: [wheels]: give either `file` or `[[wheels.wheel]]` tables, not both or neither"
    )]
    WheelSource { file: String },
    #[error("{file}: wheel cluster")]
    Wheels {
        file: String,
        #[source]
        source: ClusterError,
    },
}

/// Validated loop settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    pub mode: LoopMode,
    /// Timer mode: period (ns).
    pub period_ns: u64,
    pub wait: WaitStrategy,
    /// No accepted command for this long (ns since its receipt, and, with
    /// `stale_from_stamp`, since its `stamp_ns`): the safe output.
    pub stale_timeout_ns: u64,
    /// The stale timeout also counts from the newest accepted command's own `stamp_ns`
    /// (`CLOCK_MONOTONIC` of this host), so no feed-forward torque comes from a command
    /// stamped longer ago than the timeout, however late it was delivered. Off only for
    /// commanders whose stamps are not on this host's clock (another host).
    pub stale_from_stamp: bool,
    pub health_period_ns: u64,
    pub event_min_interval_ns: u64,
    pub housekeeping_interval_ns: u64,
    pub dead_node_cleanup_interval_ns: u64,
    /// `SCHED_FIFO` priority of the loop thread (1–99); `None`: the ordinary scheduler.
    pub realtime_priority: Option<i32>,
    /// With a real-time priority: lock the process's memory (`mlockall`).
    pub lock_memory: bool,
    /// `wait = "hybrid"`: how the spin margin is chosen.
    pub hybrid: HybridSettings,
    /// Busy-poll mode: after this long without a command (ns), the loop rehearses the last
    /// computation ([`crate::DisturbanceCycle::rehearse`]) so that its code and data stay
    /// in the core's caches; 0: never. No output changes (BENCHMARKS.md §3b).
    pub keep_warm_ns: u64,
}

/// Validated limit-checking settings (the `[limits]` table), shared with the simulator.
pub use edm_command::LimitSettings;

/// Validated saturation thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaturationSettings {
    pub caution: f64,
    pub warning: f64,
    pub hysteresis: f64,
}

/// A validated service configuration.
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// Where it came from.
    pub source: String,
    pub loop_settings: LoopSettings,
    pub limits: LimitSettings,
    pub wheels: WheelCluster,
    /// The cluster's name: its file's stem (`pyramid4`) or `inline` (`[[wheels.wheel]]`
    /// tables); announced in model info, so that a simulator takes the same wheels.
    pub wheels_name: String,
    pub initial_momentum_nms: Vec<f64>,
    pub saturation: SaturationSettings,
}

impl ServiceConfig {
    /// The built-in default (`configs/disturbance/default.toml`).
    pub fn builtin() -> Result<ServiceConfig, ConfigError> {
        Self::parse(
            DEFAULT_CONFIG,
            "<built-in configs/disturbance/default.toml>",
            None,
        )
    }

    /// Loads a file; a relative wheel file is relative to it.
    pub fn load(path: &Path) -> Result<ServiceConfig, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string(), path.parent())
    }

    /// Parses and validates; `base` resolves a relative wheel file (built-in copies are used
    /// when there is no base directory).
    pub fn parse(
        text: &str,
        file: &str,
        base: Option<&Path>,
    ) -> Result<ServiceConfig, ConfigError> {
        let raw: ConfigFile = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            file: file.to_owned(),
            message: e.to_string(),
        })?;
        let invalid = |key: &'static str, value: f64, rule: &'static str| ConfigError::Invalid {
            file: file.to_owned(),
            key,
            value: edm_numeric::display::readable(value),
            rule,
        };
        let positive_ms = |key: &'static str, ms: f64| {
            if ms.is_finite() && ms > 0.0 {
                Ok((ms * 1e6) as u64)
            } else {
                Err(invalid(
                    key,
                    ms,
                    "must be a positive number of milliseconds",
                ))
            }
        };
        let l = &raw.loop_;
        if !(MIN_RATE_HZ..=MAX_LOOP_RATE_HZ).contains(&l.rate_hz) {
            return Err(invalid(
                "loop.rate_hz",
                l.rate_hz,
                "must be in [0.001, 20000] Hz",
            ));
        }
        if !(MIN_RATE_HZ..=MAX_HEALTH_RATE_HZ).contains(&l.health_rate_hz) {
            return Err(invalid(
                "loop.health_rate_hz",
                l.health_rate_hz,
                "must be in [0.001, 1000] Hz",
            ));
        }
        let loop_settings = LoopSettings {
            mode: l.mode,
            period_ns: (1e9 / l.rate_hz).round() as u64,
            wait: l.wait,
            stale_timeout_ns: positive_ms("loop.stale_timeout_ms", l.stale_timeout_ms)?,
            stale_from_stamp: l.stale_from_stamp,
            health_period_ns: (1e9 / l.health_rate_hz).round() as u64,
            event_min_interval_ns: positive_ms(
                "loop.event_min_interval_ms",
                l.event_min_interval_ms,
            )?,
            housekeeping_interval_ns: positive_ms(
                "loop.housekeeping_interval_ms",
                l.housekeeping_interval_ms,
            )?,
            dead_node_cleanup_interval_ns: positive_ms(
                "loop.dead_node_cleanup_interval_ms",
                l.dead_node_cleanup_interval_ms,
            )?,
            realtime_priority: match l.realtime_priority {
                0 => None,
                p if (1..=99).contains(&p) => Some(p),
                p => {
                    return Err(invalid(
                        "loop.realtime_priority",
                        f64::from(p),
                        "must be 0 (off) or a SCHED_FIFO priority in 1..=99",
                    ));
                }
            },
            lock_memory: l.lock_memory,
            hybrid: HybridSettings {
                quantile: l.hybrid_quantile,
                max_spin_fraction: l.hybrid_max_spin_fraction,
                ..HybridSettings::default()
            },
            keep_warm_ns: if (0.0..=MAX_KEEP_WARM_US).contains(&l.keep_warm_us) {
                (l.keep_warm_us * 1e3).round() as u64
            } else {
                return Err(invalid(
                    "loop.keep_warm_us",
                    l.keep_warm_us,
                    "must be 0 (off) or a number of microseconds up to 1000000 (1 s)",
                ));
            },
        };
        if !(l.hybrid_quantile > 0.0 && l.hybrid_quantile < 1.0) {
            return Err(invalid(
                "loop.hybrid_quantile",
                l.hybrid_quantile,
                "must be in (0, 1)",
            ));
        }
        if !(l.hybrid_max_spin_fraction > 0.0 && l.hybrid_max_spin_fraction <= 1.0) {
            return Err(invalid(
                "loop.hybrid_max_spin_fraction",
                l.hybrid_max_spin_fraction,
                "must be in (0, 1]",
            ));
        }

        for (key, v) in [
            (
                "limits.default_velocity_max",
                raw.limits.default_velocity_max,
            ),
            (
                "limits.default_acceleration_max",
                raw.limits.default_acceleration_max,
            ),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(invalid(key, v, "must be positive"));
            }
        }
        let limits = LimitSettings {
            check_position: raw.limits.check_position,
            check_velocity: raw.limits.check_velocity,
            check_acceleration: raw.limits.check_acceleration,
            default_velocity_max: raw.limits.default_velocity_max,
            default_acceleration_max: raw.limits.default_acceleration_max,
        };

        let s = &raw.saturation;
        let ordered = 0.0 < s.caution && s.caution < s.warning && s.warning < 1.0;
        if !ordered {
            return Err(invalid(
                "saturation.caution/warning",
                s.caution,
                "need 0 < caution < warning < 1",
            ));
        }
        if !(0.0..s.caution).contains(&s.hysteresis) {
            return Err(invalid(
                "saturation.hysteresis",
                s.hysteresis,
                "must be in [0, caution)",
            ));
        }
        let saturation = SaturationSettings {
            caution: s.caution,
            warning: s.warning,
            hysteresis: s.hysteresis,
        };

        let wheels = load_wheels(&raw.wheels, file, base)?;
        let initial_momentum_nms = match &raw.wheels.initial_momentum_nms {
            None => vec![0.0; wheels.len()],
            Some(h) if h.len() == wheels.len() && h.iter().all(|x| x.is_finite()) => h.clone(),
            Some(h) => {
                return Err(ConfigError::Invalid {
                    file: file.to_owned(),
                    key: "wheels.initial_momentum_nms",
                    value: format!("{h:?}"),
                    rule: "needs one finite value per wheel",
                });
            }
        };
        Ok(ServiceConfig {
            source: file.to_owned(),
            loop_settings,
            limits,
            wheels,
            wheels_name: cluster_name(&raw.wheels),
            initial_momentum_nms,
            saturation,
        })
    }

    /// One line for the start-up log: every effective value.
    pub fn summary(&self) -> String {
        let l = &self.loop_settings;
        format!(
            "config {}: mode {:?}, period {} ns ({:.1} Hz), wait {:?}, stale timeout {} ms, \
             health every {} ms, events at most every {} ms, housekeeping every {} ms, \
             dead-node cleanup every {} ms, real-time {}, busy-poll rehearsal {}; limits: position {}, velocity {}, acceleration {} \
             (default acceleration max {:?}); wheels {} ({} wheels: {}); saturation caution {} warning {} \
             hysteresis {}",
            self.source,
            l.mode,
            l.period_ns,
            1e9 / l.period_ns as f64,
            l.wait,
            l.stale_timeout_ns / 1_000_000,
            l.health_period_ns / 1_000_000,
            l.event_min_interval_ns / 1_000_000,
            l.housekeeping_interval_ns / 1_000_000,
            l.dead_node_cleanup_interval_ns / 1_000_000,
            match l.realtime_priority {
                None => "off".to_owned(),
                Some(p) => format!(
                    "SCHED_FIFO {p}{}",
                    if l.lock_memory { " + mlockall" } else { "" }
                ),
            },
            match l.keep_warm_ns {
                0 => "off".to_owned(),
                ns => format!("after {} µs idle", ns as f64 * 1e-3),
            },
            self.limits.check_position,
            self.limits.check_velocity,
            self.limits.check_acceleration,
            self.limits.default_acceleration_max,
            self.wheels_name,
            self.wheels.len(),
            self.wheels
                .wheels()
                .iter()
                .map(|w| w.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            self.saturation.caution,
            self.saturation.warning,
            self.saturation.hysteresis
        )
    }
}

/// `pyramid4` for `file = "../wheels/pyramid4.toml"`, `inline` for `[[wheels.wheel]]` tables.
fn cluster_name(w: &WheelsFile) -> String {
    w.file
        .as_deref()
        .and_then(|f| Path::new(f).file_stem())
        .and_then(|s| s.to_str())
        .unwrap_or("inline")
        .to_owned()
}

fn load_wheels(
    w: &WheelsFile,
    file: &str,
    base: Option<&Path>,
) -> Result<WheelCluster, ConfigError> {
    let wheels_error = |source| ConfigError::Wheels {
        file: file.to_owned(),
        source,
    };
    match (&w.file, w.wheel.is_empty()) {
        (Some(name), true) => {
            let text = match base {
                Some(dir) => {
                    let path: PathBuf = dir.join(name);
                    std::fs::read_to_string(&path).map_err(|source| ConfigError::Io {
                        path: path.display().to_string(),
                        source,
                    })?
                }
                None => {
                    let base_name = Path::new(name)
                        .file_name()
                        .and_then(|n| n.to_str())
                        .unwrap_or_default();
                    BUILTIN_WHEELS
                        .iter()
                        .find(|(n, _)| *n == base_name)
                        .map(|(_, t)| (*t).to_owned())
                        .ok_or_else(|| ConfigError::Io {
                            path: name.clone(),
                            source: std::io::Error::new(
                                std::io::ErrorKind::NotFound,
                                "not a built-in wheel file (pyramid4.toml, three_orthogonal.toml)",
                            ),
                        })?
                }
            };
            WheelCluster::from_toml_str(&text).map_err(wheels_error)
        }
        (None, false) => WheelCluster::new(&WheelClusterConfig {
            wheels: w.wheel.clone(),
        })
        .map_err(wheels_error),
        _ => Err(ConfigError::WheelSource {
            file: file.to_owned(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_default_loads() {
        let c = ServiceConfig::builtin().unwrap();
        assert_eq!(c.loop_settings.period_ns, 1_000_000);
        assert_eq!(c.wheels.len(), 4);
        assert_eq!(c.wheels_name, "pyramid4");
        assert!(c.summary().contains("wheels pyramid4 (4 wheels"));
        // The file states the compiled-in default.
        assert_eq!(
            c.loop_settings.keep_warm_ns,
            (DEFAULT_KEEP_WARM_US * 1e3) as u64
        );
        assert!(c.summary().contains("busy-poll rehearsal after 20 µs idle"));
    }

    #[test]
    fn keep_warm_takes_zero_to_one_second_and_names_its_key_otherwise() {
        let with = |v: &str| {
            let text =
                DEFAULT_CONFIG.replace("keep_warm_us = 20.0", &format!("keep_warm_us = {v}"));
            ServiceConfig::parse(&text, "k.toml", None)
        };
        let off = with("0.0").unwrap();
        assert_eq!(off.loop_settings.keep_warm_ns, 0);
        assert!(off.summary().contains("busy-poll rehearsal off"));
        assert_eq!(with("2.5").unwrap().loop_settings.keep_warm_ns, 2_500);
        assert_eq!(
            with("1000000.0").unwrap().loop_settings.keep_warm_ns,
            1_000_000_000
        );
        for bad in ["-1.0", "nan", "inf", "1000000.5"] {
            let err = with(bad).unwrap_err().to_string();
            assert!(
                err.contains("k.toml") && err.contains("loop.keep_warm_us"),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn bad_values_name_their_key() {
        let base = DEFAULT_CONFIG.replace("rate_hz = 1000.0", "rate_hz = 50000.0");
        let err = ServiceConfig::parse(&base, "x.toml", None)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x.toml") && err.contains("loop.rate_hz"),
            "{err}"
        );
        let bad = DEFAULT_CONFIG.replace("caution = 0.7", "caution = 0.9");
        let err = ServiceConfig::parse(&bad, "x.toml", None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("caution"), "{err}");
        let typo = DEFAULT_CONFIG.replace("stale_timeout_ms", "stale_timeout");
        let err = ServiceConfig::parse(&typo, "x.toml", None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("stale_timeout"), "{err}");
        let none = "[wheels]\n";
        assert!(matches!(
            ServiceConfig::parse(none, "x.toml", None),
            Err(ConfigError::WheelSource { .. })
        ));
    }
}
