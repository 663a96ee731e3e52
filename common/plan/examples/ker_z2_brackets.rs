//! How strongly loops inside `Ker(Z2)` move the 7-DOF arm (`arm7_large_spacecraft`) in each
//! direction of its configuration space: the Lie brackets of the zero-disturbance
//! distribution (issue 15, item 3; EXPERIMENTS §5b).
//!
//! A zero-disturbance path has `q̇ = Σ uᵢ Xᵢ(q)` with `X₁ … X₄` an orthonormal frame of
//! `Ker(Z2)` (here: Gram–Schmidt of the fields that solve `Z2 q̇ = 0` for the three joints
//! with the best-conditioned columns of `Z2`, a smooth frame near each point). A small loop
//! of area `a` (rad²) in the plane of `Xᵢ, Xⱼ` moves the arm by `a [Xᵢ, Xⱼ]`, so the
//! singular values of `[X | brackets]` (7 × 10), beyond the four ones of `X`, say how many
//! radians of configuration a loop buys per rad² of area in the directions the fields do not
//! reach. Third-order brackets `[Xₐ, [Xᵢ, Xⱼ]]` are added for the 7 × 34 matrix.
//!
//! `cargo run --release -p edm-plan --example ker_z2_brackets` prints both spectra at the
//! survey's three starts; `… -- sample N` the spread of the two smallest over N uniformly
//! random configurations inside the joint limits; `… -- check` compares each bracket at start
//! 0 with the net motion of a square loop of side ε (each leg integrated by RK4), which
//! differs from `ε² [Xᵢ, Xⱼ]` by O(ε³): an independent check of the finite differences;
//! `… -- holonomy` the direction in which the strongest bracket moves the arm with the end
//! effector back where it was (held spacecraft), joints 1–6 as a unit vector, to compare with
//! the measured drift of end-effector loops (EXPERIMENTS §5b); `… -- integral N [R]` fits
//! the function of the joint angles (112 trigonometric features of degree 2) closest to
//! constant along `Ker(Z2)` on N random configurations — of the whole joint box, or of the
//! box ±R rad around start 0 — and checks it on N fresh ones (an invariant would forbid the
//! weak directions; it is found only locally).
//!
//! Brackets by central differences of the frame (`h = 1e-4`, third order `h = 1e-3` on top);
//! a diagnostic, not a planner stage.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::f64::consts::PI;

/// The survey's regular starts (`ee_survey7`).
const STARTS: [[f64; 7]; 3] = [
    [0.0, 0.6, 0.0, -1.0, 0.0, 0.9, 0.0],
    [0.4, -0.5, 0.3, 1.2, -0.2, -0.8, 0.5],
    [-0.6, 0.9, -0.4, -1.4, 0.6, 0.5, -0.3],
];
/// Central-difference step for first brackets (rad).
const H2: f64 = 1e-4;
/// Central-difference step on top of [`H2`] for third-order brackets (rad).
const H3: f64 = 1e-3;

/// The orthonormal frame of `Ker(Z2)` for a fixed choice of dependent joints.
struct KernelFrame {
    model: Model,
    ws: Workspace,
    dependent: [usize; 3],
    free: [usize; 4],
}

impl KernelFrame {
    fn z2(&mut self, q: &DVector<f64>) -> DMatrix<f64> {
        disturbance_matrix(&self.model, &mut self.ws, q.as_slice()).expect("q inside the model");
        self.ws.z2().into_owned()
    }

    /// Fixes the dependent joints: the three whose `Z2` columns are best conditioned at `q`.
    fn choose_partition(&mut self, q: &DVector<f64>) -> f64 {
        let z2 = self.z2(q);
        let mut best = (0.0, [0, 1, 2]);
        for a in 0..7 {
            for b in a + 1..7 {
                for c in b + 1..7 {
                    let s = columns3(&z2, [a, b, c])
                        .svd(false, false)
                        .singular_values
                        .min();
                    if s > best.0 {
                        best = (s, [a, b, c]);
                    }
                }
            }
        }
        self.dependent = best.1;
        let mut free = (0..7).filter(|j| !best.1.contains(j));
        self.free = [(); 4].map(|_| free.next().unwrap());
        best.0
    }

    /// Field `i` of the partition: joint `free[i]` at unit rate, the dependent joints
    /// cancelling its disturbance.
    fn partition_field(&self, z2: &DMatrix<f64>, i: usize) -> DVector<f64> {
        let f = self.free[i];
        let rhs = Vector3::new(z2[(0, f)], z2[(1, f)], z2[(2, f)]);
        let sol = columns3(z2, self.dependent).lu().solve(&rhs).unwrap();
        let mut v = DVector::zeros(7);
        v[f] = 1.0;
        for (c, &d) in self.dependent.iter().enumerate() {
            v[d] = -sol[c];
        }
        v
    }

    /// `Xᵢ(q)`: Gram–Schmidt of the partition fields, in order.
    fn field(&mut self, i: usize, q: &DVector<f64>) -> DVector<f64> {
        let z2 = self.z2(q);
        let mut basis: Vec<DVector<f64>> = Vec::with_capacity(i + 1);
        for t in 0..=i {
            let mut v = self.partition_field(&z2, t);
            for b in &basis {
                v -= b * b.dot(&v);
            }
            let norm = v.norm();
            basis.push(v / norm);
        }
        basis.pop().unwrap()
    }

    /// `[Xᵢ, Xⱼ](q) = DXⱼ Xᵢ − DXᵢ Xⱼ`.
    fn bracket(&mut self, i: usize, j: usize, q: &DVector<f64>) -> DVector<f64> {
        let (xi, xj) = (self.field(i, q), self.field(j, q));
        derivative(|p| self.field(j, p), q, &xi, H2) - derivative(|p| self.field(i, p), q, &xj, H2)
    }

    /// `[Xₐ, [Xᵢ, Xⱼ]](q)`.
    fn bracket3(&mut self, a: usize, i: usize, j: usize, q: &DVector<f64>) -> DVector<f64> {
        let (xa, bij) = (self.field(a, q), self.bracket(i, j, q));
        derivative(|p| self.bracket(i, j, p), q, &xa, H3)
            - derivative(|p| self.field(a, p), q, &bij, H3)
    }

    /// The point reached by following `Xᵢ` for `t` (RK4, 200 steps).
    fn follow(&mut self, i: usize, q: &DVector<f64>, t: f64) -> DVector<f64> {
        let steps = 200;
        let h = t / f64::from(steps);
        let mut q = q.clone();
        for _ in 0..steps {
            let k1 = self.field(i, &q);
            let k2 = self.field(i, &(&q + &k1 * (h / 2.0)));
            let k3 = self.field(i, &(&q + &k2 * (h / 2.0)));
            let k4 = self.field(i, &(&q + &k3 * h));
            q += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        q
    }
}

fn columns3(z2: &DMatrix<f64>, cols: [usize; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| z2[(r, cols[c])])
}

/// `Dg(q) v` by central differences.
fn derivative<G: FnMut(&DVector<f64>) -> DVector<f64>>(
    mut g: G,
    q: &DVector<f64>,
    v: &DVector<f64>,
    h: f64,
) -> DVector<f64> {
    (g(&(q + v * h)) - g(&(q - v * h))) / (2.0 * h)
}

fn singular_values(columns: &[DVector<f64>]) -> Vec<f64> {
    DMatrix::from_columns(columns)
        .svd(false, false)
        .singular_values
        .as_slice()
        .to_vec()
}

/// The spectra of `[X | first brackets]` and `[X | first | third-order brackets]` at `q`.
fn spectra(frame: &mut KernelFrame, q: &DVector<f64>) -> (Vec<f64>, Vec<f64>) {
    frame.choose_partition(q);
    let pairs: Vec<(usize, usize)> = (0..4)
        .flat_map(|i| (i + 1..4).map(move |j| (i, j)))
        .collect();
    let mut columns: Vec<DVector<f64>> = (0..4).map(|i| frame.field(i, q)).collect();
    columns.extend(pairs.iter().map(|&(i, j)| frame.bracket(i, j, q)));
    let second = singular_values(&columns);
    for &(i, j) in &pairs {
        for a in 0..4 {
            columns.push(frame.bracket3(a, i, j, q));
        }
    }
    (second, singular_values(&columns))
}

fn show(values: &[f64]) -> String {
    values
        .iter()
        .map(|s| format!("{s:.2e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = edm_model::builtin::resolve("arm7_large_spacecraft")
        .unwrap()
        .model;
    // Joint 7 is continuous: sampled over one turn.
    let limits: Vec<(f64, f64)> = model
        .joints()
        .iter()
        .take(7)
        .map(|j| j.limits.position.unwrap_or((-PI, PI)))
        .collect();
    let ws = Workspace::new(&model);
    let mut frame = KernelFrame {
        model,
        ws,
        dependent: [0, 1, 2],
        free: [3, 4, 5, 6],
    };
    match args.first().map(String::as_str) {
        Some("sample") => sample(&mut frame, &limits, args[1].parse().expect("N")),
        Some("check") => check(&mut frame),
        Some("holonomy") => holonomy_direction(&mut frame),
        Some("integral") => {
            // `integral N [R]`: over the joint box, or the box ±R rad around start 0.
            let n = args[1].parse().expect("N");
            let local: Vec<(f64, f64)> = match args.get(2) {
                Some(r) => {
                    let r: f64 = r.parse().expect("R");
                    limits
                        .iter()
                        .zip(STARTS[0])
                        .map(|(&(lo, hi), q)| ((q - r).max(lo), (q + r).min(hi)))
                        .collect()
                }
                None => limits.clone(),
            };
            near_integral(&mut frame, &local, n)
        }
        _ => {
            for (k, start) in STARTS.iter().enumerate() {
                let q = DVector::from_row_slice(start);
                let z2 = frame.z2(&q);
                let (second, third) = spectra(&mut frame, &q);
                println!(
                    "start {k}: σ(Z2) {}; dependent joints {:?}",
                    show(z2.svd(false, false).singular_values.as_slice()),
                    frame.dependent.map(|j| j + 1)
                );
                println!("  fields + first brackets (7 × 10): {}", show(&second));
                println!("  + third-order brackets (7 × 34):   {}", show(&third));
            }
        }
    }
}

/// Uniformly random configurations inside `limits` (xorshift from `seed`: the same draws on
/// every run).
fn random_configurations(limits: &[(f64, f64)], seed: u64) -> impl FnMut() -> DVector<f64> + '_ {
    let mut state = seed;
    move || {
        DVector::from_iterator(
            limits.len(),
            limits.iter().map(|&(lo, hi)| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
            }),
        )
    }
}

/// The two smallest singular values over `n` random configurations inside the limits.
fn sample(frame: &mut KernelFrame, limits: &[(f64, f64)], n: usize) {
    let mut draw = random_configurations(limits, 0x9E37_79B9_7F4A_7C15);
    let mut rows: [Vec<f64>; 4] = Default::default();
    for _ in 0..n {
        let q = draw();
        let (second, third) = spectra(frame, &q);
        for (row, v) in rows
            .iter_mut()
            .zip([second[5], second[6], third[5], third[6]])
        {
            row.push(v);
        }
    }
    let names = [
        "first brackets, σ6",
        "first brackets, σ7",
        "third order, σ6",
        "third order, σ7",
    ];
    println!("{n} random configurations inside the joint limits:");
    for (name, mut v) in names.iter().zip(rows) {
        v.sort_by(f64::total_cmp);
        println!(
            "  {name}: min {:.2e}, p10 {:.2e}, median {:.2e}, p90 {:.2e}, max {:.2e}",
            v[0],
            v[n / 10],
            v[n / 2],
            v[9 * n / 10],
            v[n - 1]
        );
    }
}

/// Each first bracket at start 0 against the square loop it predicts; exits with 1 unless
/// every loop's miss shrinks like ε (by 1.6–2.4× per halving) below 5 % of the bracket.
fn check(frame: &mut KernelFrame) {
    let q0 = DVector::from_row_slice(&STARTS[0]);
    frame.choose_partition(&q0);
    let mut consistent = true;
    for i in 0..4 {
        for j in i + 1..4 {
            let bracket = frame.bracket(i, j, &q0);
            let mut misses = Vec::new();
            for eps in [0.04, 0.02, 0.01] {
                let mut q = frame.follow(i, &q0, eps);
                q = frame.follow(j, &q, eps);
                q = frame.follow(i, &q, -eps);
                q = frame.follow(j, &q, -eps);
                let per_area = (&q - &q0) / (eps * eps);
                let miss = (&per_area - &bracket).norm();
                println!(
                    "[X{i}, X{j}] |bracket| {:.4e}; loop of side {eps}: moved / ε² {:.4e}, \
                     difference {miss:.2e}",
                    bracket.norm(),
                    per_area.norm(),
                );
                misses.push(miss);
            }
            let halving = misses
                .windows(2)
                .all(|w| (1.6..=2.4).contains(&(w[0] / w[1])));
            consistent &= halving && misses[2] < 0.05 * bracket.norm();
        }
    }
    if !consistent {
        eprintln!("a bracket disagrees with its loop");
        std::process::exit(1);
    }
    println!("every bracket agrees with its loop to O(ε)");
}

/// Trigonometric features of q up to degree 2 (no constant) and their gradients (7 each).
fn features(q: &DVector<f64>) -> (Vec<f64>, Vec<[f64; 7]>) {
    let (s, c): (Vec<f64>, Vec<f64>) = (0..7).map(|j| q[j].sin_cos()).unzip();
    let mut f = Vec::new();
    let mut g = Vec::new();
    let unit = |j: usize, v: f64| {
        let mut a = [0.0; 7];
        a[j] = v;
        a
    };
    for j in 0..7 {
        f.push(s[j]);
        g.push(unit(j, c[j]));
        f.push(c[j]);
        g.push(unit(j, -s[j]));
        f.push(2.0 * s[j] * c[j]);
        g.push(unit(j, 2.0 * (c[j] * c[j] - s[j] * s[j])));
        f.push(c[j] * c[j] - s[j] * s[j]);
        g.push(unit(j, -4.0 * s[j] * c[j]));
    }
    for i in 0..7 {
        for j in i + 1..7 {
            // (a_i, da_i) × (b_j, db_j) for a, b ∈ {sin, cos}
            for (ai, dai) in [(s[i], c[i]), (c[i], -s[i])] {
                for (bj, dbj) in [(s[j], c[j]), (c[j], -s[j])] {
                    f.push(ai * bj);
                    let mut a = [0.0; 7];
                    a[i] = dai * bj;
                    a[j] = ai * dbj;
                    g.push(a);
                }
            }
        }
    }
    (f, g)
}

/// A near-first-integral of `Ker(Z2)`: the function φ in the span of [`features`] whose
/// gradient is closest to orthogonal to `Ker(Z2)` over `n` random configurations
/// (smallest generalised eigenvalue of `Σ Gᵀ K Kᵀ G` against `Σ Gᵀ G`), then checked on
/// `n` fresh ones: along any zero-disturbance path, |dφ/dt| ≤ ‖Kᵀ∇φ‖ |q̇|.
fn near_integral(frame: &mut KernelFrame, limits: &[(f64, f64)], n: usize) {
    let mut draw = random_configurations(limits, 0x2545_F491_4F6C_DD1D);
    let nf = features(&DVector::zeros(7)).0.len();
    let mut p = DMatrix::<f64>::zeros(nf, nf);
    let mut m = DMatrix::<f64>::zeros(nf, nf);
    let gradient_matrix = |q: &DVector<f64>| {
        let (_, g) = features(q);
        DMatrix::from_fn(7, nf, |r, k| g[k][r])
    };
    let kernel_basis = |frame: &mut KernelFrame, q: &DVector<f64>| {
        frame.choose_partition(q);
        DMatrix::from_columns(&(0..4).map(|i| frame.field(i, q)).collect::<Vec<_>>())
    };
    for _ in 0..n {
        let q = draw();
        let g = gradient_matrix(&q);
        let kg = kernel_basis(frame, &q).transpose() * &g;
        p += kg.transpose() * &kg;
        m += g.transpose() * &g;
    }
    // Whiten by M: M = L Lᵀ, eig of L⁻¹ P L⁻ᵀ.
    let l = m.clone().cholesky().expect("features independent").l();
    let li = l.clone().try_inverse().unwrap();
    let sym = &li * &p * li.transpose();
    let eig = sym.symmetric_eigen();
    let mut order: Vec<usize> = (0..nf).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    println!(
        "{nf} features, {n} fit samples; smallest ratios √λ: {}",
        show(
            &order
                .iter()
                .take(4)
                .map(|&k| eig.eigenvalues[k].max(0.0).sqrt())
                .collect::<Vec<_>>()
        )
    );
    for &k in order.iter().take(2) {
        let coef = li.transpose() * eig.eigenvectors.column(k);
        let mut ratios = Vec::with_capacity(n);
        let mut grads = Vec::with_capacity(n);
        for _ in 0..n {
            let q = draw();
            let grad = gradient_matrix(&q) * &coef;
            let along = kernel_basis(frame, &q).transpose() * &grad;
            ratios.push(along.norm() / grad.norm());
            grads.push(grad.norm());
        }
        ratios.sort_by(f64::total_cmp);
        grads.sort_by(f64::total_cmp);
        println!(
            "  φ{k}: on {n} fresh samples ‖Kᵀ∇φ‖/‖∇φ‖ median {:.2e}, p90 {:.2e}, p99 {:.2e}, max {:.2e}; ‖∇φ‖ from {:.2e} to {:.2e}",
            ratios[n / 2],
            ratios[9 * n / 10],
            ratios[99 * n / 100],
            ratios[n - 1],
            grads[0],
            grads[n - 1]
        );
    }
}

/// The strongest first bracket at start 0, made a motion of the fibre: minus the horizontal
/// motion (in `Ker(Z2)`) with the same end-effector velocity, `b − X (J X)⁺ J b`, with `J`
/// the held end-effector Jacobian by central differences. Printed for joints 1–6, unit length.
fn holonomy_direction(frame: &mut KernelFrame) {
    use edm_plan::SpacecraftPose;
    use edm_plan::ee::{BaseMode, EeKinematics, EeTask};
    let q0 = DVector::from_row_slice(&STARTS[0]);
    frame.choose_partition(&q0);
    let model = frame.model.clone();
    let task = EeTask {
        frame: model.end_effector(),
        pose: SpacecraftPose::default(),
        dims: 3,
        mode: BaseMode::Held,
    };
    let mut kin = EeKinematics::new(&model, task, q0.as_slice()).expect("start inside the model");
    let mut ee = |q: &DVector<f64>| {
        let p = kin.position_n(q.as_slice()).expect("q inside the model");
        DVector::from_column_slice(p.as_slice())
    };
    let jac = DMatrix::from_columns(
        &(0..7)
            .map(|j| {
                let mut e = DVector::zeros(7);
                e[j] = 1.0;
                derivative(&mut ee, &q0, &e, H2)
            })
            .collect::<Vec<_>>(),
    );
    let x = DMatrix::from_columns(&(0..4).map(|i| frame.field(i, &q0)).collect::<Vec<_>>());
    let (mut best, mut best_norm) = (DVector::zeros(7), 0.0);
    for i in 0..4 {
        for j in i + 1..4 {
            let b = frame.bracket(i, j, &q0);
            if b.norm() > best_norm {
                best_norm = b.norm();
                best = b;
            }
        }
    }
    let jx = &jac * &x;
    let lift = &x * jx.pseudo_inverse(1e-12).expect("finite") * (&jac * &best);
    let fibre = &best - lift;
    let six = fibre.rows(0, 6).into_owned();
    let unit = &six / six.norm();
    println!(
        "strongest bracket |b| {best_norm:.3e}; as a fibre motion (|J m| {:.1e}), joints 1–6: {}",
        (&jac * &fibre).norm(),
        unit.iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
