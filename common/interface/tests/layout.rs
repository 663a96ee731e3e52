//! The descriptions against the Rust layouts, field by field, by an independent method:
//! field addresses by pointer arithmetic on a value (not `offset_of!`), sizes with
//! `size_of_val`, and the field list typed here a second time.

use core::mem::{align_of, size_of, size_of_val};

use edm_ipc::ZeroCopySend;
use edm_msgs::*;

macro_rules! check {
    ($doc:expr, $t:ident { $($f:ident),+ $(,)? }) => {{
        let value = $t::ZERO;
        let base = &value as *const $t as usize;
        let expected: Vec<(&str, usize, usize)> = vec![$((
            stringify!($f),
            &value.$f as *const _ as usize - base,
            size_of_val(&value.$f),
        )),+];
        let m = $doc
            .messages
            .iter()
            .find(|m| m.name == stringify!($t))
            .unwrap_or_else(|| panic!("{} is not described", stringify!($t)));
        let described: Vec<(&str, usize, usize)> = m
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.offset as usize, f.size as usize))
            .collect();
        assert_eq!(described, expected, "{}", stringify!($t));
        assert_eq!(m.size as usize, size_of::<$t>(), "{}", stringify!($t));
        assert_eq!(m.align as usize, align_of::<$t>(), "{}", stringify!($t));
        // SAFETY: type_name only returns the literal of the `#[type_name]` attribute.
        assert_eq!(m.type_name, unsafe { <$t as ZeroCopySend>::type_name() });
        // Every byte is covered exactly once.
        let mut covered = vec![0u8; size_of::<$t>()];
        for f in &m.fields {
            let elem: u64 = match f.element.as_str() {
                "u8" => 1, "u16" => 2, "u32" => 4, "u64" | "i64" | "f64" => 8,
                other => panic!("unknown element {other}"),
            };
            assert_eq!(f.size, elem * f.shape.iter().product::<u64>(), "{}.{}", m.name, f.name);
            for b in &mut covered[f.offset as usize..(f.offset + f.size) as usize] {
                *b += 1;
            }
        }
        assert!(covered.iter().all(|&n| n == 1), "{}: bytes not covered exactly once", m.name);
    }};
}

#[test]
fn descriptions_match_the_rust_layouts_field_by_field() {
    let doc = edm_interface::interface().unwrap();
    check!(
        doc,
        JointCommand {
            sequence,
            stamp_ns,
            dof,
            reserved,
            q,
            qd,
            qdd
        }
    );
    check!(
        doc,
        DisturbanceReport {
            command_sequence,
            command_stamp_ns,
            compute_stamp_ns,
            compute_time_ns,
            dof,
            rank,
            nullity,
            output_mode,
            reserved,
            z2,
            singular_values,
            sigma_max,
            null_basis,
            omega_b_rad_s,
            wheel_momentum_b_nms,
            wheel_torque_b_nm,
        }
    );
    check!(
        doc,
        WheelCommand {
            command_sequence,
            command_stamp_ns,
            compute_stamp_ns,
            cycle,
            telemetry_stamp_ns,
            wheel_count,
            output_mode,
            reserved,
            torque_b_nm,
            commanded_nm,
            applied_nm,
            limit_flags,
            momentum_nms,
            speed_rad_s,
        }
    );
    check!(
        doc,
        SaturationWarning {
            stamp_ns,
            margin,
            time_to_saturation_s,
            severity,
            kind,
            wheel,
            reserved
        }
    );
    check!(
        doc,
        Event {
            stamp_ns,
            sequence,
            value,
            code,
            severity,
            detail,
            source,
            reserved
        }
    );
    check!(
        doc,
        Health {
            stamp_ns,
            cycles,
            period_ns,
            last_exec_ns,
            max_exec_ns,
            cycle_slips,
            commands_accepted,
            rejected_by_reason,
            stale_cycles,
            stale_events,
            commands_failed,
            peers_seen,
            peers_connected,
            pid,
            output_mode,
            reserved,
        }
    );
    check!(
        doc,
        SimState {
            stamp_ns,
            step,
            commands_accepted,
            command_sequence,
            sim_time_s,
            lag_ns,
            attitude_wxyz,
            position_n_m,
            velocity_b_m_s,
            omega_b_rad_s,
            dof,
            wheel_count,
            q,
            qd,
            wheel_speed_rad_s,
            wheel_momentum_nms,
            fuel_rotational_kg,
            fuel_translational_kg,
            linear_momentum_n,
            angular_momentum_n,
            kinetic_energy_j,
        }
    );
    check!(
        doc,
        WheelTelemetry {
            stamp_ns,
            wheel_count,
            reserved,
            speed_rad_s,
            momentum_nms
        }
    );
    check!(
        doc,
        ModelInfoResponse {
            period_ns,
            pid,
            dof,
            wheel_count,
            reserved,
            model_name,
            joint_names,
            position_min,
            position_max,
            velocity_max,
            acceleration_max,
            wheel_cluster,
            wheel_names,
            wheel_axis_b,
            wheel_rotor_inertia_kg_m2,
            wheel_torque_max_nm,
            wheel_torque_min_nm,
            wheel_power_max_w,
            wheel_speed_max_rad_s,
        }
    );
    check!(
        doc,
        PlanRequest {
            request_id,
            duration_s,
            stream_rate_hz,
            dof,
            method,
            profile,
            base,
            goal_kind,
            stream,
            ee_dims,
            ee_axes,
            duration_auto,
            action,
            reserved,
            from,
            to,
            goal_ee_n_m,
            ee_frame,
        }
    );
    check!(
        doc,
        PlanResponse {
            request_id,
            stream_first_sequence,
            sample_period_ns,
            duration_s,
            rotational_disturbance_rad,
            peak_omega_rad_s,
            peak_wheel_torque_nm,
            peak_wheel_momentum_nms,
            path_length_rad,
            ee_error_m,
            residual_rad,
            peak_joint_speed,
            peak_joint_acceleration,
            sample_count,
            waypoint_count,
            dof,
            limit_excess_count,
            status,
            streaming,
            segments,
            ee_axes,
            duration_auto,
            reserved,
            final_q,
            goal_ee_n_m,
            waypoint_t_s,
            waypoints,
            note,
        }
    );
    // ModelInfoRequest has no ZERO constant.
    let m = doc
        .messages
        .iter()
        .find(|m| m.name == "ModelInfoRequest")
        .unwrap();
    assert_eq!(m.size as usize, size_of::<ModelInfoRequest>());
    assert_eq!(m.fields.len(), 1);
    assert_eq!(doc.messages.len(), 12);
}

#[test]
fn element_types_read_the_bytes_back() {
    // Decoding a message's bytes with only the description (offset, element, shape) gives
    // the values the Rust fields hold.
    let mut c = WheelCommand::ZERO;
    c.command_sequence = 0x0102_0304_0506_0708;
    c.wheel_count = 4;
    c.limit_flags[3] = 9;
    c.applied_nm[2] = -1.25;
    let doc = edm_interface::interface().unwrap();
    let m = doc
        .messages
        .iter()
        .find(|m| m.name == "WheelCommand")
        .unwrap();
    // SAFETY: WheelCommand is repr(C) plain old data without padding (checked above).
    let bytes = unsafe {
        core::slice::from_raw_parts(
            &c as *const WheelCommand as *const u8,
            size_of::<WheelCommand>(),
        )
    };
    let at = |name: &str, index: u64| {
        let f = m.fields.iter().find(|f| f.name == name).unwrap();
        let elem = f.size / f.shape.iter().product::<u64>().max(1);
        let start = (f.offset + index * elem) as usize;
        bytes[start..start + elem as usize].to_vec()
    };
    let u64_at = |b: Vec<u8>| u64::from_le_bytes(b.try_into().unwrap());
    assert_eq!(u64_at(at("command_sequence", 0)), c.command_sequence);
    assert_eq!(at("wheel_count", 0), 4u32.to_le_bytes());
    assert_eq!(at("limit_flags", 3), [9]);
    assert_eq!(f64::from_bits(u64_at(at("applied_nm", 2))), -1.25);
}
