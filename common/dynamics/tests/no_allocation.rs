//! The per-cycle evaluation performs no heap allocation: counted by a global allocator.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_testkit::generate::spatial_chain;
use edm_testkit::random::{random_q, random_vector, rng};
use edm_testkit::{SHIPPED_MODELS, shipped_model};

/// Counts allocations made by the current thread while counting is switched on.
struct CountingAllocator;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    // `try_with`: the thread-locals may already be gone while a thread shuts down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

// SAFETY: forwards to the system allocator; the bookkeeping touches only const-initialised
// thread-locals, which never allocate.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    ALLOCATIONS.with(|n| n.get())
}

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
    }
}
