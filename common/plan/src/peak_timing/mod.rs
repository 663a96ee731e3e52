//! Minimum-peak wheel-torque timing of a fixed geometric path (issue 15, item 6).
//!
//! Along a path `q(s)` the wheel torque that holds the spacecraft's attitude (body axes,
//! N·m; the kernel's `τ_w,b = d/dt h_w,b` with the spacecraft held) is affine in `(s̈, ṡ²)`:
//! `τ = a(s) s̈ + b(s) ṡ²` with `a = τ_w,b(q, 0, q')` (the wheel momentum per unit path
//! rate) and `b = τ_w,b(q, q', q'')` (its derivative along the path). For a torque bound `P`
//! the time-optimal rest-to-rest timing under `|τ| ≤ P` lasts `T(P)`, which falls as `P`
//! grows; the bisection on `P` with `T(P) = T` gives the timing of duration `T` with the
//! lowest peak torque ([`solver`]): it slows the motion where the torque would peak (where
//! the path turns sharply at speed) and speeds it elsewhere.
//!
//! Along a zero-disturbance line `a` vanishes and the torque alone would let the path speed
//! grow without limit, so the timing also keeps each joint's speed and acceleration within
//! the peaks of a reference profile over the same duration (`Timing::profile`; `edm plan
//! --profile min-peak-torque` uses the constant-acceleration one): it never moves a joint faster, or accelerates it harder, than
//! the reference does, and so `--duration auto` (sized by the joint-rate limits) is never
//! longer for it. Both constraints scale with `1/T²` together, so the timing for another
//! duration is this one time-scaled: the rate-limit scaling of
//! [`crate::metrics::shortest_duration_within_rate_limits`] holds for it.

pub mod solver;

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use serde::Serialize;

use crate::error::PlanError;
use crate::metrics::wheel_history;
use crate::path::JointPath;
use crate::profile::Profile;
use crate::trajectory::{Timing, Trajectory, sample_count, sample_timed_path, time_parameterize};
use edm_numeric::Side;
use solver::{Grid, GridPoint, RateBounds};

/// Grid intervals along the path: the constraints hold at both ends of every interval,
/// between them to `O(ds)` (the timed trajectory's peak is measured on its samples, [`MinPeakReport`]).
pub const DEFAULT_INTERVALS: usize = 4000;

/// Settings of [`min_peak_torque_trajectory`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinPeakOptions {
    /// Grid intervals along the path (at least 2).
    pub intervals: usize,
    /// Keep every joint's `|q̇|` and `|q̈|` within the reference profile's peaks over the
    /// same duration (see the module docs; without it a zero-disturbance stretch of the path
    /// may be traversed arbitrarily fast).
    pub keep_reference_rates: bool,
}

impl Default for MinPeakOptions {
    fn default() -> Self {
        MinPeakOptions {
            intervals: DEFAULT_INTERVALS,
            keep_reference_rates: true,
        }
    }
}

/// What the timing achieved beside the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MinPeakReport {
    /// The torque bound `P` (N·m) the grid timing keeps at its grid points.
    pub torque_bound_nm: f64,
    /// The reference profile's peak `|τ_w,b|` over its samples (N·m).
    pub reference_peak_torque_nm: f64,
    /// The timed trajectory's peak `|τ_w,b|` over its samples (N·m), by the kernel.
    pub peak_torque_nm: f64,
}

/// `(a, b)` of `τ_w,b = a s̈ + b ṡ²` at each grid point of `path` (see the module docs).
pub fn torque_grid(
    model: &Model,
    path: &mut dyn JointPath,
    intervals: usize,
) -> Result<Grid, PlanError> {
    let l = path.length();
    if !(l.is_finite() && l > 0.0) {
        return Err(PlanError::NotPositive("path length"));
    }
    if intervals < 2 {
        return Err(PlanError::NotPositive("grid intervals (at least 2)"));
    }
    let ds = l / intervals as f64;
    let s: Vec<f64> = (0..=intervals).map(|i| (i as f64 * ds).min(l)).collect();
    let mut ws = Workspace::new(model);
    let zeros = vec![0.0; model.dof()];
    let mut torque = |q: &[f64], qd: &[f64], qdd: &[f64]| -> Result<[f64; 3], PlanError> {
        evaluate(model, &mut ws, JointState { q, qd, qdd })?;
        let t = ws.wheel_torque_b();
        let v = [t.x, t.y, t.z];
        match v.iter().position(|c| !c.is_finite()) {
            Some(index) => Err(PlanError::NotFinite {
                what: "the wheel torque",
                index,
            }),
            None => Ok(v),
        }
    };
    let mut points = Vec::with_capacity(s.len());
    for p in path.sample(&s)? {
        let a = torque(&p.q, &zeros, &p.dq)?;
        let b = torque(&p.q, &p.dq, &p.ddq)?;
        points.push(GridPoint {
            a,
            b,
            dq: p.dq,
            ddq: p.ddq,
        });
    }
    Ok(Grid { ds, points })
}

/// Times `path` over `timing.duration_s` with the lowest peak wheel torque (module docs);
/// `timing.profile` is the reference whose joint-rate peaks are kept. Samples evenly spaced
/// every `timing.sample_period_s` at most, both ends included, at rest at both ends.
pub fn min_peak_torque_trajectory(
    model: &Model,
    path: &mut dyn JointPath,
    timing: Timing,
    joint_names: Vec<String>,
    options: MinPeakOptions,
) -> Result<(Trajectory, MinPeakReport), PlanError> {
    let count = sample_count(&timing)?;
    let reference = time_parameterize(path, timing, joint_names.clone())?;
    let n = model.dof();
    let grid = torque_grid(model, path, options.intervals)?;
    let peak_of = |rows: &[Vec<f64>], j: usize| rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
    let bounds = if options.keep_reference_rates {
        // The profile's peaks at the grid points and at its samples, whichever is larger:
        // few samples (a long period) would otherwise miss the peaks.
        let on_grid = reference_peaks(&grid, timing.profile, path.length(), timing.duration_s);
        RateBounds {
            speed: (0..n)
                .map(|j| peak_of(&reference.qd, j).max(on_grid.speed[j]))
                .collect(),
            acceleration: (0..n)
                .map(|j| peak_of(&reference.qdd, j).max(on_grid.acceleration[j]))
                .collect(),
        }
    } else {
        RateBounds {
            speed: vec![f64::INFINITY; n],
            acceleration: vec![f64::INFINITY; n],
        }
    };
    // A joint that moves has a positive speed peak; an acceleration peak of zero beside it
    // is an underflow (rates ∝ 1/T, accelerations ∝ 1/T²), not a bound to time against.
    if (0..n).any(|j| bounds.speed[j] > 0.0 && bounds.acceleration[j] == 0.0) {
        return Err(PlanError::DurationUnderflows {
            duration_s: timing.duration_s,
        });
    }
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let reference_peak = wheel_history(model, &reference)?
        .iter()
        .map(|h| norm(h.wheel_torque_b))
        .fold(0.0, f64::max);
    let hint = if reference_peak > 0.0 {
        reference_peak
    } else {
        1.0
    };
    let (x, bound) = grid.min_peak(timing.duration_s, hint, &bounds)?;
    let traj = resample(path, &grid, &x, timing.duration_s, count, joint_names)?;
    let peak = wheel_history(model, &traj)?
        .iter()
        .map(|h| norm(h.wheel_torque_b))
        .fold(0.0, f64::max);
    Ok((
        traj,
        MinPeakReport {
            torque_bound_nm: bound,
            reference_peak_torque_nm: reference_peak,
            peak_torque_nm: peak,
        },
    ))
}

/// Bisection steps inverting a profile's `u(τ)` (resolution 2⁻⁶⁰ in τ).
const TAU_BISECTIONS: usize = 60;

/// Each joint's largest `|q̇_j|` and `|q̈_j|` at the grid points when `profile` traverses the
/// path (length `l`, rad) in `duration` s: `s = l u(τ)`, `τ = t/T`, `u` inverted by bisection
/// (it increases); both one-sided `u''` where it jumps.
fn reference_peaks(grid: &Grid, profile: Profile, l: f64, duration: f64) -> RateBounds {
    let n = grid.points.first().map_or(0, |p| p.dq.len());
    let mut out = RateBounds {
        speed: vec![0.0; n],
        acceleration: vec![0.0; n],
    };
    for (i, p) in grid.points.iter().enumerate() {
        let target = (i as f64 * grid.ds / l).clamp(0.0, 1.0);
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..TAU_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if profile.scaling(mid, Side::Left).0 < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        for side in [Side::Left, Side::Right] {
            let (_, du, ddu) = profile.scaling(0.5 * (lo + hi), side);
            let sd = l * du / duration;
            let sdd = l * ddu / (duration * duration);
            for j in 0..n {
                out.speed[j] = out.speed[j].max((p.dq[j] * sd).abs());
                let a = p.ddq[j] * sd * sd + p.dq[j] * sdd;
                out.acceleration[j] = out.acceleration[j].max(a.abs());
            }
        }
    }
    out
}

/// `count` evenly spaced samples over `[0, duration]` of the grid timing `x` (constant `s̈`
/// on each interval: `s` quadratic in `t` there).
fn resample(
    path: &mut dyn JointPath,
    grid: &Grid,
    x: &[f64],
    duration: f64,
    count: usize,
    joint_names: Vec<String>,
) -> Result<Trajectory, PlanError> {
    let ds = grid.ds;
    let l = path.length();
    let mut t_grid = vec![0.0; x.len()];
    for i in 1..x.len() {
        t_grid[i] = t_grid[i - 1] + 2.0 * ds / (x[i - 1].sqrt() + x[i].sqrt());
    }
    let mut s_values = Vec::with_capacity(count);
    let mut rates = Vec::with_capacity(count);
    let mut i = 0;
    for k in 0..count {
        let t = duration * k as f64 / (count - 1) as f64;
        while i + 2 < x.len() && t_grid[i + 1] <= t {
            i += 1;
        }
        let tau = (t - t_grid[i]).max(0.0);
        let u = (x[i + 1] - x[i]) / (2.0 * ds);
        let v0 = x[i].sqrt();
        let (mut s, mut sd) = (i as f64 * ds + v0 * tau + 0.5 * u * tau * tau, v0 + u * tau);
        if k == count - 1 {
            (s, sd) = (l, 0.0);
        }
        s_values.push(s.clamp(0.0, l));
        rates.push((sd.max(0.0), u));
    }
    let t = (0..count)
        .map(|k| duration * k as f64 / (count - 1) as f64)
        .collect();
    let traj = sample_timed_path(path, t, s_values, &rates, joint_names)?;
    if let Some(index) = traj.qdd.iter().flatten().position(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite {
            what: "the timed trajectory",
            index,
        });
    }
    Ok(traj)
}
