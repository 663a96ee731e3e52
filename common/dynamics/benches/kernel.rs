//! Kernel cost against the number of joints: chains of 2, 3, 7, 14 and 32 joints and the
//! dual-arm tree. `cargo bench -p edm-dynamics --bench kernel`.
//!
//! Three nested stages are timed so that their growth with n can be read off:
//! `ab` = forward kinematics + A and B; `z` = … + Z and Z2; `cycle` = the whole per-cycle
//! evaluation (… + SVD, null basis, wheel terms).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use edm_dynamics::{
    JointState, Workspace, disturbance::disturbance_matrix, evaluate, momentum::momentum_blocks,
};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::shipped_model;

fn models() -> Vec<(String, Model)> {
    vec![
        (
            "chain2 (table1_two_link)".into(),
            shipped_model("table1_two_link"),
        ),
        (
            "chain3 (table2_three_link)".into(),
            shipped_model("table2_three_link"),
        ),
        (
            "chain7 (arm7_large_spacecraft)".into(),
            shipped_model("arm7_large_spacecraft"),
        ),
        ("chain14 (generated)".into(), spatial_chain(14, 14)),
        ("chain32 (generated)".into(), spatial_chain(32, 32)),
        ("tree12 (dual_arm)".into(), shipped_model("dual_arm")),
    ]
}

/// 64 different states, cycled through so the timing sees varying inputs.
fn states(model: &Model) -> Vec<[Vec<f64>; 3]> {
    let mut r = rng(99);
    let n = model.dof();
    (0..64)
        .map(|_| {
            [
                random_q(model, &mut r),
                random_vector(n, &mut r, 1.0),
                random_vector(n, &mut r, 2.0),
            ]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("kernel");
    for (label, model) in models() {
        let n = model.dof();
        let states = states(&model);
        let mut ws = Workspace::new(&model);
        let mut k = 0usize;
        let mut next = move || {
            k = (k + 1) % 64;
            k
        };
        group.bench_with_input(BenchmarkId::new("ab", &label), &n, |b, _| {
            b.iter(|| {
                let [q, _, _] = &states[next()];
                momentum_blocks(&model, &mut ws, q).expect("valid input")
            })
        });
        group.bench_with_input(BenchmarkId::new("z", &label), &n, |b, _| {
            b.iter(|| {
                let [q, _, _] = &states[next()];
                disturbance_matrix(&model, &mut ws, q).expect("valid input")
            })
        });
        group.bench_with_input(BenchmarkId::new("cycle", &label), &n, |b, _| {
            b.iter(|| {
                let [q, qd, qdd] = &states[next()];
                evaluate(&model, &mut ws, JointState { q, qd, qdd }).expect("valid input")
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
