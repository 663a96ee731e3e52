//! The limits a joint command is checked against.

use edm_model::Model;

/// Which limits are checked, and defaults for joints whose model has none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitSettings {
    pub check_position: bool,
    pub check_velocity: bool,
    pub check_acceleration: bool,
    /// `|q̇|` limit (rad/s or m/s) for joints whose model has none.
    pub default_velocity_max: Option<f64>,
    /// `|q̈|` limit (rad/s² or m/s²) for joints whose model has none (URDF cannot carry one).
    pub default_acceleration_max: Option<f64>,
}

impl Default for LimitSettings {
    /// Every check on, the model's limits only.
    fn default() -> Self {
        LimitSettings {
            check_position: true,
            check_velocity: true,
            check_acceleration: true,
            default_velocity_max: None,
            default_acceleration_max: None,
        }
    }
}

/// The limits enforced per joint (infinite where unlimited): positions in rad or m,
/// velocities in rad/s or m/s, accelerations in rad/s² or m/s², in joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBounds {
    pub position_min: Vec<f64>,
    pub position_max: Vec<f64>,
    pub velocity_max: Vec<f64>,
    pub acceleration_max: Vec<f64>,
}

impl JointBounds {
    /// The model's limits, the settings' defaults where the model has none, and infinity
    /// for every check the settings turn off.
    pub fn new(model: &Model, settings: &LimitSettings) -> JointBounds {
        let joints = model.joints();
        let inf = f64::INFINITY;
        let rate = |check: bool, model_limit: Option<f64>, default: Option<f64>| match check {
            true => model_limit.or(default).unwrap_or(inf),
            false => inf,
        };
        let position = |j: &edm_model::Joint| match settings.check_position {
            true => j.limits.position.unwrap_or((-inf, inf)),
            false => (-inf, inf),
        };
        JointBounds {
            position_min: joints.iter().map(|j| position(j).0).collect(),
            position_max: joints.iter().map(|j| position(j).1).collect(),
            velocity_max: joints
                .iter()
                .map(|j| {
                    rate(
                        settings.check_velocity,
                        j.limits.velocity,
                        settings.default_velocity_max,
                    )
                })
                .collect(),
            acceleration_max: joints
                .iter()
                .map(|j| {
                    rate(
                        settings.check_acceleration,
                        j.limits.acceleration,
                        settings.default_acceleration_max,
                    )
                })
                .collect(),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.position_min.len()
    }
}
