//! The per-step path allocates nothing: a counting global allocator around `compute`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;

use joint_controller::controller::{ComputedTorqueController, ControllerInput, ControllerOutput};
use joint_controller::robot_params::RobotParameters;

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
fn compute_does_not_allocate() {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let model = RobotParameters {
        payload_mass_kg: 0.7,
        ..RobotParameters::default()
    }
    .build_model(Some(&robots))
    .unwrap();
    let mut controller = ComputedTorqueController::new(Arc::new(model), 100.0).unwrap();
    let mut input = ControllerInput {
        q_rad: [0.1, -0.7, 0.2, -2.3, 0.1, 1.5, 0.8],
        dq_rad_s: [0.2; 7],
        ..ControllerInput::default()
    };
    let mut out = ControllerOutput::default();
    assert_counter_works();
    let before = ALLOCATIONS.with(Cell::get);
    for k in 0..100 {
        input.q_des_rad[0] = 0.01 * k as f64;
        controller.compute(&input, &mut out);
    }
    let allocations = ALLOCATIONS.with(Cell::get) - before;
    assert_eq!(allocations, 0);
    assert!(out.tau_n_m.iter().all(|t| t.is_finite()));
}
