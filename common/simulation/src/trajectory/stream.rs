//! Turning a trajectory into a stream of joint commands one period apart.

use edm_numeric::Side;

use super::Trajectory;

/// A C¹ piecewise-constant-acceleration discretisation of a trajectory: command k carries
/// `q̈_k = q̈(t_k + Δt/2)` (the trajectory's acceleration at the middle of the period) and
/// `q_k, q̇_k` exactly where command k−1's constant-acceleration motion ends. A consumer that
/// moves the arm with `q + q̇ s + ½ q̈ s²` between commands (the simulator's prescribed arm,
/// the disturbance service's feedforward) then sees a motion with continuous rates; commands
/// sampled pointwise instead change `q̇` by O(q⃛ Δt²) at every command. The positions stay
/// within O(Δt²) of the trajectory.
#[derive(Debug, Clone)]
pub struct PiecewiseAccelerationStream {
    trajectory: Trajectory,
    period_s: f64,
    k: u64,
    q: Vec<f64>,
    qd: Vec<f64>,
    scratch_q: Vec<f64>,
    scratch_qd: Vec<f64>,
}

impl PiecewiseAccelerationStream {
    /// Starts at the trajectory's start (rest or not: its `q, q̇` there).
    pub fn new(trajectory: Trajectory, period_s: f64) -> PiecewiseAccelerationStream {
        let n = trajectory.dof();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        trajectory.sample(
            trajectory.start_time(),
            Side::Right,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        PiecewiseAccelerationStream {
            trajectory,
            period_s,
            k: 0,
            q,
            qd,
            scratch_q: vec![0.0; n],
            scratch_qd: vec![0.0; n],
        }
    }

    /// The next command (`q`, `q̇`, `q̈` written into the slices); returns its time on the
    /// trajectory's clock (s). Does not allocate.
    pub fn next_command(&mut self, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) -> f64 {
        let t = self.trajectory.start_time() + self.k as f64 * self.period_s;
        let mid = t + 0.5 * self.period_s;
        self.trajectory.sample(
            mid,
            Side::Right,
            &mut self.scratch_q,
            &mut self.scratch_qd,
            qdd,
        );
        q.copy_from_slice(&self.q);
        qd.copy_from_slice(&self.qd);
        let dt = self.period_s;
        for j in 0..self.q.len() {
            self.q[j] += self.qd[j] * dt + 0.5 * qdd[j] * dt * dt;
            self.qd[j] += qdd[j] * dt;
        }
        self.k += 1;
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_numeric::{Profile, ProfiledPath};

    #[test]
    fn the_stream_is_continuous_and_stays_on_the_trajectory() {
        let path =
            ProfiledPath::between(&[0.3, 0.8], &[1.6, -0.6], 2.0, Profile::HalfSine).unwrap();
        let trajectory: Trajectory = path.into();
        let dt = 1e-3;
        let mut stream = PiecewiseAccelerationStream::new(trajectory.clone(), dt);
        let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let (mut rq, mut rqd, mut rqdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let mut previous: Option<([f64; 2], [f64; 2], [f64; 2])> = None;
        let mut worst_position = 0.0_f64;
        for _ in 0..2001 {
            let t = stream.next_command(&mut q, &mut qd, &mut qdd);
            if let Some((pq, pqd, pqdd)) = previous {
                for j in 0..2 {
                    // Exactly where the previous command's motion ends.
                    let end_q = pq[j] + pqd[j] * dt + 0.5 * pqdd[j] * dt * dt;
                    assert!(
                        (q[j] - end_q).abs() < 1e-15
                            && (qd[j] - (pqd[j] + pqdd[j] * dt)).abs() < 1e-15
                    );
                }
            }
            trajectory.sample(t, Side::Right, &mut rq, &mut rqd, &mut rqdd);
            for j in 0..2 {
                worst_position = worst_position.max((q[j] - rq[j]).abs());
            }
            previous = Some((q, qd, qdd));
        }
        assert!(worst_position < 1e-5, "{worst_position}");
        // It ends at rest where the trajectory ends.
        assert!(qd.iter().all(|v| v.abs() < 1e-5) && (q[0] - 1.6).abs() < 1e-5);
    }
}
