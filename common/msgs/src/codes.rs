//! Integer codes carried in messages, with checked conversions.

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
    };
}

code_enum! {
    /// How serious a warning or event is (F´-style).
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
    /// Which reaction-wheel limit a value concerns.
    LimitKind: u8 {
        Torque = 0 => "torque",
        Momentum = 1 => "momentum",
        Speed = 2 => "speed",
        Power = 3 => "power",
    }
}

code_enum! {
    /// Why a joint command was rejected (index into [`crate::Health::rejected_by_reason`]).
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

/// Number of [`CommandRejection`] reasons.
pub const REJECTION_REASONS: usize = 8;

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
        assert_eq!(CommandRejection::ALL.len(), REJECTION_REASONS);
        assert_eq!(Severity::from_code(200), None);
        assert_eq!(EventCode::from_code(999), None);
        assert_eq!(LimitKind::Power.name(), "power");
    }
}
