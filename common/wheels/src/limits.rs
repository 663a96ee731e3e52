//! Per-wheel limits, applied in a fixed, documented order (as Basilisk does, but reported):
//! 1. **torque**: `|u| ≤ u_max`;
//! 2. **minimum torque**: `|u| < u_min` is not executed (`u = 0`);
//! 3. **power**: the motor's mechanical power `u·Ω ≤ P_max` (only when it speeds the rotor up;
//!    braking is not limited);
//! 4. **speed**: at `|Ω| ≥ Ω_max` no torque that would speed the rotor up further.
//!
//! Each step sees the result of the previous one; every limit that changed the value is
//! reported.

use crate::cluster::WheelSpec;

/// Which limits changed a wheel's torque (bit set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitFlags(pub u8);

impl LimitFlags {
    pub const NONE: LimitFlags = LimitFlags(0);
    pub const TORQUE: LimitFlags = LimitFlags(1);
    pub const MINIMUM_TORQUE: LimitFlags = LimitFlags(2);
    pub const POWER: LimitFlags = LimitFlags(4);
    pub const SPEED: LimitFlags = LimitFlags(8);

    pub fn contains(self, other: LimitFlags) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    fn insert(&mut self, other: LimitFlags) {
        self.0 |= other.0;
    }
    /// Names of the limits that acted, in application order.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        [
            (LimitFlags::TORQUE, "torque"),
            (LimitFlags::MINIMUM_TORQUE, "minimum_torque"),
            (LimitFlags::POWER, "power"),
            (LimitFlags::SPEED, "speed"),
        ]
        .into_iter()
        .filter(move |(f, _)| self.contains(*f))
        .map(|(_, n)| n)
    }
}

/// Applies the limits to one wheel: `commanded` torque (N·m), rotor `speed` (rad/s).
/// Returns the applied torque and the limits that acted.
pub fn limit_wheel(spec: &WheelSpec, commanded: f64, speed: f64) -> (f64, LimitFlags) {
    let mut flags = LimitFlags::NONE;
    let mut u = commanded;
    if u.abs() > spec.torque_max {
        u = spec.torque_max.copysign(u);
        flags.insert(LimitFlags::TORQUE);
    }
    if u != 0.0 && u.abs() < spec.torque_min {
        u = 0.0;
        flags.insert(LimitFlags::MINIMUM_TORQUE);
    }
    if u * speed > spec.power_max {
        u = (spec.power_max / speed.abs()).copysign(u);
        flags.insert(LimitFlags::POWER);
    }
    if speed.abs() >= spec.speed_max && u * speed > 0.0 {
        u = 0.0;
        flags.insert(LimitFlags::SPEED);
    }
    (u, flags)
}

/// Applies [`limit_wheel`] to every wheel of a cluster. All slices have one entry per wheel.
pub fn apply_limits(
    specs: &[WheelSpec],
    commanded: &[f64],
    speeds: &[f64],
    applied: &mut [f64],
    flags: &mut [LimitFlags],
) {
    for (k, spec) in specs.iter().enumerate() {
        let (u, f) = limit_wheel(spec, commanded[k], speeds[k]);
        applied[k] = u;
        flags[k] = f;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn spec() -> WheelSpec {
        WheelSpec {
            name: "w".into(),
            axis_b: Vector3::x(),
            rotor_inertia: 0.01,
            torque_max: 0.2,
            torque_min: 0.001,
            power_max: 10.0,
            speed_max: 500.0,
        }
    }

    #[test]
    fn each_limit_acts_and_is_named() {
        let s = spec();
        assert_eq!(limit_wheel(&s, 0.1, 0.0), (0.1, LimitFlags::NONE));
        assert_eq!(limit_wheel(&s, -0.5, 0.0), (-0.2, LimitFlags::TORQUE));
        assert_eq!(
            limit_wheel(&s, 0.0005, 0.0),
            (0.0, LimitFlags::MINIMUM_TORQUE)
        );
        // 0.2 N·m at 100 rad/s is 20 W > 10 W: 0.1 N·m.
        let (u, f) = limit_wheel(&s, 0.2, 100.0);
        assert!((u - 0.1).abs() < 1e-15 && f == LimitFlags::POWER);
        // Braking is never power-limited.
        assert_eq!(limit_wheel(&s, -0.2, 100.0), (-0.2, LimitFlags::NONE));
        // At the speed limit, no further spin-up; braking still allowed.
        let (u, f) = limit_wheel(&s, 0.01, 500.0);
        assert_eq!(u, 0.0);
        assert!(f.contains(LimitFlags::SPEED));
        assert_eq!(limit_wheel(&s, -0.01, 500.0), (-0.01, LimitFlags::NONE));
    }

    #[test]
    fn limits_compose_in_order() {
        // Torque-limited first, then power-limited: both reported.
        let (u, f) = limit_wheel(&spec(), 1.0, 80.0);
        assert!((u - 0.125).abs() < 1e-15);
        assert!(f.contains(LimitFlags::TORQUE) && f.contains(LimitFlags::POWER));
        assert_eq!(f.names().collect::<Vec<_>>(), ["torque", "power"]);
    }
}
