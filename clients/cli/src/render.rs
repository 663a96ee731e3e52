//! Messages as JSON objects and text lines, for `edm monitor` and `edm status`.

use edm_msgs::{
    CommandRejection, DisturbanceReport, Event, EventCode, Health, LimitKind, OutputMode,
    SaturationWarning, Severity, SimState, WheelCommand,
};
use serde_json::{Value, json};

fn severity(code: u8) -> &'static str {
    Severity::from_code(code).map_or("unknown", Severity::name)
}

fn mode(code: u8) -> &'static str {
    OutputMode::from_code(code).map_or("unknown", OutputMode::name)
}

pub(crate) fn report_json(r: &DisturbanceReport) -> Value {
    let n = r.dof as usize;
    json!({
        "topic": "disturbance_report",
        "command_sequence": r.command_sequence,
        "command_stamp_ns": r.command_stamp_ns,
        "compute_stamp_ns": r.compute_stamp_ns,
        "latency_ns": r.compute_stamp_ns.saturating_sub(r.command_stamp_ns),
        "compute_time_ns": r.compute_time_ns,
        "dof": n,
        "output_mode": mode(r.output_mode),
        "z2": (0..3).map(|a| r.z2_row(a).to_vec()).collect::<Vec<_>>(),
        "singular_values": r.singular_values(),
        "sigma_max": r.sigma_max,
        "rank": r.rank,
        "nullity": r.nullity,
        "null_basis": (0..(r.nullity as usize).min(n)).map(|k| r.null_vector(k).to_vec()).collect::<Vec<_>>(),
        "omega_b_rad_s": r.omega_b_rad_s,
        "wheel_momentum_b_nms": r.wheel_momentum_b_nms,
        "wheel_torque_b_nm": r.wheel_torque_b_nm,
    })
}

pub(crate) fn wheel_json(w: &WheelCommand) -> Value {
    let m = (w.wheel_count as usize).min(edm_msgs::MAX_WHEELS);
    json!({
        "topic": "wheel_command",
        "command_sequence": w.command_sequence,
        "compute_stamp_ns": w.compute_stamp_ns,
        "output_mode": mode(w.output_mode),
        "torque_b_nm": w.torque_b_nm,
        "commanded_nm": w.commanded(),
        "applied_nm": w.applied(),
        "limits": w.limit_flags[..m].iter().map(|&f| edm_wheels::LimitFlags(f).names().collect::<Vec<_>>()).collect::<Vec<_>>(),
        "momentum_nms": &w.momentum_nms[..m],
        "speed_rad_s": &w.speed_rad_s[..m],
    })
}

pub(crate) fn warning_json(w: &SaturationWarning) -> Value {
    json!({
        "topic": "saturation_warning",
        "stamp_ns": w.stamp_ns,
        "severity": severity(w.severity),
        "kind": LimitKind::from_code(w.kind).map_or("unknown", LimitKind::name),
        "wheel": w.wheel,
        "margin": w.margin,
        "time_to_saturation_s": if w.time_to_saturation_s.is_finite() { json!(w.time_to_saturation_s) } else { Value::Null },
    })
}

pub(crate) fn event_json(e: &Event) -> Value {
    let code = EventCode::from_code(e.code);
    let detail = match code {
        Some(EventCode::CommandRejected) => {
            CommandRejection::from_code(e.detail).map_or("unknown", CommandRejection::name)
        }
        _ => "",
    };
    json!({
        "topic": "event",
        "source": edm_msgs::Source::from_code(e.source).map_or("unknown", edm_msgs::Source::name),
        "stamp_ns": e.stamp_ns,
        "code": code.map_or("unknown", EventCode::name),
        "severity": severity(e.severity),
        "detail": detail,
        "sequence": e.sequence,
        "value": e.value,
    })
}

pub(crate) fn health_json(h: &Health) -> Value {
    let rejected: serde_json::Map<String, Value> = CommandRejection::ALL
        .iter()
        .map(|r| {
            (
                r.name().to_owned(),
                json!(h.rejected_by_reason[r.code() as usize]),
            )
        })
        .collect();
    json!({
        "topic": "health",
        "stamp_ns": h.stamp_ns,
        "pid": h.pid,
        "cycles": h.cycles,
        "period_ns": h.period_ns,
        "last_exec_ns": h.last_exec_ns,
        "max_exec_ns": h.max_exec_ns,
        "cycle_slips": h.cycle_slips,
        "commands_accepted": h.commands_accepted,
        "commands_rejected": rejected,
        "commands_failed": h.commands_failed,
        "stale_cycles": h.stale_cycles,
        "stale_events": h.stale_events,
        "peers_seen": h.peers_seen,
        "peers_connected": h.peers_connected,
        "output_mode": mode(h.output_mode),
    })
}

pub(crate) fn sim_json(s: &SimState) -> Value {
    json!({
        "topic": "sim_state",
        "sim_time_s": s.sim_time_s,
        "step": s.step,
        "commands_accepted": s.commands_accepted,
        "command_sequence": s.command_sequence,
        "lag_ns": s.lag_ns,
        "attitude_wxyz": s.attitude_wxyz,
        "position_n_m": s.position_n_m,
        "omega_b_rad_s": s.omega_b_rad_s,
        "q": s.q(),
        "wheel_speed_rad_s": &s.wheel_speed_rad_s[..(s.wheel_count as usize).min(edm_msgs::MAX_WHEELS)],
        "fuel_rotational_kg": s.fuel_rotational_kg,
        "fuel_translational_kg": s.fuel_translational_kg,
        "kinetic_energy_j": s.kinetic_energy_j,
    })
}

/// One readable line per message.
pub(crate) fn text_line(v: &Value) -> String {
    let topic = v["topic"].as_str().unwrap_or("?");
    let f = |x: &Value| x.as_f64().map_or("-".into(), |x| format!("{x:.4e}"));
    match topic {
        "disturbance_report" => format!(
            "report   seq {:>8}  σ {}  rank {} nullity {}  ω_b [{}, {}, {}] rad/s  τ_w [{}, {}, {}] N·m  latency {} ns",
            v["command_sequence"],
            v["singular_values"]
                .as_array()
                .map(|a| a.iter().map(f).collect::<Vec<_>>().join(" "))
                .unwrap_or_default(),
            v["rank"],
            v["nullity"],
            f(&v["omega_b_rad_s"][0]),
            f(&v["omega_b_rad_s"][1]),
            f(&v["omega_b_rad_s"][2]),
            f(&v["wheel_torque_b_nm"][0]),
            f(&v["wheel_torque_b_nm"][1]),
            f(&v["wheel_torque_b_nm"][2]),
            v["latency_ns"]
        ),
        "wheel_command" => format!(
            "wheels   seq {:>8}  {}  applied {}  limits {}",
            v["command_sequence"],
            v["output_mode"].as_str().unwrap_or(""),
            v["applied_nm"]
                .as_array()
                .map(|a| a.iter().map(f).collect::<Vec<_>>().join(" "))
                .unwrap_or_default(),
            v["limits"]
        ),
        "saturation_warning" => format!(
            "WARNING  wheel {} {} {}  margin {}  time to saturation {}",
            v["wheel"],
            v["kind"].as_str().unwrap_or(""),
            v["severity"].as_str().unwrap_or(""),
            f(&v["margin"]),
            v["time_to_saturation_s"]
        ),
        "event" => format!(
            "event    {:<15} {} {} {} seq {} value {}",
            v["source"].as_str().unwrap_or(""),
            v["severity"].as_str().unwrap_or(""),
            v["code"].as_str().unwrap_or(""),
            v["detail"].as_str().unwrap_or(""),
            v["sequence"],
            v["value"]
        ),
        "health" => {
            let rejected = v["commands_rejected"]
                .as_object()
                .map(|m| {
                    let total: u64 = m.values().filter_map(Value::as_u64).sum();
                    let nonzero: Vec<String> = m
                        .iter()
                        .filter(|(_, c)| c.as_u64() != Some(0))
                        .map(|(k, c)| format!("{k} {c}"))
                        .collect();
                    if nonzero.is_empty() {
                        total.to_string()
                    } else {
                        format!("{total} ({})", nonzero.join(", "))
                    }
                })
                .unwrap_or_default();
            format!(
                "health   cycles {}  slips {}  exec last {} ns max {} ns  accepted {}  rejected {rejected}  \
                 stale cycles {}  commanders {} now, {} seen  {}",
                v["cycles"],
                v["cycle_slips"],
                v["last_exec_ns"],
                v["max_exec_ns"],
                v["commands_accepted"],
                v["stale_cycles"],
                v["peers_connected"],
                v["peers_seen"],
                v["output_mode"].as_str().unwrap_or("")
            )
        }
        "sim_state" => format!(
            "sim      t {:.3} s  attitude {}  ω_b {}  fuel rot {} trans {} kg",
            v["sim_time_s"].as_f64().unwrap_or(0.0),
            v["attitude_wxyz"],
            v["omega_b_rad_s"],
            f(&v["fuel_rotational_kg"]),
            f(&v["fuel_translational_kg"])
        ),
        _ => v.to_string(),
    }
}
