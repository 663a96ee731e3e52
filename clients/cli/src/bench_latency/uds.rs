//! The socket baseline: the disturbance service's cycle ([`DisturbanceCycle`], the same
//! library the real service runs) behind a Unix datagram socket, in a child process
//! (`edm bench uds-serve`, started by `edm bench latency --transport uds|both`).
//!
//! The bytes are those of the iceoryx2 payloads: a [`JointCommand`] in, the
//! [`DisturbanceReport`] back (`repr(C)` plain data without padding, checked by
//! `common/interface/tests/layout.rs`).

use std::os::unix::net::UnixDatagram;
use std::path::PathBuf;

use clap::Args;
use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_msgs::{DisturbanceReport, JointCommand};
use edm_os::now_ns;

use super::Mode;
use super::link::ReportStamps;

/// Bytes of one command datagram.
pub(crate) const COMMAND_BYTES: usize = core::mem::size_of::<JointCommand>();
/// Bytes of one report datagram.
pub(crate) const REPORT_BYTES: usize = core::mem::size_of::<DisturbanceReport>();

/// The baseline server (started by `edm bench latency`; not for direct use).
#[derive(Debug, Args)]
pub(crate) struct UdsServeArgs {
    /// Socket path to bind.
    #[arg(long)]
    socket: PathBuf,
    /// The commander's socket path (reports go there).
    #[arg(long)]
    peer: PathBuf,
    #[arg(long)]
    model: String,
    #[arg(long, value_enum)]
    mode: Mode,
}

/// A command's bytes, as they travel.
pub(crate) fn command_bytes(c: &JointCommand) -> &[u8] {
    // SAFETY: JointCommand is `repr(C)` plain data (integers and floats) without padding, so
    // all COMMAND_BYTES bytes are initialised; the slice borrows `c`.
    unsafe { core::slice::from_raw_parts((c as *const JointCommand).cast::<u8>(), COMMAND_BYTES) }
}

fn report_bytes(r: &DisturbanceReport) -> &[u8] {
    // SAFETY: as for `command_bytes`: `repr(C)` plain data without padding, borrowed.
    unsafe {
        core::slice::from_raw_parts((r as *const DisturbanceReport).cast::<u8>(), REPORT_BYTES)
    }
}

/// A command from a datagram of exactly its size (`None` otherwise).
fn command_from(bytes: &[u8]) -> Option<JointCommand> {
    if bytes.len() != COMMAND_BYTES {
        return None;
    }
    // SAFETY: exactly size_of::<JointCommand>() readable bytes; every bit pattern is a valid
    // JointCommand (integers and floats only); read_unaligned allows any alignment.
    Some(unsafe { core::ptr::read_unaligned(bytes.as_ptr().cast::<JointCommand>()) })
}

fn u64_at(bytes: &[u8], offset: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[offset..offset + 8]);
    u64::from_ne_bytes(b)
}

/// The stamps at the head of a report datagram (its four leading `u64` fields).
pub(crate) fn report_stamps(bytes: &[u8]) -> anyhow::Result<ReportStamps> {
    anyhow::ensure!(
        bytes.len() == REPORT_BYTES,
        "a report datagram of {} bytes (expected {REPORT_BYTES})",
        bytes.len()
    );
    let r = ReportStamps {
        command_sequence: u64_at(
            bytes,
            core::mem::offset_of!(DisturbanceReport, command_sequence),
        ),
        command_stamp_ns: u64_at(
            bytes,
            core::mem::offset_of!(DisturbanceReport, command_stamp_ns),
        ),
        compute_stamp_ns: u64_at(
            bytes,
            core::mem::offset_of!(DisturbanceReport, compute_stamp_ns),
        ),
        compute_time_ns: u64_at(
            bytes,
            core::mem::offset_of!(DisturbanceReport, compute_time_ns),
        ),
    };
    Ok(r)
}

/// Serves until the commander sends an empty datagram or goes away: each command is offered
/// to the cycle, the cycle steps, the report goes back. In poll mode it keeps the cycle warm
/// as `edm-disturbance --mode busy-poll` does (the built-in `loop.keep_warm_us`), so the two
/// transports serve the same loop.
pub(crate) fn serve(args: UdsServeArgs) -> anyhow::Result<()> {
    let model = crate::load_model(&args.model)?;
    let config = ServiceConfig::builtin()?;
    let mut cycle = DisturbanceCycle::new(model, &config, now_ns())?;
    let socket = UnixDatagram::bind(&args.socket)?;
    socket.connect(&args.peer)?;
    socket.set_nonblocking(args.mode == Mode::Poll)?;
    socket.set_read_timeout(Some(std::time::Duration::from_millis(100)))?;
    // SAFETY: getppid has no preconditions.
    let parent = unsafe { libc::getppid() };
    let mut buffer = vec![0u8; COMMAND_BYTES + 64];
    let mut idle = 0u64;
    loop {
        match socket.recv(&mut buffer) {
            Ok(0) => return Ok(()),
            Ok(n) => {
                let t0 = now_ns();
                if let Some(c) = command_from(&buffer[..n]) {
                    cycle.offer_command(&c, t0);
                }
                cycle.step(t0);
                socket.send(report_bytes(cycle.report()))?;
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::Interrupted
                ) =>
            {
                idle += 1;
                // Now and then (not every spin): stop if the commander is gone.
                // SAFETY: getppid has no preconditions.
                if idle.is_multiple_of(65_536) && unsafe { libc::getppid() } != parent {
                    return Ok(());
                }
                if args.mode == Mode::Poll {
                    cycle.keep_warm(now_ns());
                    std::hint::spin_loop();
                }
            }
            Err(e) => return Err(e.into()),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn bytes_round_trip_and_stamps_are_read_from_their_offsets() {
        let c = JointCommand::new(7, 123, &[0.1, -0.2], &[0.0, 0.3], &[1.0, 2.0]).unwrap();
        let back = command_from(command_bytes(&c)).unwrap();
        assert_eq!(command_bytes(&back), command_bytes(&c));
        assert!(command_from(&command_bytes(&c)[1..]).is_none());
        let mut r = DisturbanceReport::ZERO;
        r.command_sequence = 7;
        r.command_stamp_ns = 123;
        r.compute_stamp_ns = 456;
        r.compute_time_ns = 89;
        let s = report_stamps(report_bytes(&r)).unwrap();
        assert_eq!(s, ReportStamps::of(&r));
        assert!(report_stamps(&report_bytes(&r)[..100]).is_err());
    }
}
