//! The per-step path-quality update (closest points on lines, arcs and turning-line curves, beam
//! figures, largest values, the summary text) allocates nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use main_controller::follower::FollowerRelation;
use main_controller::path::PathShape;
use main_controller::path_quality::PathQuality;
use main_controller::pose::{Pose, pose_from_p_rpy};
use nalgebra::Vector3;

/// Counts allocations made on this test's thread while `COUNTING` is set.
struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn update_allocates_nothing() {
    let start = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 0.3, 0.0]);
    let mid = pose_from_p_rpy([0.5, 0.0, 0.45], [PI, 0.3, 0.0]);
    // A line, an arc, and a polyline whose orientation turns (the follower's pieces are then
    // curves found by the bounded search).
    let shapes = vec![
        PathShape::Line { start, end: mid },
        PathShape::Arc {
            start: mid,
            center_m: Vector3::new(0.8, 0.0, 0.3),
            axis: -Vector3::y_axis(),
            angle_rad: 0.8,
        },
        PathShape::Polyline {
            vertices: vec![
                start,
                pose_from_p_rpy([0.45, 0.1, 0.5], [PI, 0.1, 0.4]),
                pose_from_p_rpy([0.4, 0.1, 0.6], [PI, 0.0, 0.0]),
            ],
        },
    ];
    let relation = FollowerRelation::from_world_bases(
        &pose_from_p_rpy([0.0, -0.8, 0.75], [0.0, 0.0, PI / 2.0]),
        &pose_from_p_rpy([0.0, 0.8, 0.75], [0.0, 0.0, -PI / 2.0]),
        pose_from_p_rpy([0.0, 0.0, 0.6], [PI, 0.0, 0.0]),
    );
    let leader_base = pose_from_p_rpy([0.0, -0.8, 0.75], [0.0, 0.0, PI / 2.0]);
    let mut q = PathQuality::new(&shapes, &relation, &leader_base, Some([0.0, 0.0, 1.05]));
    // Warm-up: the summary's two buffers reach their capacity.
    let follower = relation.follower_pose(&start);
    q.update(0, &start, &follower);
    COUNTING.with(|c| c.set(true));
    let mut checksum = 0.0;
    for k in 0..3000 {
        // Tools drifting off their paths by a growing amount, so the largest values and the
        // summary text keep changing.
        let drift = Pose::translation(1e-7 * k as f64, 0.0, 2e-8 * k as f64);
        let leader = drift * start;
        q.update(k % 3, &leader, &(drift * follower));
        checksum += q.outputs().leader_path_deviation_m + q.summary().len() as f64;
    }
    COUNTING.with(|c| c.set(false));
    // From a clone (an FMU-state snapshot restored) stepping on allocates nothing either.
    let mut restored = q.clone();
    COUNTING.with(|c| c.set(true));
    for k in 3000..3100 {
        let drift = Pose::translation(1e-7 * k as f64, 0.0, 2e-8 * k as f64);
        restored.update(k % 3, &(drift * start), &(drift * follower));
        checksum += restored.summary().len() as f64;
    }
    COUNTING.with(|c| c.set(false));
    assert!(checksum > 0.0);
    assert!(
        q.summary_revision() > 100,
        "the summary changed along the way"
    );
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
}
