//! The integer codes of the pipeline, declared once, with checked conversions: what a
//! message carries as an integer and what the libraries name in Rust are the same enum.
//!
//! This crate has no IPC and no maths: `edm-wheels` (the limits and the saturation monitor)
//! and `edm-msgs` (the wire, which re-exports everything here as `edm_msgs::codes`) both use
//! it, so a limit kind or a severity has one definition and one wire code.
//!
//! Each enum has `ALL` (code order), `code()`, `from_code()` (a peer's integer is never
//! trusted to be a valid variant), `name()` (stable snake_case for logs and JSON, also what
//! `serde` writes). The planner's codes are in [`plan`].

macro_rules! code_enum {
    ($(#[$doc:meta])* $name:ident: $repr:ty { $($(#[$vdoc:meta])* $variant:ident = $value:expr => $text:expr),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $name {
            $($(#[$vdoc])* $variant = $value),+
        }
        impl $name {
            /// Every value, in code order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// The wire code.
            pub fn code(self) -> $repr {
                self as $repr
            }
            /// The value for a wire code, if it is one.
            pub fn from_code(code: $repr) -> Option<$name> {
                match code {
                    $($value => Some($name::$variant),)+
                    _ => None,
                }
            }
            /// A stable snake_case name (for logs and JSON).
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }
        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }
    };
}

code_enum! {
    /// How serious a warning or event is (F´-style). For a wheel's saturation monitor:
    /// `Info` is nominal (a warning that clears), then caution, warning, saturated.
    Severity: u8 {
        Info = 0 => "info",
        Caution = 1 => "caution",
        Warning = 2 => "warning",
        /// For wheels: at the limit.
        Saturated = 3 => "saturated",
        /// Something failed.
        Fatal = 4 => "fatal",
    }
}

code_enum! {
    /// Which reaction-wheel limit a value concerns: the kinds the saturation monitor
    /// watches ([`LimitKind::MONITORED`], the wire code of a saturation warning) and the
    /// limits that act on a torque command ([`LimitKind::APPLIED`], the bits of a wheel
    /// command's `limit_flags`, [`LimitKind::flag_bit`]).
    LimitKind: u8 {
        /// `|u| ≤ u_max` (N·m).
        Torque = 0 => "torque",
        /// `|h| ≤ J Ω_max` (N·m·s): the speed limit seen as momentum (monitored only).
        Momentum = 1 => "momentum",
        /// `|Ω| ≤ Ω_max` (rad/s).
        Speed = 2 => "speed",
        /// `u Ω ≤ P_max` (W).
        Power = 3 => "power",
        /// `|u| < u_min` is not executed (N·m; acts only, never monitored).
        MinimumTorque = 4 => "minimum_torque",
    }
}

impl LimitKind {
    /// The kinds the saturation monitor computes a usage fraction for, in code order.
    pub const MONITORED: [LimitKind; 4] = [
        LimitKind::Torque,
        LimitKind::Momentum,
        LimitKind::Speed,
        LimitKind::Power,
    ];
    /// The limits that act on a wheel's torque command, in the order they are applied.
    pub const APPLIED: [LimitKind; 4] = [
        LimitKind::Torque,
        LimitKind::MinimumTorque,
        LimitKind::Power,
        LimitKind::Speed,
    ];

    /// The bit of this limit in a wheel command's `limit_flags` (wire values 1, 2, 4, 8 in
    /// application order); 0 for [`LimitKind::Momentum`], which never acts on a command.
    pub const fn flag_bit(self) -> u8 {
        match self {
            LimitKind::Torque => 1,
            LimitKind::MinimumTorque => 2,
            LimitKind::Power => 4,
            LimitKind::Speed => 8,
            LimitKind::Momentum => 0,
        }
    }
}

code_enum! {
    /// Why a joint command was rejected (index into `Health::rejected_by_reason` and the
    /// simulator's counters); also the order in which the checks run (see `edm-command`).
    CommandRejection: u8 {
        NonFinite = 0 => "non_finite",
        WrongDof = 1 => "wrong_dof",
        PositionLimit = 2 => "position_limit",
        VelocityLimit = 3 => "velocity_limit",
        AccelerationLimit = 4 => "acceleration_limit",
        DuplicateSequence = 5 => "duplicate_sequence",
        OutOfOrderSequence = 6 => "out_of_order_sequence",
        /// A prescribed arm cannot jump: the command's position is too far from where the
        /// arm is (simulator).
        Discontinuous = 7 => "discontinuous",
    }
}

/// Number of [`CommandRejection`] reasons.
pub const REJECTION_REASONS: usize = 8;
const _: () = assert!(REJECTION_REASONS == CommandRejection::ALL.len());

code_enum! {
    /// What the service's outputs are based on.
    OutputMode: u8 {
        /// Computed from a fresh, accepted command.
        Feedforward = 0 => "feedforward",
        /// No valid command within the stale timeout: zero feedforward (the documented safe output).
        SafeZero = 1 => "safe_zero",
    }
}

code_enum! {
    /// Which kind of process published an event.
    Source: u8 {
        Unknown = 0 => "unknown",
        Disturbance = 1 => "edm-disturbance",
        Simulator = 2 => "edm-sim",
        Planner = 3 => "edm-planner",
        Client = 4 => "edm",
    }
}

code_enum! {
    /// Events a process reports on its event stream.
    EventCode: u16 {
        ServiceStarted = 0 => "service_started",
        CommandRejected = 1 => "command_rejected",
        CommandsStale = 2 => "commands_stale",
        CommandsResumed = 3 => "commands_resumed",
        PeerDied = 4 => "peer_died",
        CycleSlip = 5 => "cycle_slip",
        ComputeFailed = 6 => "compute_failed",
        ShuttingDown = 7 => "shutting_down",
        DeadNodeCleaned = 8 => "dead_node_cleaned",
        WheelClipped = 9 => "wheel_clipped",
    }
}

mod plan;
pub use plan::{PlanBase, PlanGoal, PlanMethod, PlanProfile, PlanStatus};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_codes_are_refused() {
        for s in Severity::ALL {
            assert_eq!(Severity::from_code(s.code()), Some(*s));
        }
        for r in CommandRejection::ALL {
            assert_eq!(CommandRejection::from_code(r.code()), Some(*r));
        }
        for k in LimitKind::ALL {
            assert_eq!(LimitKind::from_code(k.code()), Some(*k));
        }
        assert_eq!(Severity::from_code(200), None);
        assert_eq!(LimitKind::from_code(5), None);
        assert_eq!(EventCode::from_code(999), None);
        assert_eq!(LimitKind::Power.name(), "power");
    }

    #[test]
    fn the_wire_values_stay() {
        // Written out: these integers are on the wire and in recorded logs.
        let kinds: Vec<(u8, &str)> = LimitKind::ALL
            .iter()
            .map(|k| (k.code(), k.name()))
            .collect();
        assert_eq!(
            kinds,
            [
                (0, "torque"),
                (1, "momentum"),
                (2, "speed"),
                (3, "power"),
                (4, "minimum_torque")
            ]
        );
        let bits: Vec<u8> = LimitKind::APPLIED.iter().map(|k| k.flag_bit()).collect();
        assert_eq!(bits, [1, 2, 4, 8]);
        assert_eq!(LimitKind::Momentum.flag_bit(), 0);
        let sev: Vec<u8> = Severity::ALL.iter().map(|s| s.code()).collect();
        assert_eq!(sev, [0, 1, 2, 3, 4]);
        assert_eq!(CommandRejection::Discontinuous.code(), 7);
        assert_eq!(CommandRejection::OutOfOrderSequence.code(), 6);
    }
}
