//! Simulator of a free-floating spacecraft with a robot arm and reaction wheels: the stand-in
//! for hardware that closes the loop around the disturbance service, and the instrument that
//! turns arm paths into fuel numbers (Torres & Dubowsky, DESIGN.md §1 and §3).
//!
//! - [`plant`]: forward dynamics of spacecraft (6 DOF) + arm (n) + wheel rotors (m), with the
//!   derivation of the wheel terms; solved in O(n) per RK4 stage (the kernel's articulated-body
//!   and hybrid dynamics) or, as the reference, from the kernel's `H` and bias
//!   (`integrator.dynamics`);
//! - [`simulator`]: the stepping API ([`Simulator`]): fixed-step RK4, inputs held over a step,
//!   no allocation per step;
//! - [`control`]: reaction jets (PD, limits, minimum impulse, fuel), reaction wheels
//!   (kernel feedforward `u = G⁺ τ_w,b`, attitude PD, `edm-wheels` limits and monitor), and
//!   computed-torque joint tracking;
//! - [`trajectory`]: joint trajectories from CSV (clamped cubic spline) and rest-to-rest
//!   profiles (half-sine, constant acceleration, minimum jerk);
//! - [`config`]: the configuration, over the built-in `configs/sim/default.toml`.
//!
//! Conventions (DESIGN.md §2): SI units, `ν = [v_b, ω_b, q̇]` linear first in spacecraft body
//! axes; `_b` body axes, `_n` inertial axes; the attitude quaternion (w, x, y, z) rotates body
//! axes into inertial axes; no gravity (orbit).

pub mod config;
pub mod control;
pub mod error;
pub(crate) mod motion;
pub mod plant;
pub mod simulator;
pub mod state;
pub mod trajectory;

pub use config::{ArmMode, ControlMode, Dynamics, Feedforward, SimConfig};
pub use control::jets::JetOutput;
pub use control::wheels::{ClipEpisode, SeverityChange, WheelTelemetry};
pub use edm_wheels::{LimitKind, Severity};
pub use error::SimError;
pub use motion::JointCommand;
pub use simulator::Simulator;
pub use state::{Fuel, Metrics, SimState, Work};
pub use trajectory::Trajectory;
