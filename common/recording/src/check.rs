//! The replay check: the recorded joint commands (and wheel telemetry) through
//! [`DisturbanceCycle`] in process, with the recorded model and configuration, every output
//! compared bit for bit with what the service published.
//!
//! Each recorded wheel command is one cycle of the service (the service publishes one per
//! cycle, stamped with the cycle's time and numbered), so the replay steps at exactly those
//! times. Into the cycle stamped `t` go the commands not yet offered whose sequence is at
//! most the one that wheel command was computed from, and the telemetry the wheel command
//! says its cycle took (`telemetry_stamp_ns`; none when 0): the check does not guess which
//! telemetry had arrived. The service's start time is its `service_started` event's stamp.
//! Compared: every field of every wheel command except its `cycle` number; every field of
//! every report except `compute_stamp_ns` and `compute_time_ns` (wall-clock measurements of
//! the computation, not results).
//!
//! A recorder may miss samples of the latest-value topics (it counts them). Reports depend
//! on the command and the model only and are compared whenever recorded; a wheel command
//! right after missed inputs (a cycle, seen as a gap in the wheel commands' `cycle`, or the
//! telemetry a cycle took) cannot be reproduced and is counted in
//! [`CheckReport::cycles_not_compared`] until the next recorded telemetry re-seeds the wheel
//! state.

use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_model::Model;
use edm_msgs::describe::MessageDesc;
use edm_msgs::{
    DisturbanceReport, Event, EventCode, JointCommand, Source, Topic, WheelCommand, WheelTelemetry,
};

use crate::RecordingError;
use crate::codec::{bytes_of, describe, json_key};
use crate::reader::Recording;

/// Report fields that measure the computation's wall-clock time: not compared.
pub const UNCOMPARED_REPORT_FIELDS: [&str; 2] = ["compute_stamp_ns", "compute_time_ns"];
/// Wheel-command fields not compared: the cycle number (the replay does not run the cycles
/// the recorder missed, so its count falls behind; gaps are what the check reads it for).
pub const UNCOMPARED_WHEEL_FIELDS: [&str; 1] = ["cycle"];

/// Why the check could not run (a difference is an outcome, not an error).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("building the disturbance cycle")]
    Cycle(#[source] edm_disturbance::cycle::CycleError),
    #[error(
        "the recording has no service_started event of edm-disturbance: start the recorder \
         before the service (or within its event history) so the whole run is recorded"
    )]
    NoStart,
    #[error("the recording has no wheel commands: nothing to check")]
    NoCycles,
}

/// The first output where replay and recording differ.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// `disturbance_report` or `wheel_command`.
    pub topic: &'static str,
    /// The joint-command sequence the output was computed from.
    pub sequence: u64,
    /// The cycle (index of the recorded wheel command, from 0).
    pub cycle: u64,
    /// The field (recording key) and element, e.g. `z2_rad_rad_or_rad_m[0][2]`; empty when
    /// a whole output is missing on one side.
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} of command sequence {} (cycle {}): {} recorded {}, replayed {}",
            self.topic, self.sequence, self.cycle, self.field, self.recorded, self.replayed
        )
    }
}

/// What the check found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// Cycles replayed (= recorded wheel commands).
    pub cycles: u64,
    /// Reports compared equal.
    pub reports_compared: u64,
    /// Reports the replay computed that the recording does not have (missed by the recorder).
    pub reports_not_recorded: u64,
    /// Joint commands offered to the cycle.
    pub commands_offered: u64,
    /// Cycles whose wheel command was not compared: the recorder missed an input of the
    /// service (a telemetry sample, a cycle) just before, so the replay's wheel state is not
    /// the service's until telemetry re-seeds it. Reports are always compared (they depend
    /// on the command and the model only).
    pub cycles_not_compared: u64,
    /// Recorded reports the replay did not compute: their cycle was missed by the recorder,
    /// so the replay offered their command together with a newer one in the next recorded
    /// cycle (and, like the service, computed only the newest).
    pub reports_not_replayed: u64,
    /// The first difference, if any.
    pub difference: Option<Difference>,
}

/// Runs the check of `recording` with `model` and `config`.
pub fn check(
    recording: &Recording,
    model: Model,
    config: &ServiceConfig,
) -> Result<CheckReport, CheckError> {
    let commands = recording.typed::<JointCommand>()?;
    let wheels = recording.typed::<WheelCommand>()?;
    let telemetry = recording.typed::<WheelTelemetry>()?;
    let reports = recording.typed::<DisturbanceReport>()?;
    let started = recording
        .typed::<Event>()?
        .iter()
        .find(|e| {
            e.value.code == EventCode::ServiceStarted.code()
                && e.value.source == Source::Disturbance.code()
        })
        .map(|e| e.value.stamp_ns)
        .ok_or(CheckError::NoStart)?;
    if wheels.is_empty() {
        return Err(CheckError::NoCycles);
    }
    let report_desc = describe::<DisturbanceReport>();
    let wheel_desc = describe::<WheelCommand>();
    let mut recorded_reports: std::collections::BTreeMap<u64, (DisturbanceReport, bool)> = reports
        .iter()
        .rev()
        .map(|r| (r.value.command_sequence, (r.value, false)))
        .collect();

    let mut cycle = DisturbanceCycle::new(model, config, started).map_err(CheckError::Cycle)?;
    let mut out = CheckReport {
        cycles: 0,
        reports_compared: 0,
        reports_not_recorded: 0,
        commands_offered: 0,
        cycles_not_compared: 0,
        reports_not_replayed: 0,
        difference: None,
    };
    // Every telemetry sample by its stamp: each wheel command names the one its cycle took.
    let telemetry: std::collections::HashMap<u64, WheelTelemetry> = telemetry
        .iter()
        .rev()
        .map(|t| (t.value.stamp_ns, t.value))
        .collect();
    let mut ci = 0;
    let mut previous_cycle: u64 = 0;
    let mut superseded = std::collections::BTreeSet::new();
    // Wheel outputs are compared while the replay's wheel state is known to follow the
    // service's: from the start, and again after a cycle that took recorded telemetry
    // right after a recorded cycle.
    let mut in_step = true;
    for (k, w) in wheels.iter().enumerate() {
        let recorded = &w.value;
        let t0 = recorded.compute_stamp_ns;
        // The service numbers its cycles: a gap is a cycle the recorder missed (its
        // commands, telemetry and integration step are unknown).
        let missed = recorded.cycle != previous_cycle.wrapping_add(1);
        previous_cycle = recorded.cycle;
        let first = ci;
        while ci < commands.len() && commands[ci].value.sequence <= recorded.command_sequence {
            cycle.offer_command(&commands[ci].value, t0);
            ci += 1;
        }
        out.commands_offered += (ci - first) as u64;
        if missed && ci > first + 1 {
            superseded.extend(commands[first..ci - 1].iter().map(|c| c.value.sequence));
        }
        if missed {
            in_step = false;
        }
        if recorded.telemetry_stamp_ns != 0 {
            match telemetry.get(&recorded.telemetry_stamp_ns) {
                Some(t) => {
                    cycle.offer_telemetry(t);
                    if !missed {
                        in_step = true;
                    }
                }
                // The cycle took telemetry the recorder missed.
                None => in_step = false,
            }
        }
        let outcome = cycle.step(t0);
        out.cycles += 1;
        if outcome.report_fresh {
            let replayed = *cycle.report();
            match recorded_reports.get_mut(&replayed.command_sequence) {
                None => out.reports_not_recorded += 1,
                Some((r, seen)) => {
                    *seen = true;
                    if let Some((field, a, b)) =
                        first_field_difference(&report_desc, bytes_of(r), bytes_of(&replayed))
                    {
                        out.difference = Some(Difference {
                            topic: Topic::DisturbanceReport.suffix(),
                            sequence: replayed.command_sequence,
                            cycle: k as u64,
                            field,
                            recorded: a,
                            replayed: b,
                        });
                        return Ok(out);
                    }
                    out.reports_compared += 1;
                }
            }
        }
        if !in_step {
            out.cycles_not_compared += 1;
            cycle.clear_events();
            continue;
        }
        if let Some((field, a, b)) = first_field_difference(
            &wheel_desc,
            bytes_of(recorded),
            bytes_of(cycle.wheel_command()),
        ) {
            out.difference = Some(Difference {
                topic: Topic::WheelCommand.suffix(),
                sequence: recorded.command_sequence,
                cycle: k as u64,
                field,
                recorded: a,
                replayed: b,
            });
            return Ok(out);
        }
        cycle.clear_events();
    }
    // A report the service published that the replay never computed (and could have).
    let unseen = || recorded_reports.iter().filter(|(_, (_, seen))| !seen);
    out.reports_not_replayed = unseen().filter(|(s, _)| superseded.contains(*s)).count() as u64;
    if let Some((seq, _)) = unseen().find(|(s, _)| !superseded.contains(*s)) {
        out.difference = Some(Difference {
            topic: Topic::DisturbanceReport.suffix(),
            sequence: *seq,
            cycle: out.cycles,
            field: String::new(),
            recorded: "a report".to_owned(),
            replayed: "none".to_owned(),
        });
    }
    Ok(out)
}

/// The first element whose bits differ: (key with indices, recorded, replayed).
fn first_field_difference(
    desc: &MessageDesc,
    recorded: &[u8],
    replayed: &[u8],
) -> Option<(String, String, String)> {
    for f in &desc.fields {
        if desc.name == "DisturbanceReport" && UNCOMPARED_REPORT_FIELDS.contains(&f.name)
            || desc.name == "WheelCommand" && UNCOMPARED_WHEEL_FIELDS.contains(&f.name)
        {
            continue;
        }
        let a = &recorded[f.offset..f.offset + f.size];
        let b = &replayed[f.offset..f.offset + f.size];
        if a == b {
            continue;
        }
        let width = f.element.size();
        let index = (0..f.elements())
            .find(|&i| a[i * width..(i + 1) * width] != b[i * width..(i + 1) * width])?;
        let mut key = json_key(f);
        let mut rest = index;
        let mut strides: Vec<usize> = Vec::new();
        let mut s = 1;
        for &n in f.shape.iter().rev() {
            strides.push(s);
            s *= n;
        }
        strides.reverse();
        for stride in strides {
            key.push_str(&format!("[{}]", rest / stride));
            rest %= stride;
        }
        let show =
            |bytes: &[u8]| element_text(f.element, &bytes[index * width..(index + 1) * width]);
        return Some((key, show(a), show(b)));
    }
    None
}

fn element_text(s: edm_msgs::describe::Scalar, b: &[u8]) -> String {
    use edm_msgs::describe::Scalar;
    let mut w = [0u8; 8];
    w[..b.len()].copy_from_slice(b);
    let bits = u64::from_le_bytes(w);
    match s {
        Scalar::F64 => format!("{:?} (bits {bits:#018x})", f64::from_bits(bits)),
        Scalar::I64 => format!("{}", bits as i64),
        _ => format!("{bits}"),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_differing_element_is_named_with_its_indices() {
        let desc = describe::<DisturbanceReport>();
        let a = DisturbanceReport::ZERO;
        let mut b = a;
        b.z2[1][2] = 0.5;
        b.compute_time_ns = 9; // not compared
        let (field, ra, rb) = first_field_difference(&desc, bytes_of(&a), bytes_of(&b)).unwrap();
        assert_eq!(field, "z2_rad_rad_or_rad_m[1][2]");
        assert!(ra.starts_with("0.0") && rb.starts_with("0.5"), "{ra} {rb}");
        b.z2[1][2] = 0.0;
        assert!(first_field_difference(&desc, bytes_of(&a), bytes_of(&b)).is_none());
        // -0.0 == 0.0 numerically, but not bit for bit.
        b.sigma_max = -0.0;
        let (field, _, _) = first_field_difference(&desc, bytes_of(&a), bytes_of(&b)).unwrap();
        assert_eq!(field, "sigma_max_rad_rad");
    }
}
