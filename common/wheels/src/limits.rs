//! Per-wheel limits, applied in a fixed, documented order (as Basilisk does, but reported):
//! 1. **torque**: `|u| ≤ u_max`;
//! 2. **minimum torque**: `|u| < u_min` is not executed (`u = 0`);
//! 3. **power**: the motor's mechanical power `u·Ω ≤ P_max` (only when it speeds the rotor up;
//!    braking is not limited);
//! 4. **speed**: at `|Ω| ≥ Ω_max` no torque that would speed the rotor up further.
//!
//! Each step sees the result of the previous one; every limit that changed the value is
//! reported.

use edm_codes::LimitKind;

use crate::cluster::WheelSpec;

/// Which limits changed a wheel's torque: a set of [`LimitKind`]s, stored as the bits of a
/// wheel command's `limit_flags` ([`LimitKind::flag_bit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitFlags(pub u8);

impl LimitFlags {
    pub const NONE: LimitFlags = LimitFlags(0);
    pub const TORQUE: LimitFlags = LimitFlags::of(LimitKind::Torque);
    pub const MINIMUM_TORQUE: LimitFlags = LimitFlags::of(LimitKind::MinimumTorque);
    pub const POWER: LimitFlags = LimitFlags::of(LimitKind::Power);
    pub const SPEED: LimitFlags = LimitFlags::of(LimitKind::Speed);

    /// The set holding `kind` alone (empty for a kind that never acts).
    pub const fn of(kind: LimitKind) -> LimitFlags {
        LimitFlags(kind.flag_bit())
    }
    pub fn contains(self, other: LimitFlags) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }
    /// True if the limit `kind` acted.
    pub fn has(self, kind: LimitKind) -> bool {
        self.contains(LimitFlags::of(kind))
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    fn insert(&mut self, kind: LimitKind) {
        self.0 |= kind.flag_bit();
    }
    /// The limits that acted, in application order.
    pub fn kinds(self) -> impl Iterator<Item = LimitKind> {
        LimitKind::APPLIED.into_iter().filter(move |k| self.has(*k))
    }
    /// Names of the limits that acted, in application order.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        self.kinds().map(LimitKind::name)
    }
}

/// Applies the limits to one wheel: `commanded` torque (N·m), rotor `speed` (rad/s).
/// Returns the applied torque and the limits that acted.
pub fn limit_wheel(spec: &WheelSpec, commanded: f64, speed: f64) -> (f64, LimitFlags) {
    let mut flags = LimitFlags::NONE;
    let mut u = commanded;
    if u.abs() > spec.torque_max {
        u = spec.torque_max.copysign(u);
        flags.insert(LimitKind::Torque);
    }
    if u != 0.0 && u.abs() < spec.torque_min {
        u = 0.0;
        flags.insert(LimitKind::MinimumTorque);
    }
    if u * speed > spec.power_max {
        u = (spec.power_max / speed.abs()).copysign(u);
        flags.insert(LimitKind::Power);
    }
    if speed.abs() >= spec.speed_max && u * speed > 0.0 {
        u = 0.0;
        flags.insert(LimitKind::Speed);
    }
    (u, flags)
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
        assert_eq!(f.0, 1 | 4, "the wire bits of torque and power");
        assert!(f.has(LimitKind::Torque) && !f.has(LimitKind::Speed));
        assert!(
            !f.has(LimitKind::Momentum),
            "momentum never acts on a command"
        );
    }
}
