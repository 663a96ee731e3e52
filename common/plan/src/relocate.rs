//! Spacecraft relocation (paper Figs. 6–7), for planar two-joint systems: rotate the whole
//! system by `θ` about the start end-effector point `x_I` (the EDM is unchanged, because it
//! lives in spacecraft axes, and so is the start configuration I), so that the goal's joint
//! configuration `F(θ)` — inverse kinematics of the goal point in the rotated spacecraft
//! frame — lies on the zero-disturbance line through I; then move along that line.
//!
//! The line is traced once (edm-map); `F(θ)` is followed by continuation on both elbow
//! branches over `θ ∈ [−π, π]`; sign changes of the signed distance from `F(θ)` to the line
//! bracket the roots, and a 2-D Newton on `(θ, σ)` solves `γ(σ) = F(θ)` (`γ` the line by arc
//! length `σ` from I, re-integrated for each iterate) to 1e-12 rad. The root with the
//! smallest `|θ|` (least relocation) is taken.

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::{frame_jacobian_fixed_base, frame_placement_b};
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_lines::{LineTracer, MapSlice, TraceOptions};
use edm_model::{FrameIndex, Model};
use nalgebra::{DMatrix, Matrix2, Vector2, Vector3};
use serde::Serialize;

use crate::error::PlanError;
use crate::path::{OdePath, Rhs, dist};
use crate::pose::{PlanarPose, SpacecraftPose};
use crate::zero::ZERO_TOL;

/// One root: rotation, signed arc along the line, residual.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RelocationCandidate {
    pub theta_rad: f64,
    pub line_arc_rad: f64,
    pub residual_rad: f64,
}

/// The chosen relocation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelocationReport {
    /// Rotation about the start end-effector point (rad, about inertial z).
    pub theta_rad: f64,
    /// `|γ(σ) − F(θ)|` (rad): the goal's distance from the start's zero-disturbance line.
    pub residual_rad: f64,
    /// Signed arc length along the line from I to F' (rad).
    pub line_arc_rad: f64,
    /// F': the goal configuration after relocation (rad).
    pub goal_q: Vec<f64>,
    /// The spacecraft pose before and after relocation.
    pub pose_before: PlanarPose,
    pub pose_after: PlanarPose,
    pub start_ee_n: [f64; 3],
    pub goal_ee_n: [f64; 3],
    pub candidates: Vec<RelocationCandidate>,
}

struct Ik<'m> {
    model: &'m Model,
    frame: FrameIndex,
    ws: Workspace,
    jac: DMatrix<f64>,
}

impl Ik<'_> {
    fn ee_b(&mut self, q: &[f64]) -> Result<Vector3<f64>, PlanError> {
        disturbance_matrix(self.model, &mut self.ws, q)?;
        Ok(frame_placement_b(self.model, &self.ws, self.frame)?.pos)
    }
    /// Newton on the planar position `target_b` (x, y) from `q0`.
    fn solve(
        &mut self,
        q0: &[f64],
        target_b: &Vector3<f64>,
    ) -> Result<Option<Vec<f64>>, PlanError> {
        let mut q = q0.to_vec();
        for _ in 0..40 {
            let p = self.ee_b(&q)?;
            let e = Vector2::new(target_b.x - p.x, target_b.y - p.y);
            if e.norm() < 1e-13 {
                return Ok(Some(q));
            }
            frame_jacobian_fixed_base(self.model, &self.ws, self.frame, &mut self.jac)?;
            let j = Matrix2::new(
                self.jac[(0, 0)],
                self.jac[(0, 1)],
                self.jac[(1, 0)],
                self.jac[(1, 1)],
            );
            let Some(inv) = j.try_inverse() else {
                return Ok(None);
            };
            let mut dq = inv * e;
            if dq.norm() > 0.3 {
                dq *= 0.3 / dq.norm();
            }
            q[0] += dq[0];
            q[1] += dq[1];
        }
        Ok(None)
    }
}

/// Relocation and the path along the start's zero-disturbance line.
pub fn relocate_path<'m>(
    model: &'m Model,
    from: &[f64],
    goal_n: Vector3<f64>,
    pose0: SpacecraftPose,
    frame: FrameIndex,
    goal_hint: Option<&[f64]>,
) -> Result<(OdePath<Rhs<'m>>, RelocationReport, SpacecraftPose), PlanError> {
    if model.dof() != 2 || !model.is_planar_about_z() {
        return Err(PlanError::Unsupported {
            method: "relocate",
            needs: "a planar (about z) model with 2 joints".to_owned(),
        });
    }
    if model.frames().get(frame).is_none() {
        return Err(PlanError::UnknownFrame(frame));
    }
    let mut ik = Ik {
        model,
        frame,
        ws: Workspace::new(model),
        jac: DMatrix::zeros(6, 2),
    };
    let x_i = pose0.to_inertial(&ik.ee_b(from)?);
    let body_target = |theta: f64| pose0.rotated_about_z(&x_i, theta).to_body(&goal_n);

    // The start's zero-disturbance line.
    let slice = MapSlice::within_limits(model, &[0, 1], from.to_vec(), std::f64::consts::PI)?;
    let mut opts = TraceOptions::for_slice(&slice);
    opts.tol.h_max = slice.diagonal() / 400.0;
    let mut tracer = LineTracer::new(model, &slice, opts)?;
    let seed = [from[0], from[1]];
    let line = tracer.trace_line(seed)?;
    let pts = &line.points;
    let si = line.seed_index;
    let t0 = if si + 1 < pts.len() {
        [pts[si + 1][0] - pts[si][0], pts[si + 1][1] - pts[si][1]]
    } else {
        [pts[si][0] - pts[si - 1][0], pts[si][1] - pts[si - 1][1]]
    };
    let t0 = tracer.direction_along(seed, t0)?;
    // Signed distance of q to the polyline and the arc of its nearest point.
    let signed = |q: &[f64]| -> (f64, f64) {
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for k in 0..pts.len().saturating_sub(1) {
            let (a, b) = (pts[k], pts[k + 1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l2 = dx * dx + dy * dy;
            if l2 == 0.0 {
                continue;
            }
            let u = (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2).clamp(0.0, 1.0);
            let (px, py) = (a[0] + u * dx, a[1] + u * dy);
            let d = (q[0] - px).hypot(q[1] - py);
            if d < best.0 {
                let side = dx * (q[1] - a[1]) - dy * (q[0] - a[0]);
                best = (
                    d,
                    side.signum() * d,
                    line.arc[k] + u * (line.arc[k + 1] - line.arc[k]),
                );
            }
        }
        (best.1, best.2)
    };

    // Branches of F(θ) at θ = 0.
    let hint = match goal_hint {
        Some(h) => h.to_vec(),
        None => from.to_vec(),
    };
    let mut starts = Vec::new();
    for guess in [
        hint.clone(),
        vec![hint[0], -hint[1]],
        vec![hint[0] + 1.0, -hint[1] - 1.0],
    ] {
        if let Some(q) = ik.solve(&guess, &body_target(0.0))?
            && starts.iter().all(|s: &Vec<f64>| dist(s, &q) > 1e-6)
        {
            starts.push(q);
        }
    }
    const STEPS: usize = 360;
    let dtheta = std::f64::consts::PI / STEPS as f64;
    let mut brackets = Vec::new();
    for s in &starts {
        for dir in [1.0, -1.0] {
            let mut q = s.clone();
            let mut prev: Option<(f64, Vec<f64>, f64, f64)> = None;
            for k in 0..=STEPS {
                let theta = dir * k as f64 * dtheta;
                let Some(next) = ik.solve(&q, &body_target(theta))? else {
                    break;
                };
                q = next;
                let (d, arc) = signed(&q);
                if let Some((pt, pq, pd, _)) = &prev
                    && pd.signum() != d.signum()
                    && pd.abs() + d.abs() < 3.0 * dist(pq, &q) + 1e-9
                {
                    brackets.push((0.5 * (pt + theta), q.clone(), arc));
                }
                prev = Some((theta, q.clone(), d, arc));
            }
        }
    }

    // Newton on (θ, σ).
    let gamma =
        |tracer: &mut LineTracer<'_>, sigma: f64| -> Result<([f64; 2], [f64; 2]), PlanError> {
            let init = if sigma >= 0.0 { t0 } else { [-t0[0], -t0[1]] };
            let p = if sigma.abs() > 0.0 {
                tracer.integrate_arcs(seed, init, &[sigma.abs()])?[0]
            } else {
                seed
            };
            // Tangent along increasing σ: align with the polyline's direction near p.
            let (_, arc) = signed(&p);
            let k = line
                .arc
                .partition_point(|&a| a <= arc)
                .clamp(1, pts.len() - 1);
            let r = [pts[k][0] - pts[k - 1][0], pts[k][1] - pts[k - 1][1]];
            Ok((p, tracer.direction_along(p, r)?))
        };
    let mut candidates = Vec::new();
    for (theta0, q0, arc0) in brackets {
        let (mut theta, mut sigma, mut qf) = (theta0, arc0, q0);
        let mut residual = f64::INFINITY;
        for _ in 0..40 {
            let Some(q) = ik.solve(&qf, &body_target(theta))? else {
                break;
            };
            qf = q;
            let (g, tangent) = gamma(&mut tracer, sigma)?;
            let r = Vector2::new(g[0] - qf[0], g[1] - qf[1]);
            residual = r.norm();
            if residual < 1e-12 {
                break;
            }
            let e = 1e-7;
            let (Some(qa), Some(qb)) = (
                ik.solve(&qf, &body_target(theta + e))?,
                ik.solve(&qf, &body_target(theta - e))?,
            ) else {
                break;
            };
            let dq = [(qa[0] - qb[0]) / (2.0 * e), (qa[1] - qb[1]) / (2.0 * e)];
            let j = Matrix2::new(-dq[0], tangent[0], -dq[1], tangent[1]);
            let Some(inv) = j.try_inverse() else {
                break;
            };
            let step = inv * r;
            theta -= step[0];
            sigma -= step[1];
        }
        if residual < 1e-9 && theta.abs() <= std::f64::consts::PI + 1e-9 {
            candidates.push((
                RelocationCandidate {
                    theta_rad: theta,
                    line_arc_rad: sigma,
                    residual_rad: residual,
                },
                qf,
            ));
        }
    }
    candidates.sort_by(|a, b| a.0.theta_rad.abs().total_cmp(&b.0.theta_rad.abs()));
    let Some((best, goal_q)) = candidates.first().cloned() else {
        return Err(PlanError::NoRelocation);
    };
    let (end, _) = gamma(&mut tracer, best.line_arc_rad)?;
    let pose1 = pose0.rotated_about_z(&x_i, best.theta_rad);
    let report = RelocationReport {
        theta_rad: best.theta_rad,
        residual_rad: best.residual_rad,
        line_arc_rad: best.line_arc_rad,
        goal_q: goal_q.clone(),
        pose_before: pose0.planar_report(),
        pose_after: pose1.planar_report(),
        start_ee_n: [x_i.x, x_i.y, x_i.z],
        goal_ee_n: [goal_n.x, goal_n.y, goal_n.z],
        candidates: candidates.iter().map(|c| c.0).collect(),
    };

    // The path: the line from I, oriented towards F', by arc length.
    let mut ws = Workspace::new(model);
    let zeros = [0.0; 2];
    let mut reference = if best.line_arc_rad >= 0.0 {
        t0
    } else {
        [-t0[0], -t0[1]]
    };
    let rhs = move |q: &[f64], dq: &mut [f64]| -> Result<(), PlanError> {
        evaluate(
            model,
            &mut ws,
            JointState {
                q,
                qd: &zeros,
                qdd: &zeros,
            },
        )?;
        let nb = ws.null_basis();
        if nb.ncols() != 1 {
            return Err(PlanError::IntegrationFailed { s: f64::NAN });
        }
        let mut d = [nb[(0, 0)], nb[(1, 0)]];
        if d[0] * reference[0] + d[1] * reference[1] < 0.0 {
            d = [-d[0], -d[1]];
        }
        reference = d;
        dq[0] = d[0];
        dq[1] = d[1];
        Ok(())
    };
    Ok((
        OdePath {
            start: from.to_vec(),
            length: best.line_arc_rad.abs(),
            rhs: Box::new(rhs),
            tol: ZERO_TOL,
            finish: Some(end.to_vec()),
        },
        report,
        pose1,
    ))
}
