//! The per-step check allocates nothing: a counting global allocator around
//! `SafetyMonitor::check` on configurations that change the closest pairs.

mod support;

use rigid_body::test_support::{CountingAllocator, allocations_during};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn check_does_not_allocate() {
    let mut monitor = support::dual_panda_monitor();
    let mut q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7];
    let mut smallest = f64::INFINITY;
    let allocations = allocations_during(|| {
        for k in 0..200 {
            q[1] = -0.6 + 0.006 * k as f64;
            q[3] = -2.4 + 0.008 * k as f64;
            let c = monitor.check(&q, &q);
            smallest = smallest.min(c.clearance_m());
        }
    });
    assert_eq!(allocations, 0);
    assert!(smallest.is_finite());
}
