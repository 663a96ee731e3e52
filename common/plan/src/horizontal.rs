//! Horizontal joint paths: curves whose tangent lies in `Ker(Z2)` at every point, so that the
//! motion never disturbs the spacecraft attitude (at zero momentum).
//!
//! A path is the flow of `dq/ds = P(q) w(s)`, `s ∈ [0, 1]`, from a start `q₀`, where
//! `P(q)` is the orthogonal projector onto `Ker(Z2(q))` ([`HorizontalField`]) and the
//! *control* `w(s) ∈ Rⁿ` is a
//! polynomial: `w(s) = Σₖ cₖ φₖ(s)`, `φₖ(s) = √(2k+1) Pₖ(2s − 1)` the Legendre polynomials,
//! orthonormal on `[0, 1]` (so `Σₖ |cₖ|² = ∫₀¹ |w|² ds`). Whatever the coefficients, every
//! tangent is in `Ker(Z2)`: the attitude disturbance `Z2 q'` is zero up to rounding.
//!
//! The flow is integrated by classical RK4 with `M` equal steps; the path *is* this discrete
//! flow (nodes `q_i` at `s_i = i/M`, a partial RK4 step from the node below for any other
//! `s`), so the planner's endpoint and the sampled trajectory agree exactly. The sensitivity
//! `S = ∂q/∂c` (n × Kn) is integrated alongside by the variational equation
//! `S' = D_q(P w) S + P Φ(s)` (`D_q` by forward differences, `Φ = [φ₀ I … φ_{K−1} I]`), for
//! the planner's Newton steps.

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::{JointState, RANK_RELATIVE_TOLERANCE, Workspace, evaluate};
use edm_model::Model;
use nalgebra::DMatrix;

use crate::error::PlanError;
use crate::path::{JointPath, PathPoint};

/// Step of the forward differences of the vector field (rad).
const FD_STEP: f64 = 1e-7;

/// `φ₀(s) … φ_{K−1}(s)`: the shifted Legendre polynomials, orthonormal on `[0, 1]`.
pub fn legendre_basis(s: f64, out: &mut [f64]) {
    let x = 2.0 * s - 1.0;
    let (mut p_prev, mut p) = (0.0, 1.0);
    for (k, o) in out.iter_mut().enumerate() {
        *o = (2.0 * k as f64 + 1.0).sqrt() * p;
        let kf = k as f64;
        let next = ((2.0 * kf + 1.0) * x * p - kf * p_prev) / (kf + 1.0);
        p_prev = p;
        p = next;
    }
}

/// The control `w(s) = Σₖ cₖ φₖ(s)` of a horizontal path: `k` basis functions, each with a
/// coefficient vector of `n` joints (rad per unit `s`), stored `c[k·n + j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    pub n: usize,
    pub k: usize,
    pub c: Vec<f64>,
}

impl Controls {
    /// A constant control `w(s) = w` (only `c₀` non-zero; `φ₀ = 1`).
    pub fn constant(w: &[f64], k: usize) -> Controls {
        let n = w.len();
        let mut c = vec![0.0; n * k.max(1)];
        c[..n].copy_from_slice(w);
        Controls { n, k: k.max(1), c }
    }

    /// `w(s)` into `out` (n); `phi` is scratch of length `k`.
    pub fn eval(&self, s: f64, phi: &mut [f64], out: &mut [f64]) {
        legendre_basis(s, phi);
        out.fill(0.0);
        for (kk, p) in phi.iter().enumerate() {
            for j in 0..self.n {
                out[j] += self.c[kk * self.n + j] * p;
            }
        }
    }

    /// `(∫₀¹ |w|² ds)^½`: the coefficient norm.
    pub fn norm(&self) -> f64 {
        self.c.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

/// The vector field `P(q) w`, evaluated with the kernel.
///
/// `P w = w − Qᵀ (Q w)` with `Q` an orthonormal basis of the row space of `Z2(q)` (modified
/// Gram–Schmidt on its three rows; a row whose remainder is at most
/// [`edm_dynamics::RANK_RELATIVE_TOLERANCE`] times the largest row norm is dependent and
/// dropped, the kernel's rank rule). This is the projector onto `Ker(Z2)` — the same as
/// `N Nᵀ` with the kernel's null basis `N`, without its SVD.
#[derive(Debug, Clone)]
pub struct HorizontalField<'m> {
    model: &'m Model,
    ws: Workspace,
    zeros: Vec<f64>,
    /// Orthonormal rows of the row space of `Z2` at the last `q` (up to 3, each n long).
    rows: Vec<Vec<f64>>,
    rank: usize,
}

impl<'m> HorizontalField<'m> {
    pub fn new(model: &'m Model) -> HorizontalField<'m> {
        let n = model.dof();
        HorizontalField {
            model,
            ws: Workspace::new(model),
            zeros: vec![0.0; n],
            rows: vec![vec![0.0; n]; 3],
            rank: 0,
        }
    }

    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Row-space basis of `Z2(q)` into `self.rows[..self.rank]`.
    fn factor(&mut self, q: &[f64]) -> Result<(), PlanError> {
        disturbance_matrix(self.model, &mut self.ws, q)?;
        let z2 = self.ws.z2();
        let n = q.len();
        let largest = (0..3)
            .map(|r| (0..n).map(|j| z2[(r, j)] * z2[(r, j)]).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        self.rank = 0;
        if largest == 0.0 {
            return Ok(());
        }
        for r in 0..3 {
            let mut v: Vec<f64> = (0..n).map(|j| z2[(r, j)]).collect();
            for b in &self.rows[..self.rank] {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > RANK_RELATIVE_TOLERANCE * largest {
                let k = self.rank;
                for (o, x) in self.rows[k].iter_mut().zip(&v) {
                    *o = x / norm;
                }
                self.rank += 1;
            }
        }
        Ok(())
    }

    /// `out = P(q) w`.
    pub fn project(&mut self, q: &[f64], w: &[f64], out: &mut [f64]) -> Result<(), PlanError> {
        self.factor(q)?;
        out.copy_from_slice(w);
        for b in &self.rows[..self.rank] {
            let d: f64 = w.iter().zip(b).map(|(x, y)| x * y).sum();
            out.iter_mut().zip(b).for_each(|(o, y)| *o -= d * y);
        }
        Ok(())
    }

    /// `P(q)` (n×n) after [`HorizontalField::project`] at the same `q`.
    fn projector(&self) -> DMatrix<f64> {
        let n = self.zeros.len();
        let mut p = DMatrix::identity(n, n);
        for b in &self.rows[..self.rank] {
            for i in 0..n {
                for j in 0..n {
                    p[(i, j)] -= b[i] * b[j];
                }
            }
        }
        p
    }

    /// `|Z2(q) v|` (rad per unit of `v`).
    pub fn disturbance_rate(&mut self, q: &[f64], v: &[f64]) -> Result<f64, PlanError> {
        evaluate(
            self.model,
            &mut self.ws,
            JointState {
                q,
                qd: v,
                qdd: &self.zeros,
            },
        )?;
        Ok(self.ws.omega_b().norm())
    }
}

/// Scratch for one RK4 step.
#[derive(Debug, Clone)]
struct Rk4 {
    w: Vec<f64>,
    phi: Vec<f64>,
    k: [Vec<f64>; 4],
    y: Vec<f64>,
}

impl Rk4 {
    fn new(n: usize, k: usize) -> Rk4 {
        Rk4 {
            w: vec![0.0; n],
            phi: vec![0.0; k],
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            y: vec![0.0; n],
        }
    }

    /// `f(s, q) = P(q) w(s)` into `out`.
    fn field(
        &mut self,
        field: &mut HorizontalField<'_>,
        controls: &Controls,
        s: f64,
        q: &[f64],
        out: &mut [f64],
    ) -> Result<(), PlanError> {
        controls.eval(s, &mut self.phi, &mut self.w);
        field.project(q, &self.w, out)
    }

    /// One RK4 step of size `h` from `(s, q)`, into `out`.
    fn step(
        &mut self,
        field: &mut HorizontalField<'_>,
        controls: &Controls,
        s: f64,
        q: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Result<(), PlanError> {
        let n = q.len();
        let mut k = std::mem::take(&mut self.k);
        let mut y = std::mem::take(&mut self.y);
        let result = (|| {
            self.field(field, controls, s, q, &mut k[0])?;
            for i in 0..n {
                y[i] = q[i] + 0.5 * h * k[0][i];
            }
            self.field(field, controls, s + 0.5 * h, &y, &mut k[1])?;
            for i in 0..n {
                y[i] = q[i] + 0.5 * h * k[1][i];
            }
            self.field(field, controls, s + 0.5 * h, &y, &mut k[2])?;
            for i in 0..n {
                y[i] = q[i] + h * k[2][i];
            }
            self.field(field, controls, s + h, &y, &mut k[3])?;
            for i in 0..n {
                out[i] = q[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            }
            Ok(())
        })();
        self.k = k;
        self.y = y;
        result
    }
}

/// The RK4 nodes `q_i`, `i = 0..=steps`, of the flow from `q0`.
pub fn flow_nodes(
    field: &mut HorizontalField<'_>,
    controls: &Controls,
    q0: &[f64],
    steps: usize,
) -> Result<Vec<Vec<f64>>, PlanError> {
    let n = q0.len();
    let h = 1.0 / steps as f64;
    let mut rk = Rk4::new(n, controls.k);
    let mut nodes = Vec::with_capacity(steps + 1);
    nodes.push(q0.to_vec());
    let mut next = vec![0.0; n];
    for i in 0..steps {
        rk.step(field, controls, i as f64 * h, &nodes[i], h, &mut next)?;
        if next.iter().any(|v| !v.is_finite()) {
            return Err(PlanError::IntegrationFailed { s: i as f64 * h });
        }
        nodes.push(next.clone());
    }
    Ok(nodes)
}

/// The RK4 nodes of a flow with their sensitivities.
#[derive(Debug, Clone)]
pub struct SensitiveFlow {
    /// `q_i` at `s_i = i/M` (rad).
    pub nodes: Vec<Vec<f64>>,
    /// `∂q_i/∂c` (n × Kn) at every node.
    pub sens: Vec<DMatrix<f64>>,
}

impl SensitiveFlow {
    /// `q(1)`.
    pub fn end(&self) -> &[f64] {
        self.nodes.last().map_or(&[], Vec::as_slice)
    }
    /// `∂q(1)/∂c`.
    pub fn end_sensitivity(&self) -> Option<&DMatrix<f64>> {
        self.sens.last()
    }
}

/// The nodes `q_i` and their sensitivities `∂q_i/∂c` (n × Kn), integrated by RK4 on the
/// augmented system `(q, S)` (the `q` part is exactly [`flow_nodes`]).
pub fn flow_with_sensitivity(
    field: &mut HorizontalField<'_>,
    controls: &Controls,
    q0: &[f64],
    steps: usize,
) -> Result<SensitiveFlow, PlanError> {
    let n = q0.len();
    let p = controls.n * controls.k;
    let h = 1.0 / steps as f64;
    let mut rk = Rk4::new(n, controls.k);
    let mut q = q0.to_vec();
    let mut s_mat = DMatrix::<f64>::zeros(n, p);
    let mut out = SensitiveFlow {
        nodes: Vec::with_capacity(steps + 1),
        sens: Vec::with_capacity(steps + 1),
    };
    out.nodes.push(q.clone());
    out.sens.push(s_mat.clone());
    // Stage derivative of (q, S) at (s, q, S).
    let stage = |rk: &mut Rk4,
                 field: &mut HorizontalField<'_>,
                 s: f64,
                 q: &[f64],
                 sm: &DMatrix<f64>|
     -> Result<(Vec<f64>, DMatrix<f64>), PlanError> {
        let mut f = vec![0.0; n];
        rk.field(field, controls, s, q, &mut f)?;
        let proj = field.projector();
        let phi = rk.phi.clone();
        let w = rk.w.clone();
        // D_q f by forward differences.
        let mut jac = DMatrix::<f64>::zeros(n, n);
        let mut qp = q.to_vec();
        let mut fp = vec![0.0; n];
        for j in 0..n {
            qp[j] = q[j] + FD_STEP;
            field.project(&qp, &w, &mut fp)?;
            for i in 0..n {
                jac[(i, j)] = (fp[i] - f[i]) / FD_STEP;
            }
            qp[j] = q[j];
        }
        let mut ds = &jac * sm;
        for (kk, ph) in phi.iter().enumerate() {
            for j in 0..n {
                for i in 0..n {
                    ds[(i, kk * n + j)] += proj[(i, j)] * ph;
                }
            }
        }
        Ok((f, ds))
    };
    for step in 0..steps {
        let s = step as f64 * h;
        let (k1, m1) = stage(&mut rk, field, s, &q, &s_mat)?;
        let y: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * k1[i]).collect();
        let (k2, m2) = stage(&mut rk, field, s + 0.5 * h, &y, &(&s_mat + &m1 * (0.5 * h)))?;
        let y: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * k2[i]).collect();
        let (k3, m3) = stage(&mut rk, field, s + 0.5 * h, &y, &(&s_mat + &m2 * (0.5 * h)))?;
        let y: Vec<f64> = (0..n).map(|i| q[i] + h * k3[i]).collect();
        let (k4, m4) = stage(&mut rk, field, s + h, &y, &(&s_mat + &m3 * h))?;
        for i in 0..n {
            q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s_mat += (m1 + m2 * 2.0 + m3 * 2.0 + m4) * (h / 6.0);
        if q.iter().any(|v| !v.is_finite()) {
            return Err(PlanError::IntegrationFailed { s });
        }
        out.nodes.push(q.clone());
        out.sens.push(s_mat.clone());
    }
    Ok(out)
}

/// A horizontal path: the discrete RK4 flow of its controls from a start, over `s ∈ [0, 1]`.
#[derive(Debug, Clone)]
pub struct HorizontalPath<'m> {
    field: HorizontalField<'m>,
    controls: Controls,
    nodes: Vec<Vec<f64>>,
    rk: Rk4,
}

impl<'m> HorizontalPath<'m> {
    /// Integrates the flow of `controls` from `q0` with `steps` RK4 steps.
    pub fn new(
        model: &'m Model,
        controls: Controls,
        q0: &[f64],
        steps: usize,
    ) -> Result<HorizontalPath<'m>, PlanError> {
        if controls.n != model.dof() || q0.len() != model.dof() {
            return Err(PlanError::WrongLength {
                what: "horizontal path controls",
                expected: model.dof(),
                got: controls.n.min(q0.len()),
            });
        }
        if steps == 0 {
            return Err(PlanError::NotPositive("RK4 steps"));
        }
        let mut field = HorizontalField::new(model);
        let nodes = flow_nodes(&mut field, &controls, q0, steps)?;
        let rk = Rk4::new(model.dof(), controls.k);
        Ok(HorizontalPath {
            field,
            controls,
            nodes,
            rk,
        })
    }

    /// The RK4 nodes `q(i/M)`, `i = 0..=M` (rad).
    pub fn nodes(&self) -> &[Vec<f64>] {
        &self.nodes
    }

    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// `q(1)` (rad).
    pub fn end(&self) -> &[f64] {
        self.nodes.last().map_or(&[], Vec::as_slice)
    }

    /// `q(s)`: a partial RK4 step from the node at or below `s` (exactly the node at nodes).
    fn position(&mut self, s: f64, out: &mut [f64]) -> Result<(), PlanError> {
        let steps = self.nodes.len() - 1;
        let s = s.clamp(0.0, 1.0);
        let i = ((s * steps as f64).floor() as usize).min(steps);
        let s_i = i as f64 / steps as f64;
        let h = s - s_i;
        if h <= 0.0 {
            out.copy_from_slice(&self.nodes[i]);
            return Ok(());
        }
        let node = self.nodes[i].clone();
        self.rk
            .step(&mut self.field, &self.controls, s_i, &node, h, out)
    }
}

impl JointPath for HorizontalPath<'_> {
    fn length(&self) -> f64 {
        1.0
    }

    /// `q(s)`, `dq/ds = P(q) w(s)` (exactly horizontal at the returned `q`) and `d²q/ds²` by
    /// a central difference along the flow.
    fn sample(&mut self, s_values: &[f64]) -> Result<Vec<PathPoint>, PlanError> {
        let n = self.controls.n;
        let mut out = Vec::with_capacity(s_values.len());
        let (mut q, mut dq, mut fa, mut fb, mut probe) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        for &s in s_values {
            self.position(s, &mut q)?;
            let s = s.clamp(0.0, 1.0);
            self.rk
                .field(&mut self.field, &self.controls, s, &q, &mut dq)?;
            let eps = 1e-5;
            for i in 0..n {
                probe[i] = q[i] + eps * dq[i];
            }
            self.rk
                .field(&mut self.field, &self.controls, s + eps, &probe, &mut fa)?;
            for i in 0..n {
                probe[i] = q[i] - eps * dq[i];
            }
            self.rk
                .field(&mut self.field, &self.controls, s - eps, &probe, &mut fb)?;
            out.push(PathPoint {
                q: q.clone(),
                dq: dq.clone(),
                ddq: (0..n).map(|i| (fa[i] - fb[i]) / (2.0 * eps)).collect(),
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn legendre_basis_is_orthonormal_on_the_unit_interval() {
        // Gauss–Legendre would be exact; composite Simpson with 2000 intervals is plenty.
        let k = 6;
        let m = 2000;
        let mut gram = vec![0.0; k * k];
        let mut phi = vec![0.0; k];
        for i in 0..=m {
            let s = i as f64 / m as f64;
            let w = if i == 0 || i == m {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            } / (3.0 * m as f64);
            legendre_basis(s, &mut phi);
            for a in 0..k {
                for b in 0..k {
                    gram[a * k + b] += w * phi[a] * phi[b];
                }
            }
        }
        for a in 0..k {
            for b in 0..k {
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!((gram[a * k + b] - expect).abs() < 1e-9, "{a} {b}");
            }
        }
    }
}
