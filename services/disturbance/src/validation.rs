//! Joint-command validation: every command is checked before it reaches the kernel.

use edm_model::Model;
use edm_msgs::{CommandRejection, JointCommand};

use crate::config::LimitSettings;

/// Relative slack on limits, so that a trajectory planned exactly at a limit passes.
const LIMIT_SLACK: f64 = 1e-9;

/// The limits enforced per joint (infinite where unlimited).
#[derive(Debug, Clone, PartialEq)]
pub struct JointBounds {
    pub position_min: Vec<f64>,
    pub position_max: Vec<f64>,
    pub velocity_max: Vec<f64>,
    pub acceleration_max: Vec<f64>,
}

impl JointBounds {
    /// The model's limits, the config's defaults where the model has none, and infinity
    /// for every check the config turns off.
    pub fn new(model: &Model, settings: &LimitSettings) -> JointBounds {
        let joints = model.joints();
        let inf = f64::INFINITY;
        JointBounds {
            position_min: joints
                .iter()
                .map(|j| match (settings.check_position, j.limits.position) {
                    (true, Some((lo, _))) => lo,
                    _ => -inf,
                })
                .collect(),
            position_max: joints
                .iter()
                .map(|j| match (settings.check_position, j.limits.position) {
                    (true, Some((_, hi))) => hi,
                    _ => inf,
                })
                .collect(),
            velocity_max: joints
                .iter()
                .map(|j| match settings.check_velocity {
                    true => j
                        .limits
                        .velocity
                        .or(settings.default_velocity_max)
                        .unwrap_or(inf),
                    false => inf,
                })
                .collect(),
            acceleration_max: joints
                .iter()
                .map(|j| match settings.check_acceleration {
                    true => j
                        .limits
                        .acceleration
                        .or(settings.default_acceleration_max)
                        .unwrap_or(inf),
                    false => inf,
                })
                .collect(),
        }
    }
}

/// Checks commands in order: joint count, finiteness, position, velocity and acceleration
/// limits, then the sequence number (strictly increasing; a repeat is a duplicate, a smaller
/// one out of order). A rejected command does not advance the sequence.
#[derive(Debug, Clone)]
pub struct CommandValidator {
    bounds: JointBounds,
    last_sequence: Option<u64>,
}

impl CommandValidator {
    pub fn new(bounds: JointBounds) -> CommandValidator {
        CommandValidator {
            bounds,
            last_sequence: None,
        }
    }

    pub fn bounds(&self) -> &JointBounds {
        &self.bounds
    }

    /// Forgets the last sequence number: the next command starts a new stream (after a
    /// commander died or went stale, a new one may start again from 0).
    pub fn reset_sequence(&mut self) {
        self.last_sequence = None;
    }

    /// Accepts or rejects one command.
    pub fn check(&mut self, cmd: &JointCommand) -> Result<(), CommandRejection> {
        let n = self.bounds.position_min.len();
        if cmd.dof as usize != n {
            return Err(CommandRejection::WrongDof);
        }
        let (q, qd, qdd) = (cmd.q(), cmd.qd(), cmd.qdd());
        if q.iter().chain(qd).chain(qdd).any(|x| !x.is_finite()) {
            return Err(CommandRejection::NonFinite);
        }
        let b = &self.bounds;
        let slack = |limit: f64| LIMIT_SLACK * limit.abs().max(1.0);
        for j in 0..n {
            if q[j] < b.position_min[j] - slack(b.position_min[j])
                || q[j] > b.position_max[j] + slack(b.position_max[j])
            {
                return Err(CommandRejection::PositionLimit);
            }
        }
        for j in 0..n {
            if qd[j].abs() > b.velocity_max[j] + slack(b.velocity_max[j]) {
                return Err(CommandRejection::VelocityLimit);
            }
        }
        for j in 0..n {
            if qdd[j].abs() > b.acceleration_max[j] + slack(b.acceleration_max[j]) {
                return Err(CommandRejection::AccelerationLimit);
            }
        }
        match self.last_sequence {
            Some(last) if cmd.sequence == last => return Err(CommandRejection::DuplicateSequence),
            Some(last) if cmd.sequence < last => return Err(CommandRejection::OutOfOrderSequence),
            _ => {}
        }
        self.last_sequence = Some(cmd.sequence);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn validator() -> CommandValidator {
        let model = edm_model::builtin::resolve("table2_three_link")
            .unwrap()
            .model;
        let settings = LimitSettings {
            check_position: true,
            check_velocity: true,
            check_acceleration: true,
            default_velocity_max: None,
            default_acceleration_max: Some(50.0),
        };
        CommandValidator::new(JointBounds::new(&model, &settings))
    }

    fn cmd(seq: u64, q: [f64; 3], qd: [f64; 3], qdd: [f64; 3]) -> JointCommand {
        JointCommand::new(seq, 0, &q, &qd, &qdd).unwrap()
    }

    #[test]
    fn every_rule_rejects_with_its_reason() {
        let mut v = validator();
        let z = [0.0; 3];
        assert_eq!(v.check(&cmd(1, z, z, z)), Ok(()));
        assert_eq!(
            v.check(&cmd(1, z, z, z)),
            Err(CommandRejection::DuplicateSequence)
        );
        assert_eq!(
            v.check(&cmd(0, z, z, z)),
            Err(CommandRejection::OutOfOrderSequence)
        );
        assert_eq!(
            v.check(&cmd(2, [4.0, 0.0, 0.0], z, z)),
            Err(CommandRejection::PositionLimit)
        );
        assert_eq!(
            v.check(&cmd(2, z, [0.0, 6.0, 0.0], z)),
            Err(CommandRejection::VelocityLimit)
        );
        assert_eq!(
            v.check(&cmd(2, z, z, [0.0, 0.0, -60.0])),
            Err(CommandRejection::AccelerationLimit)
        );
        assert_eq!(
            v.check(&cmd(2, [f64::NAN, 0.0, 0.0], z, z)),
            Err(CommandRejection::NonFinite)
        );
        assert_eq!(
            v.check(&cmd(2, z, [0.0, f64::INFINITY, 0.0], z)),
            Err(CommandRejection::NonFinite)
        );
        let short = JointCommand::new(2, 0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap();
        assert_eq!(v.check(&short), Err(CommandRejection::WrongDof));
        // Rejections did not advance the sequence; exactly at the limits passes (the model's
        // position limit is written 3.14159 rad in configs/models/table2_three_link.toml).
        #[allow(clippy::approx_constant)]
        let position_limit = 3.14159;
        assert_eq!(
            v.check(&cmd(
                2,
                [position_limit, 0.0, 0.0],
                [5.0, 0.0, 0.0],
                [50.0, 0.0, 0.0]
            )),
            Ok(())
        );
        v.reset_sequence();
        assert_eq!(v.check(&cmd(0, z, z, z)), Ok(()));
    }
}
