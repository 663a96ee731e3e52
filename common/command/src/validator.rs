//! The checks of a joint command, in their one order.

use edm_msgs::{CommandRejection, JointCommand};

use crate::bounds::JointBounds;

/// Relative slack on limits, so that a trajectory planned exactly at a limit passes.
const LIMIT_SLACK: f64 = 1e-9;

/// Checks commands in this order, the first failing check naming the reason:
/// 1. joint count ([`CommandRejection::WrongDof`]);
/// 2. every `q`, `q̇`, `q̈` finite ([`CommandRejection::NonFinite`]);
/// 3. position, then velocity, then acceleration limits, each over all joints;
/// 4. the sequence number: strictly increasing, a repeat is a duplicate, a smaller one out
///    of order — for the commander's whole life (see [`CommandValidator::reset_sequence`]).
///
/// [`CommandValidator::check`] does not change the validator; [`CommandValidator::accept`]
/// records the sequence of a command the process took (a rejected command — by these checks
/// or by a rule of the process's own after them — does not advance the sequence).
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

    /// The sequence of the last accepted command since the last reset.
    pub fn last_sequence(&self) -> Option<u64> {
        self.last_sequence
    }

    /// Forgets the last sequence number: the next command starts a new stream. Call it only
    /// when a commander left or died (its publisher dropped or found dead): the rule holds
    /// for a commander's whole life, a pause (stale commands) does not reset it.
    pub fn reset_sequence(&mut self) {
        self.last_sequence = None;
    }

    /// Checks one command without recording it.
    pub fn check(&self, cmd: &JointCommand) -> Result<(), CommandRejection> {
        let b = &self.bounds;
        let n = b.dof();
        if cmd.dof as usize != n {
            return Err(CommandRejection::WrongDof);
        }
        let (q, qd, qdd) = (cmd.q(), cmd.qd(), cmd.qdd());
        if q.iter().chain(qd).chain(qdd).any(|x| !x.is_finite()) {
            return Err(CommandRejection::NonFinite);
        }
        let slack = |limit: f64| LIMIT_SLACK * limit.abs().max(1.0);
        if (0..n).any(|j| {
            q[j] < b.position_min[j] - slack(b.position_min[j])
                || q[j] > b.position_max[j] + slack(b.position_max[j])
        }) {
            return Err(CommandRejection::PositionLimit);
        }
        if (0..n).any(|j| qd[j].abs() > b.velocity_max[j] + slack(b.velocity_max[j])) {
            return Err(CommandRejection::VelocityLimit);
        }
        if (0..n).any(|j| qdd[j].abs() > b.acceleration_max[j] + slack(b.acceleration_max[j])) {
            return Err(CommandRejection::AccelerationLimit);
        }
        match self.last_sequence {
            Some(last) if cmd.sequence == last => Err(CommandRejection::DuplicateSequence),
            Some(last) if cmd.sequence < last => Err(CommandRejection::OutOfOrderSequence),
            _ => Ok(()),
        }
    }

    /// Records that the process took `cmd` (after [`CommandValidator::check`] passed and
    /// any rules of its own).
    pub fn accept(&mut self, cmd: &JointCommand) {
        self.last_sequence = Some(cmd.sequence);
    }

    /// [`CommandValidator::check`], and [`CommandValidator::accept`] if it passed.
    pub fn admit(&mut self, cmd: &JointCommand) -> Result<(), CommandRejection> {
        self.check(cmd)?;
        self.accept(cmd);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::LimitSettings;

    fn validator() -> CommandValidator {
        let model = edm_model::builtin::resolve("table2_three_link")
            .unwrap()
            .model;
        let settings = LimitSettings {
            default_acceleration_max: Some(50.0),
            ..LimitSettings::default()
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
        assert_eq!(v.admit(&cmd(1, z, z, z)), Ok(()));
        assert_eq!(
            v.admit(&cmd(1, z, z, z)),
            Err(CommandRejection::DuplicateSequence)
        );
        assert_eq!(
            v.admit(&cmd(0, z, z, z)),
            Err(CommandRejection::OutOfOrderSequence)
        );
        assert_eq!(
            v.admit(&cmd(2, [4.0, 0.0, 0.0], z, z)),
            Err(CommandRejection::PositionLimit)
        );
        assert_eq!(
            v.admit(&cmd(2, z, [0.0, 6.0, 0.0], z)),
            Err(CommandRejection::VelocityLimit)
        );
        assert_eq!(
            v.admit(&cmd(2, z, z, [0.0, 0.0, -60.0])),
            Err(CommandRejection::AccelerationLimit)
        );
        assert_eq!(
            v.admit(&cmd(2, [f64::NAN, 0.0, 0.0], z, z)),
            Err(CommandRejection::NonFinite)
        );
        assert_eq!(
            v.admit(&cmd(2, z, [0.0, f64::INFINITY, 0.0], z)),
            Err(CommandRejection::NonFinite)
        );
        let short = JointCommand::new(2, 0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap();
        assert_eq!(v.admit(&short), Err(CommandRejection::WrongDof));
        // Rejections did not advance the sequence; exactly at the limits passes (the model's
        // position limit is written 3.14159 rad in configs/models/table2_three_link.toml).
        #[allow(clippy::approx_constant)]
        let position_limit = 3.14159;
        assert_eq!(
            v.admit(&cmd(
                2,
                [position_limit, 0.0, 0.0],
                [5.0, 0.0, 0.0],
                [50.0, 0.0, 0.0]
            )),
            Ok(())
        );
        v.reset_sequence();
        assert_eq!(v.admit(&cmd(0, z, z, z)), Ok(()));
    }

    #[test]
    fn the_first_failing_check_names_the_reason() {
        let mut v = validator();
        let z = [0.0; 3];
        assert_eq!(v.admit(&cmd(5, z, z, z)), Ok(()));
        // Out of order *and* beyond every limit: the limits are checked first, position
        // first of them.
        let all_bad = cmd(1, [4.0, 0.0, 0.0], [6.0, 0.0, 0.0], [60.0, 0.0, 0.0]);
        assert_eq!(v.check(&all_bad), Err(CommandRejection::PositionLimit));
        let fast_and_hard = cmd(1, z, [6.0, 0.0, 0.0], [60.0, 0.0, 0.0]);
        assert_eq!(
            v.check(&fast_and_hard),
            Err(CommandRejection::VelocityLimit)
        );
        // Non-finite beats the limits, the joint count beats everything.
        let nan_and_far = cmd(1, [4.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0], z);
        assert_eq!(v.check(&nan_and_far), Err(CommandRejection::NonFinite));
        let short = JointCommand::new(1, 0, &[f64::NAN; 2], &[0.0; 2], &[0.0; 2]).unwrap();
        assert_eq!(v.check(&short), Err(CommandRejection::WrongDof));
    }

    #[test]
    fn check_alone_does_not_advance_the_sequence() {
        let mut v = validator();
        let z = [0.0; 3];
        assert_eq!(v.check(&cmd(3, z, z, z)), Ok(()));
        assert_eq!(v.last_sequence(), None);
        // Taken by the process: now 3 is a duplicate and 2 out of order.
        v.accept(&cmd(3, z, z, z));
        assert_eq!(v.last_sequence(), Some(3));
        assert_eq!(
            v.check(&cmd(3, z, z, z)),
            Err(CommandRejection::DuplicateSequence)
        );
        assert_eq!(
            v.check(&cmd(2, z, z, z)),
            Err(CommandRejection::OutOfOrderSequence)
        );
    }

    #[test]
    fn settings_turn_checks_off_and_fill_missing_limits() {
        let model = edm_model::builtin::resolve("table2_three_link")
            .unwrap()
            .model;
        let off = LimitSettings {
            check_position: false,
            check_velocity: false,
            check_acceleration: false,
            ..LimitSettings::default()
        };
        let b = JointBounds::new(&model, &off);
        assert!(b.position_min.iter().all(|v| *v == f64::NEG_INFINITY));
        assert!(b.velocity_max.iter().all(|v| *v == f64::INFINITY));
        let v = CommandValidator::new(b);
        let wild = cmd(0, [100.0; 3], [100.0; 3], [1e6; 3]);
        assert_eq!(v.check(&wild), Ok(()));
        // The model's own limits win over the defaults (5 rad/s, 50 rad/s² in the file).
        let defaults = LimitSettings {
            default_velocity_max: Some(1.0),
            default_acceleration_max: Some(1.0),
            ..LimitSettings::default()
        };
        let b = JointBounds::new(&model, &defaults);
        assert_eq!(b.velocity_max, [5.0; 3]);
        assert_eq!(b.acceleration_max, [50.0; 3]);
    }
}
