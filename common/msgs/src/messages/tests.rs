//! Layout, naming and round-trip tests of the payload types.

use super::*;
use core::mem::{align_of, size_of};

use iceoryx2::prelude::ZeroCopySend;

/// Copies a value through raw bytes, as shared memory does.
fn through_bytes<T: Copy>(value: &T) -> T {
    let mut bytes = vec![0u8; size_of::<T>()];
    // SAFETY: T is Copy, plain old data (repr(C), numbers only); the buffer has its size
    // and read_unaligned handles the Vec's alignment.
    unsafe {
        core::ptr::copy_nonoverlapping(
            value as *const T as *const u8,
            bytes.as_mut_ptr(),
            bytes.len(),
        );
        core::ptr::read_unaligned(bytes.as_ptr() as *const T)
    }
}

#[test]
fn layouts_are_what_peers_expect() {
    // A change here is a wire-format change: bump the type name's version.
    assert_eq!(size_of::<JointCommand>(), 24 + 3 * 8 * J);
    assert_eq!(
        size_of::<DisturbanceReport>(),
        48 + 8 * (3 * J + 4 + J * J + 9)
    );
    assert_eq!(size_of::<WheelCommand>(), 48 + 24 + 8 * W * 4 + W);
    assert_eq!(size_of::<SaturationWarning>(), 32);
    assert_eq!(size_of::<Event>(), 32);
    assert_eq!(size_of::<Health>(), 8 * 18 + 16);
    assert_eq!(
        size_of::<SimState>(),
        48 + 8 * (4 + 9) + 8 + 8 * (2 * J + 2 * W + 9)
    );
    assert_eq!(size_of::<WheelTelemetry>(), 16 + 16 * W);
    let name = crate::NAME_BYTES;
    assert_eq!(
        size_of::<ModelInfoResponse>(),
        24 + name * (1 + J) + 8 * 4 * J + name * (1 + W) + 8 * (3 + 5) * W
    );
    for align in [
        align_of::<JointCommand>(),
        align_of::<DisturbanceReport>(),
        align_of::<WheelCommand>(),
        align_of::<SaturationWarning>(),
        align_of::<Event>(),
        align_of::<Health>(),
        align_of::<SimState>(),
        align_of::<WheelTelemetry>(),
    ] {
        assert_eq!(align, 8);
    }
}

#[test]
fn type_names_are_versioned() {
    // SAFETY: type_name only returns the literal from the derive.
    let names = unsafe {
        [
            JointCommand::type_name(),
            DisturbanceReport::type_name(),
            WheelCommand::type_name(),
            SaturationWarning::type_name(),
            Event::type_name(),
            Health::type_name(),
            SimState::type_name(),
            WheelTelemetry::type_name(),
        ]
    };
    for n in names {
        let version = n.rsplit("::v").next().and_then(|v| v.parse::<u32>().ok());
        assert!(
            n.starts_with("edm::") && version.is_some(),
            "{n}: edm::<Type>::v<N>"
        );
    }
    // Layout changes bump the version (Event gained its source in v2).
    // SAFETY: type_name only returns the literal from the derive.
    assert_eq!(unsafe { Event::type_name() }, "edm::Event::v2");
}

#[test]
fn messages_survive_a_trip_through_bytes() {
    let q: Vec<f64> = (0..7).map(|i| i as f64 * 0.1 - 0.3).collect();
    let c = JointCommand::new(42, 7, &q, &q, &q).unwrap();
    let back = through_bytes(&c);
    assert_eq!(back, c);
    assert_eq!(back.q(), q.as_slice());
    let mut r = DisturbanceReport::ZERO;
    r.dof = 7;
    r.z2[2][6] = -0.25;
    r.null_basis[3][1] = 0.5;
    let back = through_bytes(&r);
    assert_eq!(back.z2_row(2)[6], -0.25);
    assert_eq!(back.null_vector(3)[1], 0.5);
    let mut h = Health::ZERO;
    h.rejected_by_reason[2] = 5;
    h.rejected_by_reason[6] = 1;
    assert_eq!(through_bytes(&h).rejected(), 6);
}

#[test]
fn names_round_trip_and_truncate_on_character_boundaries() {
    assert_eq!(decode_text::<NAME_BYTES>(&encode_text("joint1")), "joint1");
    let long = "é".repeat(40); // 80 bytes
    let back = decode_text::<NAME_BYTES>(&encode_text(&long));
    assert_eq!(back, "é".repeat(32));
    let mut info = ModelInfoResponse::ZERO;
    info.dof = 2;
    info.joint_names[0] = encode_text("a");
    info.joint_names[1] = encode_text("b");
    assert_eq!(through_bytes(&info).joint_names(), ["a", "b"]);
}

#[test]
fn corrupt_counts_are_clamped_not_trusted() {
    let mut c = JointCommand::ZERO;
    c.dof = 1_000_000;
    assert_eq!(c.q().len(), J);
    assert!(JointCommand::new(0, 0, &[0.0; J + 1], &[0.0; J + 1], &[0.0; J + 1]).is_none());
    assert!(JointCommand::new(0, 0, &[0.0; 3], &[0.0; 2], &[0.0; 3]).is_none());
}

/// `copy_used_into` gives the command itself, and clears what a longer command left behind.
#[test]
fn copying_the_used_entries_of_a_command_gives_the_command() {
    let long = JointCommand::new(1, 10, &[1.0; 9], &[2.0; 9], &[3.0; 9]).unwrap();
    let short = JointCommand::new(2, 20, &[-1.0; 4], &[-2.0; 4], &[-3.0; 4]).unwrap();
    let mut kept = JointCommand::ZERO;
    long.copy_used_into(&mut kept);
    assert_eq!(kept, long);
    short.copy_used_into(&mut kept);
    assert_eq!(kept, short);
    // A count past the capacity copies the capacity, as the accessors read it.
    let mut corrupt = long;
    corrupt.dof = u32::MAX;
    corrupt.copy_used_into(&mut kept);
    assert_eq!(kept, corrupt);
}

/// `write_used_onto_zeroed` gives the report itself when its entries past `dof` are zero.
#[test]
fn writing_the_used_parts_of_a_report_onto_zeros_gives_the_report() {
    let mut report = DisturbanceReport::ZERO;
    report.command_sequence = 5;
    report.compute_time_ns = 900;
    report.dof = 7;
    report.rank = 3;
    report.nullity = 4;
    report.output_mode = 1;
    for (axis, row) in report.z2.iter_mut().enumerate() {
        for (j, x) in row[..7].iter_mut().enumerate() {
            *x = (axis * 10 + j) as f64 + 0.5;
        }
    }
    for (k, row) in report.null_basis[..7].iter_mut().enumerate() {
        for (j, x) in row[..7].iter_mut().enumerate() {
            *x = -((k * 10 + j) as f64) - 0.25;
        }
    }
    report.singular_values = [3.0, 2.0, 1.0];
    report.sigma_max = 3.0;
    report.omega_b_rad_s = [0.1, 0.2, 0.3];
    report.wheel_momentum_b_nms = [0.4, 0.5, 0.6];
    report.wheel_torque_b_nm = [0.7, 0.8, 0.9];
    let mut written = DisturbanceReport::ZERO;
    report.write_used_onto_zeroed(&mut written);
    assert_eq!(written, report);
    // An entry past dof is not part of what is written.
    report.null_basis[7][0] = 1.0;
    let mut written = DisturbanceReport::ZERO;
    report.write_used_onto_zeroed(&mut written);
    assert_ne!(written, report);
}
