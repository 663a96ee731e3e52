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
