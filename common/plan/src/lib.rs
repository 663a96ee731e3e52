//! Path planning with the Enhanced Disturbance Map (Torres & Dubowsky): each method returns a
//! geometric joint path, which [`trajectory::time_parameterize`] turns into a
//! time-parameterised trajectory with a velocity [`profile::Profile`], and
//! [`metrics::compute_metrics`] measures with the kernel.
//!
//! - [`solve::plan`]: the one entry point (a [`problem::PlanProblem`] in, a
//!   [`problem::Plan`] out) that the `edm plan` command and the `edm-planner` service share;
//! - [`path`]: straight segments, C² splines, ODE-defined curves;
//! - [`hotspot`]: the hot-spot method as a graph search on the map, refined;
//! - [`relocate`]: spacecraft relocation for planar two-joint systems;
//! - [`zero`]: zero-disturbance paths of redundant arms towards a joint goal (the paper's
//!   method); [`steer`]: to an inertial end-effector goal with the spacecraft held or free
//!   floating (Newton on the space of [`horizontal`] paths);
//! - [`peak_timing`]: a fixed path timed for the lowest peak wheel torque over a duration;
//! - [`arclength`]: any path reparameterised by joint arc length; [`chain`]: paths joined
//!   with a stop at each junction;
//! - [`ee`]: inertial end-effector kinematics and inverse kinematics; [`pose`]: the
//!   spacecraft pose.
//!
//! Units: SI, angles in rad; joint paths in rad (m for prismatic joints); inertial vectors
//! `_n`, spacecraft body axes `_b`.

pub mod arclength;
pub mod chain;
pub mod ee;
pub mod error;
pub mod horizontal;
pub mod hotspot;
pub mod locus;
pub mod metrics;
pub mod path;
pub mod peak_timing;
pub mod pose;
pub mod problem;
pub mod profile;
pub mod relocate;
pub mod solve;
pub mod steer;
pub mod trajectory;
pub mod zero;

pub use ee::{BaseMode, EeTask};
pub use error::{FlowStall, PlanError};
pub use metrics::{Metrics, compute_metrics};
pub use pose::SpacecraftPose;
pub use problem::{
    DurationSpec, EeAxes, Goal, Method, MethodReport, Plan, PlanProblem, PlanSettings, PlanStatus,
    TimingLaw,
};
pub use profile::Profile;
pub use solve::plan;
pub use trajectory::{Timing, Trajectory, time_parameterize};
