//! Helpers for the integration tests of this crate and of the blocks built on it (feature
//! `test-support`, enabled by their dev-dependencies only; not part of the API).
//!
//! - [`CountingAllocator`]: a global allocator that counts this thread's allocations, for the
//!   "per-step paths allocate nothing" tests. Register it in the test binary:
//!   `#[global_allocator] static ALLOCATOR: CountingAllocator = CountingAllocator;`
//!   then wrap the hot path in [`allocations_during`].
//! - [`repo_robots_dir`] and [`PANDA_READY_RAD`]: the repository's shipped robot descriptions
//!   and the Panda 'ready' pose the tests start from.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Counts allocations per thread, so that other test threads of the same binary do not
/// disturb a measurement.
pub struct CountingAllocator;

thread_local! {
    // Const-initialised and without a destructor: usable inside the allocator at any time.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations (alloc, alloc_zeroed, realloc) this thread made so far.
pub fn allocations_on_this_thread() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// Runs `f` and returns how many allocations it made on this thread. Panics first if the
/// counter does not see a known allocation (the test binary did not register
/// [`CountingAllocator`]), so that a zero means something.
pub fn allocations_during(f: impl FnOnce()) -> usize {
    let before = allocations_on_this_thread();
    drop(std::hint::black_box(Box::new(7_u64)));
    assert!(
        allocations_on_this_thread() > before,
        "CountingAllocator is not the global allocator of this test binary"
    );
    let before = allocations_on_this_thread();
    f();
    allocations_on_this_thread() - before
}

/// The repository's `robots/` folder (the shipped descriptions the FMUs carry).
pub fn repo_robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// Panda 'ready' pose, rad: [0, −π/4, 0, −3π/4, 0, π/2, π/4].
pub const PANDA_READY_RAD: [f64; 7] = [
    0.0,
    -PI / 4.0,
    0.0,
    -3.0 * PI / 4.0,
    0.0,
    PI / 2.0,
    PI / 4.0,
];
