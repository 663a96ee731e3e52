//! The per-cycle evaluation performs no heap allocation: counted by a global allocator.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::{SHIPPED_MODELS, shipped_model};

use edm_testkit::alloc::{CountingAllocator, allocations_in};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn the_counter_sees_an_allocation() {
    let count = allocations_in(|| {
        let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(16));
        drop(v);
    });
    assert_eq!(
        count, 1,
        "the counting allocator must notice allocations, or the next test proves nothing"
    );
}

#[test]
fn per_cycle_evaluation_does_not_allocate() {
    let mut models: Vec<Model> = SHIPPED_MODELS.iter().map(|n| shipped_model(n)).collect();
    models.push(spatial_chain(32, 32));
    for model in models {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut r = rng(41);
        // Inputs are prepared outside the counted region, as a service receives them.
        let states: Vec<[Vec<f64>; 3]> = (0..200)
            .map(|_| {
                [
                    random_q(&model, &mut r),
                    random_vector(n, &mut r, 1.0),
                    random_vector(n, &mut r, 2.0),
                ]
            })
            .collect();
        let nu = random_vector(6 + n, &mut r, 1.0);
        let count = allocations_in(|| {
            for [q, qd, qdd] in &states {
                evaluate(&model, &mut ws, JointState { q, qd, qdd }).unwrap();
                std::hint::black_box(ws.null_basis());
            }
        });
        assert_eq!(
            count,
            0,
            "{}: the per-cycle evaluation allocated {count} times",
            model.name()
        );
        // The simulator's per-step functions are allocation-free too.
        let count = allocations_in(|| {
            for [q, _, _] in &states {
                edm_dynamics::crba::mass_matrix(&model, &mut ws, q).unwrap();
                edm_dynamics::rnea::bias_forces(&model, &mut ws, q, &nu).unwrap();
            }
        });
        assert_eq!(
            count,
            0,
            "{}: H and bias allocated {count} times",
            model.name()
        );
        // So are the O(n) forward dynamics (ABA) and the hybrid inverse dynamics.
        let load = edm_dynamics::articulated::BaseLoad {
            removed_inertia_b: nalgebra::Matrix3::identity() * 0.01,
            ..edm_dynamics::articulated::BaseLoad::NONE
        };
        let count = allocations_in(|| {
            for [q, tau, qdd] in &states {
                edm_dynamics::articulated::forward_dynamics(&model, &mut ws, q, &nu, tau, &load)
                    .unwrap();
                edm_dynamics::articulated::inverse_dynamics(&model, &mut ws, q, &nu, qdd, &load)
                    .unwrap();
            }
        });
        assert_eq!(
            count,
            0,
            "{}: the articulated passes allocated {count} times",
            model.name()
        );
    }
}
