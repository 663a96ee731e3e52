//! A plan problem (what to plan) and a planned trajectory (what came out): the one entry
//! point's input and output, shared by the `edm plan` command and the `edm-planner` service
//! so that both answer the same request with the same trajectory ([`crate::solve::plan`]).
//!
//! Units: SI, angles in rad (m for prismatic joints); `_n` inertial axes. The spacecraft
//! starts at the inertial origin with body axes = inertial axes.

use nalgebra::Vector3;
use serde::Serialize;

use crate::ee::BaseMode;
use crate::hotspot::HotSpotReport;
use crate::metrics::Metrics;
use crate::profile::Profile;
use crate::relocate::RelocationReport;
use crate::steer::EeGoalReport;
use crate::trajectory::Trajectory;
use crate::zero::JointGoalReport;

/// How the path is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The straight line in joint space.
    Straight,
    /// Least `∫|Z2 dq|` + λ·length by graph search on the map (2 or 3 joints), refined.
    HotSpot,
    /// Rotate the spacecraft so that the goal lies on the start's zero-disturbance line
    /// (planar, 2 joints).
    Relocate,
    /// Stay inside `Ker(Z2)` (redundant arms), to a joint or an end-effector goal.
    ZeroDisturbance,
}

/// Which inertial axes of the end-effector position a goal constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EeAxes {
    /// x and y only (planar arms, or a spatial arm when asked for explicitly).
    Xy,
    /// x, y and z.
    Xyz,
}

impl EeAxes {
    /// How many axes (the first ones: x, y[, z]).
    pub fn count(self) -> usize {
        match self {
            EeAxes::Xy => 2,
            EeAxes::Xyz => 3,
        }
    }
    /// The axes' names, `["x", "y"]` or `["x", "y", "z"]`.
    pub fn names(self) -> &'static [&'static str] {
        &["x", "y", "z"][..self.count()]
    }
    /// Parses `x,y` or `x,y,z` (any case, spaces allowed); `None` for any other set.
    pub fn parse(text: &str) -> Option<EeAxes> {
        let axes: Vec<String> = text
            .split(',')
            .map(|s| s.trim().to_ascii_lowercase())
            .collect();
        match axes.iter().map(String::as_str).collect::<Vec<_>>()[..] {
            ["x", "y"] => Some(EeAxes::Xy),
            ["x", "y", "z"] => Some(EeAxes::Xyz),
            _ => None,
        }
    }
}

/// The goal of a plan.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Joint values (rad or m), model order.
    Joints(Vec<f64>),
    /// An inertial end-effector position (m): 2 (x, y) or 3 (x, y, z) coordinates.
    /// `axes: None` constrains every axis of the arm: x, y for an arm planar about z (a
    /// third coordinate must then lie in the arm's plane), x, y, z otherwise. Fewer axes
    /// than the arm has only when asked for: `Some(EeAxes::Xy)` on a spatial arm.
    EndEffector {
        coordinates: Vec<f64>,
        axes: Option<EeAxes>,
    },
}

/// The duration of the motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DurationSpec {
    /// This many seconds.
    Seconds(f64),
    /// The shortest at which the path and profile stay within the model's joint velocity and
    /// acceleration limits ([`crate::metrics::shortest_duration_within_rate_limits`]).
    Auto,
}

/// How the path is timed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimingLaw {
    /// The velocity profile `profile` along the path ([`crate::trajectory::time_parameterize`]).
    #[default]
    Profile,
    /// The lowest peak wheel torque over the duration, keeping every joint's speed and
    /// acceleration within `profile`'s peaks ([`crate::peak_timing`]).
    MinPeakTorque,
}

/// Everything a plan depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanProblem {
    pub method: Method,
    /// Start configuration (rad or m), model order.
    pub from: Vec<f64>,
    pub goal: Goal,
    /// End-effector frame by name; `None`: the model's end effector.
    pub ee_frame: Option<String>,
    /// The spacecraft during zero-disturbance end-effector paths (the other methods plan
    /// with it held).
    pub base: BaseMode,
    pub profile: Profile,
    /// How the path is timed; [`TimingLaw::MinPeakTorque`] uses `profile` as its reference.
    pub timing: TimingLaw,
    pub duration: DurationSpec,
    /// Largest sample spacing (s); samples are evenly spaced, both ends included.
    pub sample_period_s: f64,
}

/// How the plan ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlanStatus {
    /// The trajectory ends at the goal.
    Reached,
    /// The paper's joint-goal zero-disturbance method stopped where the projected direction
    /// vanished (Ker(Z2) is not integrable): the trajectory is valid (zero disturbance) but
    /// ends `residual_rad` (joint-space distance, rad) short of the joint goal.
    StoppedShort { residual_rad: f64 },
}

/// The settings a plan was made with, resolved (frame by name, axes, the duration used).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSettings {
    pub method: Method,
    /// The end-effector frame's name and whether it is the model's default.
    pub ee_frame: String,
    pub ee_frame_is_model_default: bool,
    /// The inertial axes the end-effector goal constrains (`[]` for joint goals).
    pub ee_axes: Vec<&'static str>,
    /// The spacecraft's mode for the end-effector kinematics of this plan.
    pub base: BaseMode,
    /// `constant-acceleration`, `half-sine`, `minimum-jerk`, or `min-peak-torque` (the
    /// [`TimingLaw::MinPeakTorque`] timing, whatever its reference profile).
    pub profile: &'static str,
    /// Duration used (s); `duration_auto` when it was sized by the joint limits.
    pub duration_s: f64,
    pub duration_auto: bool,
    /// Actual sample spacing (s) and the spacing asked for.
    pub sample_period_s: f64,
    pub requested_sample_period_s: f64,
}

/// What the method reports beside the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MethodReport {
    Straight {},
    HotSpot(HotSpotReport),
    Relocate(RelocationReport),
    EndEffector(EeGoalReport),
    JointGoal(JointGoalReport),
}

/// A planned trajectory with its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Evenly spaced samples of `q`, `q̇`, `q̈`, both ends included.
    pub trajectory: Trajectory,
    pub metrics: Metrics,
    pub status: PlanStatus,
    pub settings: PlanSettings,
    /// The end-effector goal (m, inertial): the given one, or the joint goal's end-effector
    /// position (spacecraft held at the start pose).
    pub goal_ee_n: Vector3<f64>,
    pub report: MethodReport,
    /// Horizontal segments of a zero-disturbance end-effector path (stops in between), else 1.
    pub segments: usize,
    /// One line for logs and the planner's response note.
    pub summary: String,
}

/// The timing's name in settings and messages: the profile's, or `min-peak-torque`.
pub fn timing_name(p: Profile, timing: TimingLaw) -> &'static str {
    match timing {
        TimingLaw::Profile => profile_name(p),
        TimingLaw::MinPeakTorque => "min-peak-torque",
    }
}

/// The profile's name in settings and messages.
pub fn profile_name(p: Profile) -> &'static str {
    match p {
        Profile::ConstantAcceleration => "constant-acceleration",
        Profile::HalfSine => "half-sine",
        Profile::MinimumJerk => "minimum-jerk",
    }
}
