//! Reaction-wheel clusters, shared by the disturbance service (feedforward commands) and the
//! simulator (the wheels as states), so both apply the same limits in the same order.
//!
//! - [`cluster`]: the wheels' spin axes `G` (3×m, unit columns, spacecraft body axes), their
//!   rotor inertia and limits, parsed and validated from TOML; body torque to wheel torques
//!   by `u = G⁺ τ` (minimum-norm).
//! - [`limits`]: torque, minimum torque, power and speed limits applied per wheel in that
//!   fixed order, reporting which acted (never a silent clip).
//! - [`monitor`]: saturation severity per wheel and kind with hysteresis, margin and
//!   predicted time to saturation;
//! - [`pipeline`]: the one entry point both users drive: body torque → `G⁺` → limits →
//!   monitor ([`WheelPipeline`]).
//!
//! The vocabulary — which limit ([`LimitKind`]) and how serious ([`Severity`]) — is
//! `edm-codes`', the same enums the messages carry, so there is nothing to map.
//!
//! Sign convention (DESIGN.md §2): a wheel torque `u_k` is what the motor applies to its
//! rotor about `g_k`; the spacecraft feels `−u_k g_k`. Rotor momentum `h_k = J_k Ω_k`, with
//! `Ω_k` the rotor speed relative to the spacecraft.

pub mod cluster;
pub mod limits;
pub mod monitor;
pub mod pipeline;

pub use cluster::{ClusterError, WheelCluster, WheelClusterConfig, WheelSpec};
pub use edm_codes::{LimitKind, Severity};
pub use limits::LimitFlags;
pub use monitor::{SaturationMonitor, Thresholds, Transition};
pub use pipeline::WheelPipeline;

/// Most wheels a cluster may have (the message types carry this many).
pub const MAX_WHEELS: usize = 8;
