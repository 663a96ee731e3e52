//! The kernel flow: an initial control from resolved rates inside `Ker(Z2)`.
//!
//! For an arm with more null directions of `Z2` than task axes (a 7-DOF arm: `Ker(Z2)` has
//! 4 dimensions, a 3-D position goal 3), `A N` (task Jacobian × null basis, `dims × k`) is
//! rank deficient only on a set of codimension `k − dims + 1 ≥ 2` of joint space, which a
//! generic one-dimensional path misses, so the straight end-effector line can often be
//! followed inside `Ker(Z2)` (not always: the flow below is not a generic path, see the
//! measurements). The flow, over `s ∈ [0, 1]`,
//!
//! `q' = N (A N)⁺_λ [ (x_g − x₀) + k_fb (x₀ + s (x_g − x₀) − x(q)) ]`
//!
//! (`(A N)⁺_λ` a damped pseudo-inverse whose damping grows only where the smallest singular
//! value of `A N` falls below [`SIGMA_DAMP`], `k_fb` a feedback gain that pulls the end
//! effector back onto the line), is integrated by classical RK4 with a step-doubling error
//! control. Its rates are in `Ker(Z2)` at every node, so the Legendre coefficients of
//! `q'(s)` ([`crate::horizontal::Controls`]) are a control whose horizontal flow follows the
//! same path up to the truncation of the basis: Newton's method on path space
//! ([`super::newton`]) starts next to its solution and only polishes. Where `A N` is
//! nearly singular along the way, or the feedback cannot hold the line, the flow gives no
//! control (the other initial controls are tried) but says where it stopped and which
//! end-effector direction `A N` lost there ([`FlowStall`], carried by the refusal if no
//! other control succeeds either).
//!
//! Measured on `arm7_large_spacecraft` (docs/EXPERIMENTS.md §5b): where the flow reaches the
//! goal, one Newton iteration polishes it (median plan 128 ms instead of 314 ms); it solved
//! no goal the other initial controls did not. Where it stalls (`A N` collapsing,
//! σ_min ≈ 1e-3, with `A` itself regular), neither a
//! manipulability gradient nor an attraction towards IK solutions in the null space of
//! `A N`, nor bent references, nor Newton from the stalled flow's control, reached the goal;
//! those variants were dropped.
//!
//! Why the codimension argument above does not hold there (measured on the survey's held
//! start 0): the tool point of `arm7_large_spacecraft` lies on joint 7's axis and link 7 is
//! light, so at the start the null direction of `A N` is joint 7 alone (component 1.000;
//! σ(A N) = 0.28, 0.17, 0.15 m/rad) — a motion that moves neither the tool point nor, to
//! speak of, the spacecraft. In effect `A N` is 3 × 3 over joints 1–6 and singular on a
//! hypersurface, like `det [A; Z2] = 0` of the planar arm; the flows towards the unsolved
//! 0.3 m goals end on it (σ_min(A N) ≈ 1e-3, its null direction turned into joints 1–6).
//! Loop controls there ("swimming": the best of the coordinate pairs and of the planes of
//! largest Lie-bracket weight, radii 0.1–0.9 rad) moved the end effector about 1 cm per
//! 3 rad loop, less as joint 5 neared its limit, and solved none of the unsolved goals.
//!
//! Frames: positions in inertial axes (m), the first `dims` of them; `s` dimensionless.

use nalgebra::{DMatrix, DVector};

use super::task::Task;
use crate::error::{FlowStall, PlanError};
use crate::horizontal::{Controls, legendre_basis};

/// Below this smallest singular value of `A N` (m/rad) the pseudo-inverse is damped.
pub(super) const SIGMA_DAMP: f64 = 0.02;
/// Largest damping factor `λ` (m/rad) at a singular `A N`.
const LAMBDA_MAX: f64 = 0.02;
/// Feedback gain towards the straight line (1 per unit `s`).
const FEEDBACK: f64 = 10.0;
/// Local error allowed per RK4 step (rad), estimated by step doubling.
const STEP_TOL: f64 = 1e-7;
/// Most RK4 steps before the flow gives up.
const MAX_STEPS: usize = 4000;
/// The flow must end this close to the goal (m) to give a control.
const END_TOL_M: f64 = 1e-4;
/// Uniform nodes of the Simpson quadrature of the Legendre coefficients (even).
const FIT_NODES: usize = 200;

/// The end-effector reference of a kernel flow: the straight line from `x0` to `goal`
/// (inertial, m).
#[derive(Debug, Clone)]
pub(super) struct Reference {
    pub(super) x0: DVector<f64>,
    pub(super) goal: DVector<f64>,
}

impl Reference {
    /// `(x_r(s), x_r'(s))`.
    fn at(&self, s: f64) -> (DVector<f64>, DVector<f64>) {
        let d = &self.goal - &self.x0;
        (&self.x0 + &d * s, d)
    }
}

/// An accepted node of the flow: `(s, q)` (q in rad).
type Node = (f64, DVector<f64>);

/// The kernel flow's rate `q'` at `(s, q)`: `None` where `A N` has collapsed (its smallest
/// singular value below 1e-3 of [`SIGMA_DAMP`]).
fn rate(
    task: &mut Task<'_>,
    s: f64,
    q: &[f64],
    reference: &Reference,
) -> Result<Option<DVector<f64>>, PlanError> {
    let (a, nb) = task.kin.task_and_null(q)?;
    let x = task.position(q)?;
    let (target, d) = reference.at(s);
    let v = &d + (target - x) * FEEDBACK;
    let an = &a * &nb;
    let svd = an.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
        return Ok(None);
    };
    let smin = svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if svd.singular_values.len() < task.dims || smin < 1e-3 * SIGMA_DAMP {
        return Ok(None);
    }
    let lambda2 = if smin < SIGMA_DAMP {
        (1.0 - (smin / SIGMA_DAMP).powi(2)) * LAMBDA_MAX * LAMBDA_MAX
    } else {
        0.0
    };
    // (A N)⁺_λ v = V diag(σ / (σ² + λ²)) Uᵀ v.
    let utv = u.transpose() * v;
    let mut scaled = DVector::zeros(svd.singular_values.len());
    for (i, sv) in svd.singular_values.iter().enumerate() {
        scaled[i] = utv[i] * sv / (sv * sv + lambda2);
    }
    let w = vt.transpose() * scaled;
    Ok(Some(nb * w))
}

/// One RK4 step of the kernel flow; `None` if the rate is undefined on the way.
fn rk4_step(
    task: &mut Task<'_>,
    s: f64,
    q: &DVector<f64>,
    h: f64,
    reference: &Reference,
) -> Result<Option<DVector<f64>>, PlanError> {
    let Some(k1) = rate(task, s, q.as_slice(), reference)? else {
        return Ok(None);
    };
    let y = q + &k1 * (0.5 * h);
    let Some(k2) = rate(task, s + 0.5 * h, y.as_slice(), reference)? else {
        return Ok(None);
    };
    let y = q + &k2 * (0.5 * h);
    let Some(k3) = rate(task, s + 0.5 * h, y.as_slice(), reference)? else {
        return Ok(None);
    };
    let y = q + &k3 * h;
    let Some(k4) = rate(task, s + h, y.as_slice(), reference)? else {
        return Ok(None);
    };
    Ok(Some(q + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)))
}

/// The kernel flow's path from `q0` (accepted nodes `(s, q)`), integrated with step-doubling
/// error control; `None` if it breaks down (collapsed `A N`, too many steps, or an end
/// effector more than [`END_TOL_M`] from the goal at `s = 1`).
fn integrate(
    task: &mut Task<'_>,
    q0: &[f64],
    reference: &Reference,
) -> Result<Result<Vec<Node>, FlowStall>, PlanError> {
    let (nodes, complete) = integrate_partial(task, q0, reference)?;
    let end = &nodes[nodes.len() - 1].1;
    let distance_m = (task.position(end.as_slice())? - &reference.goal).norm();
    if complete && distance_m <= END_TOL_M {
        return Ok(Ok(nodes));
    }
    stall_at(task, end.as_slice(), distance_m).map(Err)
}

/// Why the flow stopped at `q`, `distance_m` from the goal: the smallest singular value of
/// `A N` there and its task direction.
fn stall_at(task: &mut Task<'_>, q: &[f64], distance_m: f64) -> Result<FlowStall, PlanError> {
    let (a, nb) = task.kin.task_and_null(q)?;
    let svd = (&a * &nb).svd(true, false);
    let (k, sigma) =
        svd.singular_values
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (i, v)| if v < best.1 { (i, v) } else { best },
            );
    let mut lost: Vec<f64> = svd
        .u
        .as_ref()
        .map_or_else(Vec::new, |u| u.column(k).iter().copied().collect());
    // A direction has two senses: give the one whose largest component is positive.
    let largest = lost
        .iter()
        .copied()
        .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
    if largest < 0.0 {
        lost.iter_mut().for_each(|v| *v = -*v);
    }
    Ok(FlowStall {
        q: q.to_vec(),
        distance_m,
        lost_direction_n: lost,
        sigma_min_m_per_rad: sigma,
    })
}

/// The flow's accepted nodes as far as it goes, and whether it reached `s = 1`.
fn integrate_partial(
    task: &mut Task<'_>,
    q0: &[f64],
    reference: &Reference,
) -> Result<(Vec<Node>, bool), PlanError> {
    let mut nodes = vec![(0.0, DVector::from_column_slice(q0))];
    let mut s = 0.0;
    let mut h: f64 = 0.02;
    let mut taken = 0;
    while s < 1.0 {
        if taken >= MAX_STEPS || h < 1e-9 {
            return Ok((nodes, false));
        }
        taken += 1;
        h = h.min(1.0 - s);
        let q = nodes[nodes.len() - 1].1.clone();
        let Some(full) = rk4_step(task, s, &q, h, reference)? else {
            h *= 0.25;
            continue;
        };
        let Some(mid) = rk4_step(task, s, &q, 0.5 * h, reference)? else {
            h *= 0.25;
            continue;
        };
        let Some(half) = rk4_step(task, s + 0.5 * h, &mid, 0.5 * h, reference)? else {
            h *= 0.25;
            continue;
        };
        let err = (&full - &half).norm() / 15.0;
        if !err.is_finite() {
            return Ok((nodes, false));
        }
        if err <= STEP_TOL {
            s = if 1.0 - s - h < 1e-12 { 1.0 } else { s + h };
            // Richardson: the half-step result plus its error estimate (fifth order).
            nodes.push((s, &half + (&half - &full) / 15.0));
        }
        let factor = if err > 0.0 {
            0.9 * (STEP_TOL / err).powf(0.2)
        } else {
            4.0
        };
        h *= factor.clamp(0.2, 4.0);
    }
    Ok((nodes, true))
}

/// The position on the accepted path at `s`: one RK4 step from the accepted node at or
/// below `s` (the nodes are spaced so that such a step meets [`STEP_TOL`]).
fn position_at(
    task: &mut Task<'_>,
    nodes: &[Node],
    s: f64,
    reference: &Reference,
) -> Result<Option<DVector<f64>>, PlanError> {
    let i = nodes.partition_point(|(si, _)| *si <= s).saturating_sub(1);
    let (si, q) = &nodes[i];
    let h = s - si;
    if h <= 0.0 {
        return Ok(Some(q.clone()));
    }
    rk4_step(task, *si, q, h, reference)
}

/// What the kernel flow gave.
#[derive(Debug)]
pub(super) enum FlowOutcome {
    /// An initial control.
    Control(Controls),
    /// The flow stopped short of the goal, for this reason.
    Stalled(FlowStall),
    /// No control: the arm has no more null directions than task axes, or the fit broke
    /// down.
    None,
}

/// An initial control of `basis` Legendre polynomials per joint from the kernel flow from
/// `q0` along `reference` (see the module docs), or why the flow stopped, or nothing where
/// the arm has no more null directions than task axes.
pub(super) fn kernel_flow_control(
    task: &mut Task<'_>,
    q0: &[f64],
    reference: &Reference,
    basis: usize,
) -> Result<FlowOutcome, PlanError> {
    let n = q0.len();
    let (_, nb) = task.kin.task_and_null(q0)?;
    if nb.ncols() <= task.dims {
        return Ok(FlowOutcome::None);
    }
    let nodes = match integrate(task, q0, reference)? {
        Ok(nodes) => nodes,
        Err(stall) => return Ok(FlowOutcome::Stalled(stall)),
    };
    // Legendre coefficients c_k = ∫₀¹ q'(s) φ_k(s) ds by composite Simpson on uniform nodes.
    let mut c = DMatrix::<f64>::zeros(n, basis);
    let mut phi = vec![0.0; basis];
    for i in 0..=FIT_NODES {
        let s = i as f64 / FIT_NODES as f64;
        let Some(q) = position_at(task, &nodes, s, reference)? else {
            return Ok(FlowOutcome::None);
        };
        let Some(dq) = rate(task, s, q.as_slice(), reference)? else {
            return Ok(FlowOutcome::None);
        };
        let weight = if i == 0 || i == FIT_NODES {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        } / (3.0 * FIT_NODES as f64);
        legendre_basis(s, &mut phi);
        for (k, p) in phi.iter().enumerate() {
            for j in 0..n {
                c[(j, k)] += weight * p * dq[j];
            }
        }
    }
    let mut coefficients = vec![0.0; n * basis];
    for k in 0..basis {
        for j in 0..n {
            coefficients[k * n + j] = c[(j, k)];
        }
    }
    Ok(FlowOutcome::Control(Controls {
        n,
        k: basis,
        c: coefficients,
    }))
}
