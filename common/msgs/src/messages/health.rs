//! Events and health telemetry of the services.

use iceoryx2::prelude::ZeroCopySend;

use crate::codes::REJECTION_REASONS;

/// A severity-tagged event (rejected commands, stale commands, dead peers, slips, …).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::Event::v2")]
pub struct Event {
    pub stamp_ns: u64,
    /// The command sequence concerned, if any.
    pub sequence: u64,
    /// A number that goes with the code (count, seconds, …; see [`crate::EventCode`]).
    pub value: f64,
    /// [`crate::EventCode`] code.
    pub code: u16,
    /// [`crate::Severity`] code.
    pub severity: u8,
    /// A sub-code, e.g. the [`crate::CommandRejection`] reason.
    pub detail: u8,
    /// [`crate::Source`] code: which kind of process published it.
    pub source: u8,
    pub reserved: [u8; 3],
}

impl Event {
    pub const ZERO: Event = Event {
        stamp_ns: 0,
        sequence: 0,
        value: 0.0,
        code: 0,
        severity: 0,
        detail: 0,
        source: 0,
        reserved: [0; 3],
    };
}

/// Health telemetry of a fixed-rate service.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::Health::v2")]
pub struct Health {
    pub stamp_ns: u64,
    /// Cycles run since start.
    pub cycles: u64,
    /// Configured period (ns); 0 in on-command mode.
    pub period_ns: u64,
    /// Execution time of the last cycle (ns).
    pub last_exec_ns: u64,
    /// Largest execution time since start (ns).
    pub max_exec_ns: u64,
    /// Missed periods (timer expirations beyond one per wake-up).
    pub cycle_slips: u64,
    pub commands_accepted: u64,
    /// Indexed by [`crate::CommandRejection`] code.
    pub rejected_by_reason: [u64; 8],
    /// Cycles that found no fresh command within the stale timeout.
    pub stale_cycles: u64,
    /// Times commands went stale (transitions).
    pub stale_events: u64,
    /// Accepted commands whose computation failed (a non-finite result, e.g. rates that
    /// overflow the kernel): the service kept the safe output for them.
    pub commands_failed: u64,
    /// Distinct commanders (publishers) seen since start.
    pub peers_seen: u32,
    /// Commanders connected now.
    pub peers_connected: u32,
    /// Process id of the service.
    pub pid: u32,
    /// [`crate::OutputMode`] code of the last output.
    pub output_mode: u8,
    pub reserved: [u8; 3],
}

impl Health {
    pub const ZERO: Health = Health {
        stamp_ns: 0,
        cycles: 0,
        period_ns: 0,
        last_exec_ns: 0,
        max_exec_ns: 0,
        cycle_slips: 0,
        commands_accepted: 0,
        rejected_by_reason: [0; 8],
        stale_cycles: 0,
        stale_events: 0,
        commands_failed: 0,
        peers_seen: 0,
        peers_connected: 0,
        pid: 0,
        output_mode: 0,
        reserved: [0; 3],
    };
    /// Total rejected commands.
    pub fn rejected(&self) -> u64 {
        self.rejected_by_reason.iter().sum()
    }
}

const _: () = assert!(REJECTION_REASONS <= 8);
