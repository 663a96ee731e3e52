//! The commanded arm motion, whatever its source: held still, a whole trajectory, or a
//! stream of joint commands (each `(q, q̇, q̈)` at a time, extended with constant acceleration
//! until the next one arrives).

use crate::trajectory::Trajectory;
use edm_numeric::Side;

/// A joint command: positions (rad or m), rates (/s), accelerations (/s²), model joint order.
#[derive(Debug, Clone, Copy)]
pub struct JointCommand<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
}

/// The commanded arm motion; sampling never allocates.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ArmMotion {
    /// Held at `q`.
    Hold {
        q: Vec<f64>,
    },
    Trajectory(Trajectory),
    /// `q + q̇ s + ½ q̈ s²`, `q̇ + q̈ s`, `q̈` for `s = t − t0 ≥ 0`.
    Command {
        t0: f64,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
    },
}

impl ArmMotion {
    pub fn sample(&self, t: f64, side: Side, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            ArmMotion::Hold { q: held } => {
                q.copy_from_slice(held);
                qd.fill(0.0);
                qdd.fill(0.0);
            }
            ArmMotion::Trajectory(tr) => tr.sample(t, side, q, qd, qdd),
            ArmMotion::Command {
                t0,
                q: q0,
                qd: qd0,
                qdd: a,
            } => {
                let s = (t - t0).max(0.0);
                for j in 0..q.len() {
                    q[j] = q0[j] + qd0[j] * s + 0.5 * a[j] * s * s;
                    qd[j] = qd0[j] + a[j] * s;
                    qdd[j] = a[j];
                }
            }
        }
    }
}
