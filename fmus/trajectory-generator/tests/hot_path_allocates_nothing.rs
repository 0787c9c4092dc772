//! Planning and sampling a segment (what every fmi2Get* after a step runs) allocates nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{UnitQuaternion, Vector3};
use trajectory_generator::profile::Profile;
use trajectory_generator::segment::{BoundaryPose, Segment};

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
fn plan_and_sample_allocate_nothing() {
    let start = BoundaryPose {
        position_m: Vector3::new(0.3069, 0.0, 0.5903),
        orientation: UnitQuaternion::from_euler_angles(3.1, 0.1, -0.7),
        velocity_m_s: Vector3::new(0.05, -0.02, 0.01),
        angular_velocity_rad_s: Vector3::new(0.3, -0.2, 0.5),
        acceleration_m_s2: Vector3::new(0.4, 0.1, -0.3),
        angular_acceleration_rad_s2: Vector3::new(-1.0, 0.7, 0.2),
    };
    let mut end = start;
    end.position_m += Vector3::new(0.1, 0.02, -0.03);
    end.orientation = UnitQuaternion::from_euler_angles(0.4, -0.3, 1.2) * start.orientation;
    let profiles = [
        Profile::Quintic,
        Profile::Septic,
        Profile::Cubic,
        Profile::Trapezoidal {
            accel_fraction: 0.25,
        },
    ];
    COUNTING.with(|c| c.set(true));
    let mut checksum = 0.0;
    for profile in profiles {
        for k in 0..1000 {
            let segment = Segment::plan(profile, 0.1, 0.8, &start, &end).unwrap();
            checksum += segment.sample(k as f64 * 1e-3).position_m.x;
        }
    }
    COUNTING.with(|c| c.set(false));
    assert!(checksum.is_finite());
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
}
