//! The two transports the commander measures, behind one trait: iceoryx2 (the real
//! `edm-disturbance`) and Unix datagram sockets (the baseline, [`super::uds`]).

use std::os::unix::net::UnixDatagram;

use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{DisturbanceReport, JointCommand};
use edm_os::{Woke, now_ns, raw_fd, wait_readable};

use super::Mode;
use super::uds::{REPORT_BYTES, command_bytes, report_stamps};

/// The time stamps a report carries back (ns, `CLOCK_MONOTONIC`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ReportStamps {
    pub command_sequence: u64,
    pub command_stamp_ns: u64,
    /// When the service finished computing (after `compute_time_ns` of work).
    pub compute_stamp_ns: u64,
    pub compute_time_ns: u64,
}

impl ReportStamps {
    pub(crate) fn of(r: &DisturbanceReport) -> ReportStamps {
        ReportStamps {
            command_sequence: r.command_sequence,
            command_stamp_ns: r.command_stamp_ns,
            compute_stamp_ns: r.compute_stamp_ns,
            compute_time_ns: r.compute_time_ns,
        }
    }
}

/// A command goes out, its report comes back.
pub(crate) trait Link {
    fn send(&mut self, command: &JointCommand) -> anyhow::Result<()>;
    /// Waits (blocking in event mode, spinning in poll mode) for the report of command
    /// `sequence` until `deadline_ns`; returns its stamps and when it was held. Reports of
    /// earlier commands are skipped.
    fn receive(
        &mut self,
        sequence: u64,
        deadline_ns: u64,
    ) -> anyhow::Result<Option<(ReportStamps, u64)>>;
    /// Gets the next send ready, off the measured path (after a report is held).
    fn prepare_next(&mut self) -> anyhow::Result<()>;
}

/// iceoryx2: publish the command (loan, write, send, notify); in event mode wait on the
/// report stream's listener (ppoll) and read the queue, in poll mode spin on the queue (no
/// syscall). The listener is drained *after* a wake-up whose report was not there yet, or
/// on the next call — not between the wake-up and the read, where its system call would
/// add to every sample.
pub(crate) struct IceoryxLink {
    pub commands: StreamPublisher<JointCommand>,
    pub reports: StreamSubscriber<DisturbanceReport>,
    pub mode: Mode,
    /// The listener woke and was not drained yet (its notification is still readable).
    pub undrained: bool,
}

impl std::fmt::Debug for IceoryxLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IceoryxLink")
            .field("mode", &self.mode)
            .finish()
    }
}

impl Link for IceoryxLink {
    fn send(&mut self, command: &JointCommand) -> anyhow::Result<()> {
        self.commands.publish(*command)?;
        Ok(())
    }

    /// The next command's sample, loaned and written ahead
    /// ([`StreamPublisher::prepare_next`]), as a latency-minded client does.
    fn prepare_next(&mut self) -> anyhow::Result<()> {
        self.commands.prepare_next()?;
        Ok(())
    }

    fn receive(
        &mut self,
        sequence: u64,
        deadline_ns: u64,
    ) -> anyhow::Result<Option<(ReportStamps, u64)>> {
        let fd = raw_fd(&self.reports);
        loop {
            let mut found = None;
            self.reports.poll_all(|r| {
                if r.command_sequence == sequence {
                    found = Some(ReportStamps::of(r));
                }
            })?;
            let now = now_ns();
            if let Some(stamps) = found {
                return Ok(Some((stamps, now)));
            }
            if now >= deadline_ns {
                return Ok(None);
            }
            match self.mode {
                Mode::Poll => std::hint::spin_loop(),
                // A readable listener would end the next ppoll at once: drain it, then read
                // the queue again (a report that came in before the drain lost its wake-up).
                Mode::Event if self.undrained => {
                    self.reports.drain_wakeups()?;
                    self.undrained = false;
                }
                Mode::Event => {
                    if wait_readable(&[fd], Some(deadline_ns - now))? == Woke::Interrupted
                        && edm_ipc::shutdown_requested()
                    {
                        return Ok(None);
                    }
                    self.undrained = true;
                }
            }
        }
    }
}

/// Unix datagram sockets: `send` of the command's bytes, `recv` of the report's (blocking
/// with a timeout in event mode, non-blocking spin in poll mode).
#[derive(Debug)]
pub(crate) struct UdsLink {
    pub socket: UnixDatagram,
    pub mode: Mode,
    pub buffer: Vec<u8>,
}

impl UdsLink {
    pub(crate) fn new(socket: UnixDatagram, mode: Mode) -> anyhow::Result<UdsLink> {
        socket.set_nonblocking(mode == Mode::Poll)?;
        // Event mode blocks in recv; a fixed timeout (set once: no syscall per sample) lets
        // it give up at the deadline.
        socket.set_read_timeout(Some(std::time::Duration::from_millis(20)))?;
        Ok(UdsLink {
            socket,
            mode,
            buffer: vec![0; REPORT_BYTES + 64],
        })
    }
}

impl Link for UdsLink {
    fn send(&mut self, command: &JointCommand) -> anyhow::Result<()> {
        self.socket.send(command_bytes(command))?;
        Ok(())
    }

    /// Nothing to get ready: the kernel copies the datagram at `send`.
    fn prepare_next(&mut self) -> anyhow::Result<()> {
        Ok(())
    }

    fn receive(
        &mut self,
        sequence: u64,
        deadline_ns: u64,
    ) -> anyhow::Result<Option<(ReportStamps, u64)>> {
        loop {
            let now = now_ns();
            if now >= deadline_ns {
                return Ok(None);
            }
            match self.socket.recv(&mut self.buffer) {
                Ok(n) => {
                    let held = now_ns();
                    let stamps = report_stamps(&self.buffer[..n])?;
                    if stamps.command_sequence == sequence {
                        return Ok(Some((stamps, held)));
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock
                            | std::io::ErrorKind::TimedOut
                            | std::io::ErrorKind::Interrupted
                    ) =>
                {
                    if self.mode == Mode::Poll {
                        std::hint::spin_loop();
                    }
                }
                Err(e) => return Err(e.into()),
            }
        }
    }
}
