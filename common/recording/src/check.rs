//! The replay check: the recorded joint commands (and wheel telemetry) through
//! [`DisturbanceCycle`] in process, with the recorded model and configuration, every output
//! compared bit for bit with what the service published.
//!
//! Each recorded wheel command is one cycle of the service (the service publishes one per
//! cycle, stamped with the cycle's time), so the replay steps at exactly those times. Into
//! the cycle stamped `t` go the commands not yet offered whose sequence is at most the one
//! that wheel command was computed from, and the newest telemetry stamped before `t` not yet
//! offered (the service reads the latest telemetry at the start of a cycle). The service's
//! start time is its `service_started` event's stamp. Compared: every field of every wheel
//! command; every field of every report except `compute_stamp_ns` and `compute_time_ns`
//! (wall-clock measurements of the computation, not results).
//!
//! A recorder may miss samples of the latest-value topics (it counts them). Reports depend
//! on the command and the model only and are compared whenever recorded; a wheel command
//! right after missed inputs (telemetry, a cycle) cannot be reproduced and is counted in
//! [`CheckReport::cycles_not_compared`] until the next telemetry re-seeds the wheel state.

use edm_disturbance::config::LoopMode;
use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_model::Model;
use edm_msgs::describe::MessageDesc;
use edm_msgs::{
    DisturbanceReport, Event, EventCode, Health, JointCommand, SimState, Source, Topic,
    WheelCommand, WheelTelemetry,
};

use crate::RecordingError;
use crate::codec::{bytes_of, describe, json_key};
use crate::reader::Recording;

/// Report fields that measure the computation's wall-clock time: not compared.
pub const UNCOMPARED_REPORT_FIELDS: [&str; 2] = ["compute_stamp_ns", "compute_time_ns"];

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
    let mut telemetry = recording.typed::<WheelTelemetry>()?;
    telemetry.sort_by_key(|t| t.value.stamp_ns);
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
        difference: None,
    };
    let sim_steps: Vec<(u64, u64)> = recording
        .typed::<SimState>()?
        .iter()
        .map(|s| (s.value.stamp_ns, s.value.step))
        .collect();
    // The loop mode as the service ran it (command-line overrides included): its health
    // says the period, 0 when it computes on command.
    let health_period = recording
        .typed::<Health>()?
        .first()
        .map(|h| h.value.period_ns);
    let period = health_period.unwrap_or(config.loop_settings.period_ns);
    let timer = match health_period {
        Some(p) => p > 0,
        None => config.loop_settings.mode == LoopMode::Timer,
    };
    let (mut ci, mut ti, mut si) = (0, 0, 0);
    let mut previous_t: Option<u64> = None;
    // Wheel outputs are compared while the replay's wheel state is known to follow the
    // service's: from the start, and again after a cycle that took telemetry.
    let mut in_step = true;
    for (k, w) in wheels.iter().enumerate() {
        let recorded = &w.value;
        let t0 = recorded.compute_stamp_ns;
        let mut offered = 0;
        while ci < commands.len() && commands[ci].value.sequence <= recorded.command_sequence {
            cycle.offer_command(&commands[ci].value, t0);
            ci += 1;
            offered += 1;
        }
        out.commands_offered += offered;
        let mut newest = None;
        while ti < telemetry.len() && telemetry[ti].value.stamp_ns < t0 {
            newest = Some(telemetry[ti].value);
            ti += 1;
        }
        // Samples the recorder missed since the previous cycle: simulator steps skipped
        // (their telemetry too), a timer period without a wheel command, or (on-command)
        // more than one command in one cycle (one of its cycles missing).
        let mut missed = match previous_t {
            None => false,
            Some(p) if timer => t0.saturating_sub(p) > period + period / 2,
            Some(_) => offered > 1,
        };
        while si < sim_steps.len() && sim_steps[si].0 < t0 {
            if si > 0 && sim_steps[si].1 > sim_steps[si - 1].1 + 1 {
                missed = true;
            }
            si += 1;
        }
        previous_t = Some(t0);
        if missed {
            in_step = false;
        }
        if let Some(t) = newest {
            cycle.offer_telemetry(&t);
            if !missed {
                in_step = true;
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
    // A report the service published that the replay never computed.
    if let Some((seq, _)) = recorded_reports.iter().find(|(_, (_, seen))| !seen) {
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
        if desc.name == "DisturbanceReport" && UNCOMPARED_REPORT_FIELDS.contains(&f.name) {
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
