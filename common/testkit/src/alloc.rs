//! A counting global allocator for allocation tests. A test binary installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: edm_testkit::alloc::CountingAllocator = edm_testkit::alloc::CountingAllocator;
//! ```
//!
//! and counts with [`allocations_in`] (this thread, while a closure runs) or
//! [`ProcessCount`] (every thread of the process, between start and stop). Counting touches
//! only const-initialised thread-locals and atomics, which never allocate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Forwards to the system allocator and counts allocations (alloc, alloc_zeroed, realloc).
#[derive(Debug, Clone, Copy)]
pub struct CountingAllocator;

thread_local! {
    static THREAD_COUNTING: Cell<bool> = const { Cell::new(false) };
    static THREAD_ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}
static PROCESS_COUNTING: AtomicBool = AtomicBool::new(false);
static PROCESS_ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

fn note_allocation() {
    // `try_with`: the thread-locals may already be gone while a thread shuts down.
    let _ = THREAD_COUNTING.try_with(|on| {
        if on.get() {
            let _ = THREAD_ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
    if PROCESS_COUNTING.load(Ordering::Relaxed) {
        PROCESS_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards every call to the system allocator with the caller's arguments; the
// bookkeeping never allocates.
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

/// Allocations this thread made while `f` ran (0 if the binary did not install
/// [`CountingAllocator`] — so every test should first show the counter sees one).
pub fn allocations_in(f: impl FnOnce()) -> usize {
    THREAD_ALLOCATIONS.with(|n| n.set(0));
    THREAD_COUNTING.with(|on| on.set(true));
    f();
    THREAD_COUNTING.with(|on| on.set(false));
    THREAD_ALLOCATIONS.with(|n| n.get())
}

/// Counts the allocations of every thread between [`ProcessCount::start`] and
/// [`ProcessCount::stop`]. One at a time per process.
#[derive(Debug)]
pub struct ProcessCount(());

impl ProcessCount {
    pub fn start() -> ProcessCount {
        PROCESS_ALLOCATIONS.store(0, Ordering::Relaxed);
        PROCESS_COUNTING.store(true, Ordering::Relaxed);
        ProcessCount(())
    }
    /// Stops counting and returns the count.
    pub fn stop(self) -> usize {
        PROCESS_COUNTING.store(false, Ordering::Relaxed);
        PROCESS_ALLOCATIONS.load(Ordering::Relaxed)
    }
}
