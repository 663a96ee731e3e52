//! Simulator configuration: parsed from TOML over the built-in default
//! (`configs/sim/default.toml`, compiled in), so a user file needs only the keys it changes.
//! Every key carries its unit in its name or its comment in the default file.

use std::path::{Path, PathBuf};

use edm_wheels::WheelClusterConfig;
use edm_wheels::cluster::WheelConfig;
use serde::Deserialize;

use crate::error::SimError;

/// The built-in default configuration (TOML text).
pub const DEFAULT_CONFIG: &str = include_str!("../../../configs/sim/default.toml");

/// Built-in wheel clusters (name, TOML text of `[[wheel]]` tables).
pub const BUILTIN_CLUSTERS: &[(&str, &str)] = &[
    (
        "three_orthogonal",
        include_str!("../../../configs/wheels/three_orthogonal.toml"),
    ),
    (
        "pyramid4",
        include_str!("../../../configs/wheels/pyramid4.toml"),
    ),
];

/// What acts on the spacecraft.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum ControlMode {
    /// Nothing: no wheels, no jets.
    #[serde(rename = "free")]
    Free,
    /// Reaction-wheel rotors (feedforward and optional attitude PD).
    #[serde(rename = "wheels")]
    Wheels,
    /// Reaction jets: attitude and position PD.
    #[serde(rename = "jets")]
    Jets,
    /// Wheels for attitude; jets for position and as attitude backup beyond a deadband.
    #[serde(rename = "wheels+jets")]
    WheelsJets,
}

impl ControlMode {
    pub fn has_wheels(self) -> bool {
        matches!(self, ControlMode::Wheels | ControlMode::WheelsJets)
    }
    pub fn has_jets(self) -> bool {
        matches!(self, ControlMode::Jets | ControlMode::WheelsJets)
    }
    pub fn name(self) -> &'static str {
        match self {
            ControlMode::Free => "free",
            ControlMode::Wheels => "wheels",
            ControlMode::Jets => "jets",
            ControlMode::WheelsJets => "wheels+jets",
        }
    }
}

/// How the arm moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmMode {
    /// `q(t)` imposed exactly (a motion source); the joint efforts it needs are reported.
    Prescribed,
    /// Joint efforts from a computed-torque controller following the command.
    Tracking,
}

impl ArmMode {
    pub fn name(self) -> &'static str {
        match self {
            ArmMode::Prescribed => "prescribed",
            ArmMode::Tracking => "tracking",
        }
    }
}

/// How the equations of motion are solved at each RK4 stage (the same equations either way,
/// `crate::plant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dynamics {
    /// O(n): the articulated-body algorithm for given efforts, the floating-base hybrid
    /// inverse dynamics for a prescribed arm (`edm_dynamics::articulated`).
    #[default]
    Articulated,
    /// The reference: build `H` and the bias, factor (`O(n³)`).
    MassMatrix,
}

impl Dynamics {
    pub fn name(self) -> &'static str {
        match self {
            Dynamics::Articulated => "articulated",
            Dynamics::MassMatrix => "mass_matrix",
        }
    }
}

/// Where the wheels' feedforward torque comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Feedforward {
    /// Computed in-process: `u = G⁺ τ_w,b` from the commanded `(q, q̇, q̈)`.
    Kernel,
    /// Set from outside with [`crate::Simulator::set_wheel_torque_command`] (the disturbance
    /// service); zero until set.
    External,
    /// None.
    Off,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    pub integrator: IntegratorConfig,
    pub initial: InitialConfig,
    pub control: ControlConfig,
    pub arm: ArmConfig,
    pub wheels: WheelsConfig,
    pub jets: JetsConfig,
    /// Directory that relative paths in the config (a wheel cluster file) are resolved against.
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorConfig {
    /// Control and output period (s): inputs are held over a step.
    pub step_s: f64,
    /// RK4 steps per step.
    pub substeps: u32,
    /// How each RK4 stage solves the dynamics (`"articulated"`, the default, or the
    /// reference `"mass_matrix"`).
    #[serde(default)]
    pub dynamics: Dynamics,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// Spacecraft attitude: unit quaternion (w, x, y, z) rotating body axes into inertial axes.
    pub attitude_wxyz: [f64; 4],
    /// Spacecraft frame origin, inertial axes (m).
    pub position_n_m: [f64; 3],
    /// Spacecraft frame origin velocity, body axes (m/s).
    pub velocity_b_m_s: [f64; 3],
    /// Spacecraft angular velocity, body axes (rad/s).
    pub angular_velocity_b_rad_s: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    pub mode: ControlMode,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    pub mode: ArmMode,
    /// Tracking: natural frequency ωₙ of the joint error dynamics (rad/s); `k_p = ωₙ²`,
    /// `k_d = 2ζωₙ`.
    pub tracking_bandwidth_rad_s: f64,
    /// Tracking: damping ratio ζ (1).
    pub tracking_damping_ratio: f64,
    /// Tracking: clip joint efforts at the model's `effort_max` (N·m or N).
    pub limit_efforts: bool,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsConfig {
    /// A built-in cluster name or a path to a file of `[[wheel]]` tables.
    pub cluster: Option<String>,
    /// Inline `[[wheels.wheel]]` tables; take precedence over `cluster`.
    pub wheel: Option<Vec<WheelConfig>>,
    pub feedforward: Feedforward,
    /// Add the attitude PD to the wheel command.
    pub attitude_feedback: bool,
    /// Attitude PD natural frequency (rad/s); gains scale with the system inertia about the
    /// centre of mass at the start: `K_p = ωₙ² S₀` (N·m/rad), `K_d = 2ζωₙ S₀` (N·m·s/rad).
    pub attitude_bandwidth_rad_s: f64,
    /// Attitude PD damping ratio (1).
    pub attitude_damping_ratio: f64,
    /// Initial rotor speeds relative to the spacecraft (rad/s), one per wheel; empty = zero.
    pub initial_speeds_rad_s: Vec<f64>,
    /// Saturation monitor thresholds, as fractions of each limit (1).
    pub monitor_caution_fraction: f64,
    pub monitor_warning_fraction: f64,
    pub monitor_saturated_fraction: f64,
    pub monitor_hysteresis_fraction: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JetsConfig {
    /// Specific impulse (s).
    pub isp_s: f64,
    /// Distance from the spacecraft centre of mass to each thruster of a torque couple (m):
    /// a torque `τ` costs a total thrust `|τ|/arm`.
    pub moment_arm_m: f64,
    /// Largest force magnitude (N).
    pub force_max_n: f64,
    /// Largest torque magnitude (N·m).
    pub torque_max_nm: f64,
    /// Minimum impulse bit (N·s): a step whose commanded impulse (`|F| Δt`, or `|τ| Δt / arm`
    /// for the couple) is below it fires nothing; 0 disables.
    pub min_impulse_n_s: f64,
    /// Attitude PD natural frequency (rad/s); `K_p = ωₙ² S₀`, `K_d = 2ζωₙ S₀` as for the wheels.
    pub attitude_bandwidth_rad_s: f64,
    pub attitude_damping_ratio: f64,
    /// Position PD natural frequency (rad/s); `K_p = ωₙ² M`, `K_d = 2ζωₙ M` (M the total mass).
    pub position_bandwidth_rad_s: f64,
    pub position_damping_ratio: f64,
    /// `jets` mode: no attitude firing while the attitude error is below this (rad).
    pub attitude_deadband_rad: f64,
    /// `wheels+jets` mode: the jets back the wheels up only beyond this attitude error (rad).
    pub backup_attitude_deadband_rad: f64,
}

impl Default for SimConfig {
    /// The built-in default (`configs/sim/default.toml`).
    fn default() -> Self {
        // The default file is compiled in and checked by a unit test; fall back to a copy of
        // its values only if it were ever broken (never silently in a shipped build).
        SimConfig::from_toml_str("").unwrap_or_else(|_| SimConfig::fallback())
    }
}

impl SimConfig {
    /// Parses `text` laid over the built-in default: tables merge key by key, other values
    /// (arrays included) replace the default's.
    pub fn from_toml_str(text: &str) -> Result<SimConfig, SimError> {
        let mut base: toml::Table = DEFAULT_CONFIG
            .parse()
            .map_err(|e: toml::de::Error| SimError::Config(format!("built-in default: {e}")))?;
        let user: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| SimError::Config(e.to_string()))?;
        merge(&mut base, user);
        // Inline wheels replace a named cluster.
        if let Some(toml::Value::Table(w)) = base.get_mut("wheels")
            && w.contains_key("wheel")
            && !text_sets_cluster(text)
        {
            w.remove("cluster");
        }
        toml::Value::Table(base)
            .try_into()
            .map_err(|e: toml::de::Error| SimError::Config(e.to_string()))
    }

    /// Reads a config file laid over the default; relative paths in it are resolved against
    /// its directory.
    pub fn load(path: &Path) -> Result<SimConfig, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::Config(format!("{}: {e}", path.display())))?;
        let mut c = SimConfig::from_toml_str(&text).map_err(|e| match e {
            SimError::Config(m) => SimError::Config(format!("{}: {m}", path.display())),
            other => other,
        })?;
        c.base_dir = path.parent().map(Path::to_path_buf);
        Ok(c)
    }

    /// The wheel cluster this config names (inline tables, a built-in name, or a file).
    pub fn wheel_cluster_config(&self) -> Result<WheelClusterConfig, SimError> {
        if let Some(w) = &self.wheels.wheel {
            return Ok(WheelClusterConfig { wheels: w.clone() });
        }
        let spec = self.wheels.cluster.as_deref().unwrap_or("three_orthogonal");
        let text = match BUILTIN_CLUSTERS.iter().find(|(n, _)| *n == spec) {
            Some((_, t)) => (*t).to_owned(),
            None => {
                let path = match &self.base_dir {
                    Some(d) if Path::new(spec).is_relative() => d.join(spec),
                    _ => PathBuf::from(spec),
                };
                std::fs::read_to_string(&path).map_err(|e| {
                    SimError::Config(format!(
                        "wheels.cluster = '{spec}': not a built-in cluster ({}) and {}: {e}",
                        BUILTIN_CLUSTERS
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                            .join(", "),
                        path.display()
                    ))
                })?
            }
        };
        toml::from_str(&text).map_err(|e| SimError::Config(format!("wheel cluster '{spec}': {e}")))
    }

    /// Used only if the compiled-in default failed to parse (a unit test forbids that).
    fn fallback() -> SimConfig {
        SimConfig {
            integrator: IntegratorConfig {
                step_s: 1e-3,
                substeps: 1,
                dynamics: Dynamics::Articulated,
            },
            initial: InitialConfig {
                attitude_wxyz: [1.0, 0.0, 0.0, 0.0],
                position_n_m: [0.0; 3],
                velocity_b_m_s: [0.0; 3],
                angular_velocity_b_rad_s: [0.0; 3],
            },
            control: ControlConfig {
                mode: ControlMode::Free,
            },
            arm: ArmConfig {
                mode: ArmMode::Prescribed,
                tracking_bandwidth_rad_s: 30.0,
                tracking_damping_ratio: 1.0,
                limit_efforts: true,
            },
            wheels: WheelsConfig {
                cluster: Some("three_orthogonal".into()),
                wheel: None,
                feedforward: Feedforward::Kernel,
                attitude_feedback: true,
                attitude_bandwidth_rad_s: 1.0,
                attitude_damping_ratio: 0.9,
                initial_speeds_rad_s: Vec::new(),
                monitor_caution_fraction: 0.7,
                monitor_warning_fraction: 0.85,
                monitor_saturated_fraction: 1.0,
                monitor_hysteresis_fraction: 0.05,
            },
            jets: JetsConfig {
                isp_s: 220.0,
                moment_arm_m: 0.5,
                force_max_n: 50.0,
                torque_max_nm: 20.0,
                min_impulse_n_s: 0.0,
                attitude_bandwidth_rad_s: 10.0,
                attitude_damping_ratio: 1.0,
                position_bandwidth_rad_s: 5.0,
                position_damping_ratio: 1.0,
                attitude_deadband_rad: 0.0,
                backup_attitude_deadband_rad: 0.01,
            },
            base_dir: None,
        }
    }
}

/// True if the user text itself sets `wheels.cluster` (then it wins over default inline tables).
fn text_sets_cluster(text: &str) -> bool {
    text.parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("wheels").and_then(|w| w.get("cluster")).cloned())
        .is_some()
}

/// Deep-merges `over` into `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_built_in_default_parses_and_its_clusters_validate() {
        let c = SimConfig::from_toml_str("").unwrap();
        assert_eq!(c, SimConfig::default());
        assert_eq!(c.integrator.step_s, 1e-3);
        for (name, _) in BUILTIN_CLUSTERS {
            let mut c = c.clone();
            c.wheels.cluster = Some((*name).to_owned());
            let cluster = edm_wheels::WheelCluster::new(&c.wheel_cluster_config().unwrap());
            assert!(cluster.is_ok(), "{name}: {cluster:?}");
        }
        // The fallback mirrors the file.
        let mut f = SimConfig::fallback();
        f.base_dir = None;
        assert_eq!(f, c);
    }

    #[test]
    fn a_user_file_overrides_key_by_key() {
        let c =
            SimConfig::from_toml_str("[jets]\nisp_s = 300.0\n[control]\nmode = \"wheels+jets\"")
                .unwrap();
        assert_eq!(c.jets.isp_s, 300.0);
        assert_eq!(c.jets.moment_arm_m, SimConfig::default().jets.moment_arm_m);
        assert_eq!(c.control.mode, ControlMode::WheelsJets);
        let inline = "[[wheels.wheel]]\nname = \"a\"\naxis_b = [1.0, 0.0, 0.0]\nrotor_inertia_kg_m2 = 0.01\n\
                      torque_max_nm = 0.1\npower_max_w = 10.0\nspeed_max_rad_s = 100.0\n";
        let c = SimConfig::from_toml_str(inline).unwrap();
        assert!(c.wheels.cluster.is_none());
        assert_eq!(c.wheel_cluster_config().unwrap().wheels.len(), 1);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_errors() {
        let e = SimConfig::from_toml_str("[jets]\nisp = 300.0").unwrap_err();
        assert!(e.to_string().contains("isp"), "{e}");
        let e = SimConfig::from_toml_str("[control]\nmode = \"thrusters\"").unwrap_err();
        assert!(e.to_string().contains("thrusters"), "{e}");
        let mut c = SimConfig::default();
        c.wheels.cluster = Some("no_such_cluster".into());
        assert!(
            c.wheel_cluster_config()
                .unwrap_err()
                .to_string()
                .contains("pyramid4")
        );
    }
}
