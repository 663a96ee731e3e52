//! A Dormand–Prince 5(4) integrator with error control, for the curve ODEs of maps and plans.
//!
//! Hand-written rather than taken from a crate because the right-hand sides here are
//! fallible (the kernel returns typed errors), every stage must see the same orientation
//! reference (null vectors have an arbitrary sign) and callers control each step (edge
//! clipping, closing, landing exactly on sample points). No allocation after [`Dopri5::new`].

/// Error-control settings. The error norm is the RMS over components of
/// `err_i / (atol + rtol · max(|y_i|, |y_new,i|))`; a step is accepted when it is ≤ 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
    /// Largest step (units of the independent variable).
    pub h_max: f64,
    /// Smallest step before giving up.
    pub h_min: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-10,
            atol: 1e-12,
            h_max: 0.05,
            h_min: 1e-12,
        }
    }
}

// Dormand–Prince coefficients.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (= the last row of A: FSAL).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// 5th minus 4th-order weights (the error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Stage buffers for systems of one dimension.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
}

impl Dopri5 {
    pub fn new(n: usize) -> Dopri5 {
        Dopri5 {
            k: std::array::from_fn(|_| vec![0.0; n]),
            y_stage: vec![0.0; n],
            y_new: vec![0.0; n],
        }
    }

    /// One step attempt of size `h` from `(t, y)`; returns the scaled error norm (accept if
    /// ≤ 1). The proposed state is [`Dopri5::y_new`]. `f(t, y, dy)` writes `dy/dt`.
    pub fn try_step<F, E2>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> Result<f64, E2>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E2>,
    {
        let n = y.len();
        for s in 0..7 {
            for i in 0..n {
                let mut acc = y[i];
                for (r, a) in A[s].iter().enumerate().take(s) {
                    acc += h * a * self.k[r][i];
                }
                self.y_stage[i] = acc;
            }
            f(t + C[s] * h, &self.y_stage, &mut self.k[s])?;
        }
        let mut sum = 0.0;
        for i in 0..n {
            let mut y5 = y[i];
            let mut err = 0.0;
            for s in 0..7 {
                y5 += h * B5[s] * self.k[s][i];
                err += h * E[s] * self.k[s][i];
            }
            self.y_new[i] = y5;
            let scale = tol.atol + tol.rtol * y[i].abs().max(y5.abs());
            sum += (err / scale) * (err / scale);
        }
        Ok((sum / n.max(1) as f64).sqrt())
    }

    /// The state proposed by the last [`Dopri5::try_step`].
    pub fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    /// The derivative at the start of the last attempted step.
    pub fn k1(&self) -> &[f64] {
        &self.k[0]
    }

    /// Integrates from `(t0, y)` to exactly `t1` (either direction), adapting the step;
    /// `h` is the first trial step magnitude and returns the suggested next one. On success
    /// `y` holds the state at `t1`. Returns `Ok(None)` if the step fell below `h_min`.
    pub fn integrate_to<F, E2>(
        &mut self,
        f: &mut F,
        t0: f64,
        y: &mut [f64],
        t1: f64,
        h: f64,
        tol: &Tolerances,
    ) -> Result<Option<f64>, E2>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E2>,
    {
        let dir = if t1 >= t0 { 1.0 } else { -1.0 };
        let mut t = t0;
        let mut h = h.abs().min(tol.h_max).max(tol.h_min);
        while (t1 - t) * dir > 0.0 {
            let remaining = (t1 - t).abs();
            let last = h >= remaining;
            let step = if last { remaining } else { h };
            let err = self.try_step(f, t, y, dir * step, tol)?;
            if err <= 1.0 {
                t = if last { t1 } else { t + dir * step };
                y.copy_from_slice(&self.y_new);
                h = next_step(step, err, tol);
                if last {
                    h = h.max(step);
                }
            } else {
                h = next_step(step, err, tol);
                if h < tol.h_min {
                    return Ok(None);
                }
            }
        }
        Ok(Some(h))
    }
}

/// The standard step-size update from the error norm (order 5: exponent 1/5).
pub fn next_step(h: f64, err: f64, tol: &Tolerances) -> f64 {
    let factor = if err == 0.0 {
        5.0
    } else {
        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
    };
    (h * factor).min(tol.h_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_a_rotation_to_high_accuracy() {
        // y' = [−y1, y0]: a unit circle, exact solution (cos t, sin t).
        let mut ode = Dopri5::new(2);
        let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), ()> {
            dy[0] = -y[1];
            dy[1] = y[0];
            Ok(())
        };
        let mut y = [1.0, 0.0];
        let tol = Tolerances {
            h_max: 1.0,
            ..Tolerances::default()
        };
        let h = ode.integrate_to(&mut f, 0.0, &mut y, 10.0, 0.1, &tol);
        assert!(matches!(h, Ok(Some(_))));
        assert!((y[0] - 10f64.cos()).abs() < 1e-8, "{y:?}");
        assert!((y[1] - 10f64.sin()).abs() < 1e-8, "{y:?}");
        // and back
        let h = ode.integrate_to(&mut f, 10.0, &mut y, 0.0, 0.1, &tol);
        assert!(matches!(h, Ok(Some(_))));
        assert!((y[0] - 1.0).abs() < 1e-8 && y[1].abs() < 1e-8, "{y:?}");
    }
}
