//! Forward dynamics of spacecraft (6 DOF) + arm (n joints) + reaction-wheel rotors (m).
//!
//! # State
//! Attitude `q_nb` (unit quaternion w, x, y, z; body axes → inertial axes), position `r_n` of
//! the spacecraft frame origin (inertial axes), the twist `[v_b; ω_b]` of the spacecraft frame
//! (body axes, linear first — the kernel's `ν = [v_b, ω_b, q̇]`), joint positions and rates
//! `q, q̇`, and rotor speeds `Ω_k` relative to the spacecraft.
//!
//! # Equations without wheels
//! From the kernel: `H(q) ν̇ + C(q, ν) ν = [f_b; n_b; τ]` (no gravity: orbit), `f_b, n_b` the
//! external force and moment on the spacecraft at its frame origin (body axes), `τ` the joint
//! efforts, `ν̇`'s base part the time derivative of the body-axes twist. Kinematics:
//! `q̇_nb = ½ q_nb ⊗ (0, ω_b)`, `ṙ_n = R(q_nb) v_b`.
//!
//! # Reaction wheels (derivation)
//! Rotor k is axisymmetric about the unit axis `g_k` (fixed in the body), spin inertia `J_k`,
//! centre of mass fixed in the body. Its mass and its full inertia *as if locked* are part of
//! the spacecraft body of the model (so `H` is the locked-rotor inertia matrix); `Ω_k` is its
//! speed relative to the body, and its absolute spin rate is `g_k·ω + Ω_k`.
//!
//! 1. Kinetic energy: `T = ½ νᵀHν + Σ_k ½ J_k[(g_k·ω + Ω_k)² − (g_k·ω)²]
//!    = ½ νᵀHν + ω·h_r + ½ Σ_k J_k Ω_k²`, with `h_r = Σ_k J_k Ω_k g_k = G J Ω` the rotors'
//!    relative angular momentum (body axes). It adds no linear momentum.
//! 2. Momentum: the system's spatial momentum about the spacecraft origin becomes
//!    `p = H_base ν + [0; h_r]`. Its balance in the moving body frame,
//!    `ṗ + ν_b ×* p = [f_b; n_b]`, gains `[0; ḣ_r + ω × h_r]` (`ν_b ×* [0; h] = [0; ω × h]`):
//!    `ω × h_r` is the rotors' gyroscopic coupling, `ḣ_r = G J Ω̇` since `g_k` is fixed in the
//!    body. The joint rows do not change (the rotors ride on the spacecraft, not on the arm).
//! 3. Rotor spin axis: `J_k (g_k·ω̇ + Ω̇_k) = u_k` — the motor torque `u_k` acts on the rotor
//!    about `g_k`, its reaction `−u_k g_k` on the body. No gyroscopic term: for an axisymmetric
//!    rotor `(ω × g_k)·L_k = 0`.
//! 4. Together, with `E = [0; G J; 0]` ((6+n)×m) the augmented system is symmetric, with mass
//!    matrix `[[H, E], [Eᵀ, J]]` (the Hessian of `T`):
//!    `H ν̇ + E Ω̇ + C ν + [0; ω × h_r; 0] = [f_b; n_b; τ]`, `Eᵀ ν̇ + J Ω̇ = u`.
//! 5. Eliminating `Ω̇ = J⁻¹u − Gᵀω̇`:
//!    `(H − diag(0, G J Gᵀ, 0)) ν̇ = [f_b; n_b; τ] − C ν − [0; ω × h_r + G u; 0]` — the body
//!    feels `−G u`, and its effective inertia loses the rotors' spin inertia (the Schur
//!    complement of the SPD augmented matrix: positive definite).
//!
//! Energy: `dT/dt = f_b·v_b + n_b·ω_b + τ·q̇ + u·Ω` (the generalized forces' power).
//! Total momentum in inertial axes: `p_n = R p_lin`, `L_n = R p_ang + r_n × p_n` (about the
//! inertial origin). The tests check both balances.
//!
//! # Prescribed arm motion
//! `q, q̇, q̈` are given; the unknowns are the spacecraft acceleration `a_b` and the efforts.
//! The first six rows give `(A − diag(0, G J Gᵀ)) a_b = [f_b; n_b] − C_b − B q̈ − [0; ω × h_r + G u]`
//! (a 6×6 Cholesky solve), then the joint rows give the efforts the motion needs:
//! `τ = Bᵀ a_b + D q̈ + C_q`.
//!
//! # Tracking
//! `τ` is given; the whole `(6+n)` system is solved for `[a_b; q̈]`.
//!
//! # How the equations are solved
//! `plant::articulated` (the default, `integrator.dynamics = "articulated"`): the kernel's O(n)
//! passes with the rotor terms as the spacecraft's load — the articulated-body algorithm
//! for given efforts, the floating-base hybrid inverse dynamics for a prescribed `q̈`.
//! `plant::mass_matrix` (`"mass_matrix"`, the reference): build `H` and `C ν`, factor, as written
//! above. The two agree to ≈ κ(H) ε per evaluation (`tests/articulated_crosscheck.rs`).

mod articulated;
mod kept;
mod mass_matrix;

use edm_dynamics::{Workspace, crba::mass_matrix};
use edm_model::Model;
use nalgebra::{
    Cholesky, DMatrix, DVector, Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6,
};

use crate::config::Dynamics;
use crate::error::SimError;
use crate::motion::ArmMotion;
use articulated::LastEvaluation;
use edm_numeric::Side;
use kept::Kept;

/// Index of the angular rows in a linear-first twist or wrench (DESIGN.md §2).
pub const ANGULAR: std::ops::Range<usize> = 3..6;

/// Where each quantity lives in the flat state vector.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub n: usize,
    pub m: usize,
}

impl Layout {
    pub const QUAT: usize = 0;
    pub const POS: usize = 4;
    pub const VEL: usize = 7;
    pub const OMEGA: usize = 10;
    pub const Q: usize = 13;
    pub fn qd(&self) -> usize {
        Self::Q + self.n
    }
    pub fn speeds(&self) -> usize {
        Self::Q + 2 * self.n
    }
    /// ∫|ω_b| dt (rad)
    pub fn rot_dist(&self) -> usize {
        self.speeds() + self.m
    }
    /// ∫ τ·q̇ dt (J)
    pub fn work_joints(&self) -> usize {
        self.rot_dist() + 1
    }
    /// ∫ u·Ω dt (J)
    pub fn work_motors(&self) -> usize {
        self.rot_dist() + 2
    }
    /// ∫ (f_b·v_b + n_b·ω_b) dt (J)
    pub fn work_external(&self) -> usize {
        self.rot_dist() + 3
    }
    /// ∫ R f_b dt (N·s, inertial)
    pub fn impulse_lin(&self) -> usize {
        self.rot_dist() + 4
    }
    /// ∫ (r_n × R f_b + R n_b) dt (N·m·s, about the inertial origin)
    pub fn impulse_ang(&self) -> usize {
        self.rot_dist() + 7
    }
    pub fn len(&self) -> usize {
        self.rot_dist() + 10
    }
}

/// The rotors: unit axes `g_k` (body axes), spin inertias `J_k` (kg·m²).
#[derive(Debug, Clone)]
pub(crate) struct Rotors {
    pub axes: Vec<Vector3<f64>>,
    pub inertia: Vec<f64>,
    /// `G J Gᵀ` (kg·m², body axes).
    pub spin_inertia_b: Matrix3<f64>,
}

impl Rotors {
    pub fn new(axes: Vec<Vector3<f64>>, inertia: Vec<f64>) -> Rotors {
        let spin_inertia_b = axes
            .iter()
            .zip(&inertia)
            .map(|(g, j)| g * g.transpose() * *j)
            .sum();
        Rotors {
            axes,
            inertia,
            spin_inertia_b,
        }
    }
    pub fn none() -> Rotors {
        Rotors::new(Vec::new(), Vec::new())
    }
    pub fn len(&self) -> usize {
        self.axes.len()
    }
    /// `h_r = Σ J_k Ω_k g_k` (N·m·s, body axes).
    pub fn momentum_b(&self, speeds: &[f64]) -> Vector3<f64> {
        let mut h = Vector3::zeros();
        for k in 0..self.len() {
            h += self.axes[k] * (self.inertia[k] * speeds[k]);
        }
        h
    }
    /// `G u` (N·m, body axes).
    pub fn combine(&self, u: &[f64]) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        for k in 0..self.len() {
            s += self.axes[k] * u[k];
        }
        s
    }
}

/// Inputs held constant over a step.
#[derive(Debug, Clone)]
pub(crate) struct HeldInputs {
    /// Applied motor torques on the rotors (N·m), one per wheel.
    pub wheel_torque: Vec<f64>,
    /// External force on the spacecraft (N, body axes).
    pub force_b: Vector3<f64>,
    /// External moment about the spacecraft frame origin (N·m, body axes).
    pub moment_b: Vector3<f64>,
    /// Joint efforts (N·m or N), tracking mode.
    pub joint_effort: Vec<f64>,
}

impl HeldInputs {
    pub fn zero(n: usize, m: usize) -> HeldInputs {
        HeldInputs {
            wheel_torque: vec![0.0; m],
            force_b: Vector3::zeros(),
            moment_b: Vector3::zeros(),
            joint_effort: vec![0.0; n],
        }
    }
}

/// What drives the arm in a derivative evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) enum ArmDrive<'a> {
    /// `q(t)` imposed exactly; the efforts it needs are computed.
    Prescribed(&'a ArmMotion),
    /// `q, q̇` from the state and this `q̈` imposed (computed torque); efforts computed.
    Acceleration(&'a [f64]),
    /// The held joint efforts (tracking).
    Effort,
}

/// The dynamics of one model with one set of rotors; all buffers preallocated.
#[derive(Debug)]
pub(crate) struct Plant {
    pub layout: Layout,
    pub rotors: Rotors,
    dynamics: Dynamics,
    ws: Workspace,
    /// The hybrid inverse dynamics' workspace (articulated mode), apart from `ws` so that
    /// `ws` keeps the articulated inertias of the last `(q, ν)`.
    hybrid_ws: Workspace,
    /// The `(q, ν)` that `ws`'s articulated inertias belong to.
    aba_kept: Kept,
    /// The `q` that `hybrid_ws`'s composite inertias belong to.
    hybrid_kept: Kept,
    /// The `(ν, q̈)` that `hybrid_ws`'s held-spacecraft forces belong to (at the `q` of
    /// `hybrid_kept`; cleared when that changes).
    motion_kept: Kept,
    last: LastEvaluation,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// Joint efforts of the last evaluation (N·m or N).
    pub effort: Vec<f64>,
    nu: Vec<f64>,
    scratch_q: Vec<f64>,
    scratch_qd: Vec<f64>,
    full: DMatrix<f64>,
    full_rhs: DVector<f64>,
    /// The `q` that the workspace's `H` belongs to (`H` depends on `q` only).
    h_kept: Kept,
    /// The `(q, ν)` that the workspace's bias belongs to.
    bias_kept: Kept,
}

impl Plant {
    pub fn new(model: &Model, rotors: Rotors, dynamics: Dynamics) -> Plant {
        let n = model.dof();
        let m = rotors.len();
        Plant {
            layout: Layout { n, m },
            rotors,
            dynamics,
            ws: Workspace::new(model),
            hybrid_ws: Workspace::new(model),
            aba_kept: Kept::new(n + 6 + n),
            hybrid_kept: Kept::new(n),
            motion_kept: Kept::new(6 + n + n),
            last: LastEvaluation::default(),
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            effort: vec![0.0; n],
            nu: vec![0.0; 6 + n],
            scratch_q: vec![0.0; n],
            scratch_qd: vec![0.0; n],
            full: DMatrix::zeros(6 + n, 6 + n),
            full_rhs: DVector::zeros(6 + n),
            h_kept: Kept::new(n),
            bias_kept: Kept::new(n + 6 + n),
        }
    }

    /// Sets the joint rates in `x` to `new_qd` as an *impulsive* internal motion: an
    /// instantaneous joint impulse acts between bodies of the system and no motor acts
    /// impulsively on a rotor, so the system's momentum and each rotor's spin momentum
    /// `J_k (g_k·ω + Ω_k)` are unchanged. With `Δq̇ = new − old` that gives
    /// `(A − diag(0, G J Gᵀ)) Δν_b = −B Δq̇` for the spacecraft twist and `ΔΩ_k = −g_k·Δω`
    /// for the rotors (without rotors: `Δν_b = Z Δq̇`). Allocation-free.
    pub fn impulsive_rate_change(
        &mut self,
        model: &Model,
        x: &mut [f64],
        new_qd: &[f64],
    ) -> Result<(), SimError> {
        let l = self.layout;
        let (n, m) = (l.n, l.m);
        self.q.copy_from_slice(&x[Layout::Q..Layout::Q + n]);
        if !self.h_kept.holds(&[&self.q]) {
            self.h_kept.clear();
            mass_matrix(model, &mut self.ws, &self.q)?;
            self.h_kept.set(&[&self.q]);
        }
        let h = self.ws.mass_matrix();
        let mut a = Matrix6::zeros();
        for r in 0..6 {
            for c in 0..6 {
                a[(r, c)] = h[(r, c)];
            }
        }
        for r in 0..3 {
            for c in 0..3 {
                a[(3 + r, 3 + c)] -= self.rotors.spin_inertia_b[(r, c)];
            }
        }
        let mut rhs = Vector6::zeros();
        for j in 0..n {
            let dq = new_qd[j] - x[l.qd() + j];
            for r in 0..6 {
                rhs[r] -= h[(r, 6 + j)] * dq;
            }
        }
        let chol = Cholesky::new(a).ok_or(SimError::SingularDynamics)?;
        let dnu = chol.solve(&rhs);
        for c in 0..3 {
            x[Layout::VEL + c] += dnu[c];
            x[Layout::OMEGA + c] += dnu[3 + c];
        }
        let dw = Vector3::new(dnu[3], dnu[4], dnu[5]);
        for k in 0..m {
            x[l.speeds() + k] -= self.rotors.axes[k].dot(&dw);
        }
        x[l.qd()..l.qd() + n].copy_from_slice(new_qd);
        self.bias_kept.clear();
        Ok(())
    }

    /// `ẋ = f(t, x)` with the held inputs and the arm driven by `drive`.
    /// `at_state`: `x` is the stepping state, not an RK4 stage — then a prescribed motion
    /// supplies only `q̈` (`q, q̇` come from `x`, where they were set exactly).
    #[allow(clippy::too_many_arguments)]
    pub fn derivative(
        &mut self,
        model: &Model,
        t: f64,
        side: Side,
        x: &[f64],
        inputs: &HeldInputs,
        drive: ArmDrive<'_>,
        at_state: bool,
        xdot: &mut [f64],
    ) -> Result<(), SimError> {
        let l = self.layout;
        let (n, m) = (l.n, l.m);
        match drive {
            ArmDrive::Prescribed(motion) if !at_state => {
                motion.sample(t, side, &mut self.q, &mut self.qd, &mut self.qdd);
            }
            _ => {
                self.q.copy_from_slice(&x[Layout::Q..Layout::Q + n]);
                self.qd.copy_from_slice(&x[l.qd()..l.qd() + n]);
                match drive {
                    ArmDrive::Prescribed(motion) => motion.sample(
                        t,
                        side,
                        &mut self.scratch_q,
                        &mut self.scratch_qd,
                        &mut self.qdd,
                    ),
                    ArmDrive::Acceleration(a) => self.qdd.copy_from_slice(a),
                    ArmDrive::Effort => {}
                }
            }
        }
        let prescribed = !matches!(drive, ArmDrive::Effort);
        self.nu[..6].copy_from_slice(&x[Layout::VEL..Layout::VEL + 6]);
        self.nu[6..].copy_from_slice(&self.qd);

        let v = Vector3::new(x[Layout::VEL], x[Layout::VEL + 1], x[Layout::VEL + 2]);
        let w = Vector3::new(x[Layout::OMEGA], x[Layout::OMEGA + 1], x[Layout::OMEGA + 2]);
        let speeds = &x[l.speeds()..l.speeds() + m];
        let h_r = self.rotors.momentum_b(speeds);
        let gu = self.rotors.combine(&inputs.wheel_torque);
        let gyro = w.cross(&h_r) + gu;

        let accel_b = match self.dynamics {
            Dynamics::MassMatrix => self.solve_mass_matrix(model, inputs, prescribed, &gyro)?,
            Dynamics::Articulated => self.solve_articulated(model, inputs, prescribed, &gyro)?,
        };
        let wd = Vector3::new(accel_b[3], accel_b[4], accel_b[5]);

        // Kinematics.
        let quat = Quaternion::new(x[0], x[1], x[2], x[3]);
        let rot = UnitQuaternion::from_quaternion(quat).to_rotation_matrix();
        let dq = quat * Quaternion::from_parts(0.0, w) * 0.5;
        xdot[0] = dq.w;
        xdot[1] = dq.i;
        xdot[2] = dq.j;
        xdot[3] = dq.k;
        let v_n = rot * v;
        xdot[Layout::POS..Layout::POS + 3].copy_from_slice(v_n.as_slice());
        xdot[Layout::VEL..Layout::VEL + 6].copy_from_slice(accel_b.as_slice());
        xdot[Layout::Q..Layout::Q + n].copy_from_slice(&self.qd);
        xdot[l.qd()..l.qd() + n].copy_from_slice(&self.qdd);
        let mut motor_power = 0.0;
        for k in 0..m {
            let g = self.rotors.axes[k];
            xdot[l.speeds() + k] = inputs.wheel_torque[k] / self.rotors.inertia[k] - g.dot(&wd);
            motor_power += inputs.wheel_torque[k] * speeds[k];
        }
        let joint_power: f64 = self.effort.iter().zip(&self.qd).map(|(t, r)| t * r).sum();
        xdot[l.rot_dist()] = w.norm();
        xdot[l.work_joints()] = joint_power;
        xdot[l.work_motors()] = motor_power;
        xdot[l.work_external()] = inputs.force_b.dot(&v) + inputs.moment_b.dot(&w);
        let f_n = rot * inputs.force_b;
        let r_n = Vector3::new(x[Layout::POS], x[Layout::POS + 1], x[Layout::POS + 2]);
        let torque_n = r_n.cross(&f_n) + rot * inputs.moment_b;
        xdot[l.impulse_lin()..l.impulse_lin() + 3].copy_from_slice(f_n.as_slice());
        xdot[l.impulse_ang()..l.impulse_ang() + 3].copy_from_slice(torque_n.as_slice());
        Ok(())
    }

    /// The system's momentum about the spacecraft origin in body axes, `H_base ν + [0; h_r]`
    /// (linear N·s, angular N·m·s), and the kinetic energy (J), for the state last evaluated
    /// from the state vector.
    pub fn momentum_and_energy(&self, speeds: &[f64]) -> (Vector3<f64>, Vector3<f64>, f64) {
        let (p, energy) = match self.dynamics {
            Dynamics::MassMatrix => self.momentum_and_energy_mass_matrix(),
            Dynamics::Articulated => (self.last.momentum, self.last.energy),
        };
        let h_r = self.rotors.momentum_b(speeds);
        let w = Vector3::new(self.nu[3], self.nu[4], self.nu[5]);
        let mut energy = energy + w.dot(&h_r);
        for k in 0..self.rotors.len() {
            energy += 0.5 * self.rotors.inertia[k] * speeds[k] * speeds[k];
        }
        (
            Vector3::new(p[0], p[1], p[2]),
            Vector3::new(p[3], p[4], p[5]) + h_r,
            energy,
        )
    }

    /// Magnitudes of the momentum contributions at the state last evaluated (for a relative
    /// drift): spacecraft motion `|A ν_b|` and arm motion `|B q̇|` (linear, angular) and rotor
    /// spin `Σ J_k |Ω_k|`.
    pub fn momentum_scales(&self, speeds: &[f64]) -> (f64, f64) {
        let (base, arm) = match self.dynamics {
            Dynamics::MassMatrix => self.momentum_parts_mass_matrix(),
            Dynamics::Articulated => (
                self.last.base_momentum,
                self.last.momentum - self.last.base_momentum,
            ),
        };
        let lin = base.fixed_rows::<3>(0).norm() + arm.fixed_rows::<3>(0).norm();
        let rotor: f64 = (0..self.rotors.len())
            .map(|k| self.rotors.inertia[k] * speeds[k].abs())
            .sum();
        let ang = base.fixed_rows::<3>(3).norm() + arm.fixed_rows::<3>(3).norm() + rotor;
        (lin, ang)
    }
}
