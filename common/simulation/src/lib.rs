//! Simulator of a free-floating spacecraft with a robot arm and reaction wheels (being built):
//! first the joint trajectories it is driven by.
//!
//! - [`trajectory`]: joint trajectories from CSV (clamped cubic spline) and rest-to-rest
//!   profiles (half-sine, constant acceleration, minimum jerk).

pub mod trajectory;

pub use trajectory::{Profile, ProfiledPath, SplineTrajectory, Trajectory};
