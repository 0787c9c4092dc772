//! The per-step path allocates nothing: a counting global allocator around stepping,
//! forward dynamics and the poses.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;

use robot_plant::plant::{JointState, PlantDynamics};
use robot_plant::robot_params::RobotParameters;

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// The counter sees allocations of this thread (so a zero below means something).
fn assert_counter_works() {
    let before = ALLOCATIONS.with(Cell::get);
    drop(std::hint::black_box(Box::new(7_u64)));
    assert!(ALLOCATIONS.with(Cell::get) > before);
}

#[test]
fn stepping_and_outputs_do_not_allocate() {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let model = RobotParameters {
        tool_p_flange_m: [0.0, 0.0, 0.1],
        ..RobotParameters::default()
    }
    .build_model(Some(&robots))
    .unwrap();
    let mut plant = PlantDynamics::new(Arc::new(model), [0.1; 7], 1e-4).unwrap();
    let mut state = JointState {
        q_rad: [0.0, -0.78, 0.0, -2.36, 0.0, 1.57, 0.78],
        dq_rad_s: [0.0; 7],
    };
    assert_counter_works();
    let before = ALLOCATIONS.with(Cell::get);
    for k in 0..20 {
        let tau = plant.applied_torque(&[1.0, 2.0, 0.5, 20.0, 0.3, 1.0, 0.1]);
        plant.step(&mut state, &tau, k as f64 * 1e-3, 1e-3).unwrap();
        let ddq = plant.acceleration(&state, &tau);
        let poses = plant.frame_poses(&state);
        assert!(ddq[0].is_finite() && poses.tool_in_world.translation.x.is_finite());
    }
    assert_eq!(ALLOCATIONS.with(Cell::get) - before, 0);
}
