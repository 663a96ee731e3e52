//! Joint commands: the arm's commanded motion (`Topic::JointCommands`).

use iceoryx2::prelude::ZeroCopySend;

use super::{J, live};

/// A joint command: where the arm is commanded to be, how fast and how it accelerates.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("edm::JointCommand::v1")]
pub struct JointCommand {
    /// Strictly increasing per commander.
    pub sequence: u64,
    /// The time at which `q`, `qd`, `qdd` hold (ns, CLOCK_MONOTONIC): a real-time commander
    /// stamps the sample's time, not a (jittering) wake-up time after it. The simulator
    /// moves each command from its stamp to its own present before it checks continuity.
    pub stamp_ns: u64,
    /// Number of joints used in the arrays.
    pub dof: u32,
    pub reserved: u32,
    /// Joint positions (rad or m), model joint order.
    pub q: [f64; J],
    /// Joint rates (rad/s or m/s).
    pub qd: [f64; J],
    /// Joint accelerations (rad/s² or m/s²).
    pub qdd: [f64; J],
}

impl JointCommand {
    pub const ZERO: JointCommand = JointCommand {
        sequence: 0,
        stamp_ns: 0,
        dof: 0,
        reserved: 0,
        q: [0.0; J],
        qd: [0.0; J],
        qdd: [0.0; J],
    };
    /// A command from slices; `None` if they differ in length or exceed the capacity.
    pub fn new(
        sequence: u64,
        stamp_ns: u64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Option<JointCommand> {
        let n = q.len();
        if n > J || qd.len() != n || qdd.len() != n {
            return None;
        }
        let mut c = JointCommand::ZERO;
        c.sequence = sequence;
        c.stamp_ns = stamp_ns;
        c.dof = n as u32;
        c.q[..n].copy_from_slice(q);
        c.qd[..n].copy_from_slice(qd);
        c.qdd[..n].copy_from_slice(qdd);
        Some(c)
    }
    /// Copies the header and the `dof` used entries of each array into `dst`, and zeroes
    /// `dst`'s entries that `dst.dof` used beyond them, so that `dst` equals `self` wherever
    /// either uses an entry and is zero past both (`==` then holds when `self`'s unused
    /// entries are zero too, as [`JointCommand::new`] leaves them). For a receiver that keeps
    /// a command taken from shared memory: it reads the cache lines in use (a 7-joint
    /// command: about 200 of its 792 bytes), not the unused rest of the arrays, which the
    /// commander's core holds.
    pub fn copy_used_into(&self, dst: &mut JointCommand) {
        let n = live(self.dof, J);
        let stale = live(dst.dof, J).max(n);
        dst.sequence = self.sequence;
        dst.stamp_ns = self.stamp_ns;
        dst.dof = self.dof;
        dst.reserved = self.reserved;
        for (d, s) in [
            (&mut dst.q, &self.q),
            (&mut dst.qd, &self.qd),
            (&mut dst.qdd, &self.qdd),
        ] {
            d[..n].copy_from_slice(&s[..n]);
            d[n..stale].fill(0.0);
        }
    }
    pub fn q(&self) -> &[f64] {
        &self.q[..live(self.dof, J)]
    }
    pub fn qd(&self) -> &[f64] {
        &self.qd[..live(self.dof, J)]
    }
    pub fn qdd(&self) -> &[f64] {
        &self.qdd[..live(self.dof, J)]
    }
}
