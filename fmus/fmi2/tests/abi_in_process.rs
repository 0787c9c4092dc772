//! Drives the C ABI in-process with a small block: the per-step calls (fmi2SetReal,
//! fmi2GetReal, fmi2DoStep) allocate nothing, the state machine refuses illegal calls, and
//! independent instances do not share state.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;

use fmi2_export::types::*;
use fmi2_export::{
    Block, BlockResult, Causality, Context, Initial, ModelInfo, RealRef, Start, StateReader,
    StateWriter, StepOutcome, VarDef, VarType, Variability, Variables, abi,
};

/// Counts allocations made by the current thread (tests run on several threads).
struct CountingAllocator;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

const fn real(
    name: &'static str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    initial: Initial,
    start: Start,
) -> VarDef {
    VarDef {
        name,
        value_reference: vr,
        var_type: VarType::Real,
        causality,
        variability,
        initial,
        start,
    }
}

static MODEL: ModelInfo = ModelInfo {
    model_identifier: "Integrator",
    model_name: "Integrator",
    guid: "{integrator}",
    log_categories: &[
        "logEvents",
        "logStatusWarning",
        "logStatusError",
        "logStatusFatal",
        "logAll",
    ],
    variables: &[
        real(
            "k",
            0,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            Start::Real(2.0),
        ),
        real(
            "u",
            1,
            Causality::Input,
            Variability::Continuous,
            Initial::None,
            Start::Real(0.0),
        ),
        real(
            "x",
            2,
            Causality::Output,
            Variability::Continuous,
            Initial::Calculated,
            Start::None,
        ),
    ],
};
const K: RealRef = RealRef(0);
const U: RealRef = RealRef(1);
const X: RealRef = RealRef(2);

/// x' = k·u, integrated exactly over each step; u < 0 after the step asks to terminate (the
/// termination test's trigger; the other tests keep u >= 0).
#[derive(Clone)]
struct Integrator {
    x: f64,
}

impl Block for Integrator {
    fn instantiate(_ctx: &Context<'_>) -> BlockResult<Self> {
        Ok(Integrator { x: 0.0 })
    }
    fn initialize(&mut self, _vars: &mut Variables, _ctx: &Context<'_>) -> BlockResult<()> {
        Ok(())
    }
    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        _t: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<()> {
        vars.set_real(X, self.x);
        Ok(())
    }
    fn do_step(
        &mut self,
        vars: &mut Variables,
        _t: f64,
        h: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome> {
        self.x += vars.real(K) * vars.real(U) * h;
        if vars.real(U) < 0.0 {
            return Ok(StepOutcome::Terminate);
        }
        Ok(StepOutcome::Continue)
    }
    fn save_state(&self, out: &mut StateWriter<'_>) {
        out.f64(self.x);
    }
    fn load_state(&mut self, input: &mut StateReader<'_>) -> BlockResult<()> {
        self.x = input.f64()?;
        Ok(())
    }
}

/// The same variables under another GUID: a different FMU for the state-ownership check.
static OTHER_MODEL: ModelInfo = ModelInfo {
    guid: "{other}",
    ..MODEL_FIELDS
};
const MODEL_FIELDS: ModelInfo = ModelInfo {
    model_identifier: "Integrator",
    model_name: "Integrator",
    guid: "{integrator}",
    log_categories: MODEL.log_categories,
    variables: MODEL.variables,
};

struct Handle(fmi2Component);

impl Handle {
    fn new(name: &str) -> Self {
        Self::of(&MODEL, name)
    }
    fn of(model: &'static ModelInfo, name: &str) -> Self {
        let name = CString::new(name).unwrap();
        let guid = CString::new(model.guid).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let c = unsafe {
            abi::instantiate::<Integrator>(
                model,
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                &callbacks,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null());
        Handle(c)
    }
    fn init(&self) {
        unsafe {
            assert_eq!(
                abi::setup_experiment::<Integrator>(self.0, 0, 0.0, 0.0, 0, 0.0),
                fmi2Status::fmi2OK
            );
            assert_eq!(
                abi::enter_initialization_mode::<Integrator>(self.0),
                fmi2Status::fmi2OK
            );
            assert_eq!(
                abi::exit_initialization_mode::<Integrator>(self.0),
                fmi2Status::fmi2OK
            );
        }
    }
    fn set(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { abi::set_real::<Integrator>(self.0, &vr, 1, &value) }
    }
    fn get(&self, vr: u32) -> (fmi2Status, f64) {
        let mut value = f64::NAN;
        let status = unsafe { abi::get_real::<Integrator>(self.0, &vr, 1, &mut value) };
        (status, value)
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { abi::do_step::<Integrator>(self.0, t, h, fmi2True) }
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        unsafe { abi::free_instance::<Integrator>(self.0) }
    }
}

#[test]
fn per_step_calls_allocate_nothing() {
    let at_start = allocations();
    let inst = Handle::new("hot");
    assert!(
        allocations() > at_start,
        "the counter sees instantiation's allocations"
    );
    inst.init();
    let h = 1e-3;
    // Warm up once (first get computes outputs).
    assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.get(X.0).0, fmi2Status::fmi2OK);
    let before = allocations();
    let mut t = 0.0;
    for k in 0..1000 {
        assert_eq!(inst.set(U.0, k as f64 * 1e-3), fmi2Status::fmi2OK);
        assert_eq!(inst.step(t, h), fmi2Status::fmi2OK);
        t += h;
        assert_eq!(inst.get(X.0).0, fmi2Status::fmi2OK);
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 1000 set/step/get cycles"
    );
    // x = Σ 2·(k·1e-3)·1e-3 over k = 0..999
    let expected: f64 = (0..1000).map(|k| 2.0 * (k as f64 * 1e-3) * 1e-3).sum();
    assert!((inst.get(X.0).1 - expected).abs() < 1e-12);
}

#[test]
fn instances_are_independent_and_illegal_calls_are_refused() {
    let a = Handle::new("a");
    let b = Handle::new("b");
    assert_eq!(a.step(0.0, 0.1), fmi2Status::fmi2Error); // before initialization
    // a is in the Error state now; reset recovers it.
    assert_eq!(unsafe { abi::reset::<Integrator>(a.0) }, fmi2Status::fmi2OK);
    assert_eq!(b.set(K.0, 10.0), fmi2Status::fmi2OK);
    a.init();
    b.init();
    assert_eq!(a.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(b.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(a.step(0.0, 0.5), fmi2Status::fmi2OK);
    assert_eq!(b.step(0.0, 0.5), fmi2Status::fmi2OK);
    assert_eq!(a.get(X.0).1, 1.0);
    assert_eq!(b.get(X.0).1, 5.0);
    assert_eq!(a.set(X.0, 3.0), fmi2Status::fmi2Error); // output
    assert_eq!(b.set(K.0, 3.0), fmi2Status::fmi2Error); // fixed parameter after init
    assert_eq!(
        unsafe { abi::cancel_step::<Integrator>(a.0) },
        fmi2Status::fmi2Error
    );
    assert_eq!(b.get(X.0).1, 5.0);
}

#[test]
fn a_terminate_request_is_discard_with_terminated_true_and_outputs_at_the_last_successful_time() {
    let inst = Handle::new("end");
    inst.init();
    let terminated = |inst: &Handle| {
        let mut value = fmi2False;
        let status = unsafe {
            abi::get_boolean_status::<Integrator>(
                inst.0,
                fmi2_export::types::fmi2Terminated,
                &mut value,
            )
        };
        (status, value)
    };
    assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.step(0.0, 0.5), fmi2Status::fmi2OK);
    assert_eq!(terminated(&inst), (fmi2Status::fmi2OK, fmi2False));
    assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
    // FMI 2.0 §4.2.3: fmi2DoStep returns fmi2Discard, fmi2GetBooleanStatus(fmi2Terminated) is
    // fmi2True, fmi2GetRealStatus(fmi2LastSuccessfulTime) is the end of the step.
    assert_eq!(inst.step(0.5, 0.25), fmi2Status::fmi2Discard);
    assert_eq!(terminated(&inst), (fmi2Status::fmi2OK, fmi2True));
    let mut last = f64::NAN;
    let status = unsafe {
        abi::get_real_status::<Integrator>(
            inst.0,
            fmi2_export::types::fmi2LastSuccessfulTime,
            &mut last,
        )
    };
    assert_eq!((status, last), (fmi2Status::fmi2OK, 0.75));
    // The outputs are those after the step (x = 2·1·0.5 + 2·(-1)·0.25 = 0.5), readable.
    assert_eq!(inst.get(X.0), (fmi2Status::fmi2OK, 0.5));
    // Inputs are frozen; a master that sets them anyway (OMSimulator) is answered fmi2OK and
    // the values are ignored (the tolerance of Instance::set_values), fmi2Terminate is allowed.
    assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.get(X.0), (fmi2Status::fmi2OK, 0.5));
    assert_eq!(terminated(&inst), (fmi2Status::fmi2OK, fmi2True));
    assert_eq!(
        unsafe { abi::terminate::<Integrator>(inst.0) },
        fmi2Status::fmi2OK
    );
    let inst = Handle::new("end2");
    inst.init();
    assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.step(0.0, 0.25), fmi2Status::fmi2Discard);
    assert_eq!(
        unsafe { abi::terminate::<Integrator>(inst.0) },
        fmi2Status::fmi2OK
    );
}

#[test]
fn communication_point_is_checked_relative_to_time() {
    let inst = Handle::new("time");
    unsafe {
        assert_eq!(
            abi::setup_experiment::<Integrator>(inst.0, 0, 0.0, 1e6, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::enter_initialization_mode::<Integrator>(inst.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::exit_initialization_mode::<Integrator>(inst.0),
            fmi2Status::fmi2OK
        );
    }
    // 1e6 s start: a rounding-size difference (1e-7 s) passes, 1e-2 s does not.
    assert_eq!(inst.step(1e6 + 1e-7, 1e-3), fmi2Status::fmi2OK);
    assert_eq!(inst.step(1e6 + 1e-3 + 1e-2, 1e-3), fmi2Status::fmi2Error);
}

#[test]
fn fmu_states_round_trip_and_foreign_states_are_refused() {
    let inst = Handle::new("state");
    inst.init();
    assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.step(0.0, 0.5), fmi2Status::fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            abi::get_fmu_state::<Integrator>(inst.0, &mut state),
            fmi2Status::fmi2OK
        );
        assert_eq!(inst.step(0.5, 0.5), fmi2Status::fmi2OK);
        assert_eq!(inst.get(X.0).1, 2.0);
        assert_eq!(
            abi::set_fmu_state::<Integrator>(inst.0, state),
            fmi2Status::fmi2OK
        );
        assert_eq!(inst.get(X.0).1, 1.0);

        let mut size = 0;
        assert_eq!(
            abi::serialized_fmu_state_size::<Integrator>(inst.0, state, &mut size),
            fmi2Status::fmi2OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            abi::serialize_fmu_state::<Integrator>(inst.0, state, bytes.as_mut_ptr(), size),
            fmi2Status::fmi2OK
        );
        // Too small a buffer is an error, not an overflow.
        assert_eq!(
            abi::serialize_fmu_state::<Integrator>(inst.0, state, bytes.as_mut_ptr(), size - 1),
            fmi2Status::fmi2Error
        );
        assert_eq!(abi::reset::<Integrator>(inst.0), fmi2Status::fmi2OK);
        let mut restored: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            abi::deserialize_fmu_state::<Integrator>(inst.0, bytes.as_ptr(), size, &mut restored),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::set_fmu_state::<Integrator>(inst.0, restored),
            fmi2Status::fmi2OK
        );
        assert_eq!(inst.get(X.0).1, 1.0); // x came back through save_state/load_state
        assert_eq!(
            abi::free_fmu_state::<Integrator>(inst.0, &mut restored),
            fmi2Status::fmi2OK
        );
        assert!(restored.is_null());

        // A serialized state whose time is not a number is refused, not stepped from (the
        // state's time, 0.5 s, is the first f64 of that value in the bytes).
        let half = 0.5f64.to_le_bytes().map(|b| b as fmi2Byte);
        let at = bytes
            .windows(8)
            .position(|w| w == half)
            .expect("the state's time in its bytes");
        let mut nan_time = bytes.clone();
        nan_time[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes().map(|b| b as fmi2Byte));
        let mut refused: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            abi::deserialize_fmu_state::<Integrator>(inst.0, nan_time.as_ptr(), size, &mut refused),
            fmi2Status::fmi2Error
        );
        assert!(refused.is_null());

        // Another FMU (other GUID) refuses both the state object and the serialised bytes.
        let other = Handle::of(&OTHER_MODEL, "other");
        assert_eq!(
            abi::set_fmu_state::<Integrator>(other.0, state),
            fmi2Status::fmi2Error
        );
        assert_eq!(abi::reset::<Integrator>(other.0), fmi2Status::fmi2OK);
        let mut foreign: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            abi::deserialize_fmu_state::<Integrator>(other.0, bytes.as_ptr(), size, &mut foreign),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            abi::free_fmu_state::<Integrator>(inst.0, &mut state),
            fmi2Status::fmi2OK
        );
    }
}

/// A master that ends the run on the fmi2Discard of a termination request and then keeps
/// transferring its connections (OMSimulator): every fmi2Set* of an input is accepted and
/// ignored (the outputs stay those at the last successful time, the state stays StepFailed),
/// so fmi2Terminate and fmi2FreeInstance still succeed. What step mode refuses (an output, a
/// fixed parameter, an unknown reference) is still refused.
#[test]
fn sets_after_a_termination_request_are_ignored_and_the_run_still_ends_cleanly() {
    let inst = Handle::new("omsimulator");
    inst.init();
    assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.step(0.0, 0.5), fmi2Status::fmi2Discard);
    let x_end = inst.get(X.0);
    assert_eq!(x_end, (fmi2Status::fmi2OK, -1.0));
    for k in 0..3 {
        assert_eq!(
            inst.set(U.0, 10.0 + k as f64),
            fmi2Status::fmi2OK,
            "set {k}"
        );
        assert_eq!(inst.get(X.0), x_end, "outputs unchanged after set {k}");
    }
    // Every type of fmi2Set* (the block has Real variables only: an empty Integer, Boolean and
    // String set has nothing to refuse).
    unsafe {
        let none: [u32; 0] = [];
        assert_eq!(
            abi::set_integer::<Integrator>(inst.0, none.as_ptr(), 0, std::ptr::null()),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::set_boolean::<Integrator>(inst.0, none.as_ptr(), 0, std::ptr::null()),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::set_string::<Integrator>(inst.0, none.as_ptr(), 0, std::ptr::null()),
            fmi2Status::fmi2OK
        );
        let c = &*(inst.0 as *const fmi2_export::instance::Instance<Integrator>);
        assert_eq!(c.core.state, fmi2_export::instance::ModelState::StepFailed);
        assert!(c.warned_set_after_terminate, "the first ignored set warned");
    }
    assert_eq!(
        unsafe { abi::terminate::<Integrator>(inst.0) },
        fmi2Status::fmi2OK
    );
    drop(inst); // fmi2FreeInstance in Terminated

    // A set that step mode refuses is still an error after the request.
    for (what, vr) in [
        ("an output", X.0),
        ("a fixed parameter", K.0),
        ("unknown", 99),
    ] {
        let inst = Handle::new("refused");
        inst.init();
        assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
        assert_eq!(inst.step(0.0, 0.5), fmi2Status::fmi2Discard);
        assert_eq!(inst.set(vr, 1.0), fmi2Status::fmi2Error, "{what}");
    }

    // A restored FMU state keeps the request: sets are still tolerated after fmi2SetFMUstate.
    let inst = Handle::new("restored");
    inst.init();
    assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
    assert_eq!(inst.step(0.0, 0.5), fmi2Status::fmi2Discard);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            abi::get_fmu_state::<Integrator>(inst.0, &mut state),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::set_fmu_state::<Integrator>(inst.0, state),
            fmi2Status::fmi2OK
        );
    }
    assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
    unsafe {
        assert_eq!(
            abi::free_fmu_state::<Integrator>(inst.0, &mut state),
            fmi2Status::fmi2OK
        );
    }
}

/// fmi2Terminate succeeds in every state FMI 2.0 allows it (StepComplete, StepFailed) and is
/// refused elsewhere; fmi2FreeInstance frees in every state, also after a refused call.
#[test]
fn terminate_and_free_instance_in_every_state() {
    let terminate = |inst: &Handle| unsafe { abi::terminate::<Integrator>(inst.0) };
    // StepComplete, right after initialization and after a step.
    let inst = Handle::new("sc0");
    inst.init();
    assert_eq!(terminate(&inst), fmi2Status::fmi2OK);
    let inst = Handle::new("sc1");
    inst.init();
    assert_eq!(inst.step(0.0, 0.1), fmi2Status::fmi2OK);
    assert_eq!(terminate(&inst), fmi2Status::fmi2OK);
    // Terminated: freed; a second fmi2Terminate is illegal (then freed in Error).
    assert_eq!(terminate(&inst), fmi2Status::fmi2Error);
    // StepFailed after a termination request, with and without sets in between.
    for sets in [0, 2] {
        let inst = Handle::new("sf");
        inst.init();
        assert_eq!(inst.set(U.0, -1.0), fmi2Status::fmi2OK);
        assert_eq!(inst.step(0.0, 0.1), fmi2Status::fmi2Discard);
        for _ in 0..sets {
            assert_eq!(inst.set(U.0, 1.0), fmi2Status::fmi2OK);
        }
        assert_eq!(terminate(&inst), fmi2Status::fmi2OK);
    }
    // Instantiated and InitializationMode: illegal (freed in Error); freed untouched too.
    let inst = Handle::new("i");
    assert_eq!(terminate(&inst), fmi2Status::fmi2Error);
    drop(Handle::new("i-free"));
    let inst = Handle::new("im");
    unsafe {
        assert_eq!(
            abi::setup_experiment::<Integrator>(inst.0, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::enter_initialization_mode::<Integrator>(inst.0),
            fmi2Status::fmi2OK
        );
    }
    let im_free = Handle::new("im-free");
    unsafe {
        assert_eq!(
            abi::setup_experiment::<Integrator>(im_free.0, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            abi::enter_initialization_mode::<Integrator>(im_free.0),
            fmi2Status::fmi2OK
        );
    }
    drop(im_free);
    assert_eq!(terminate(&inst), fmi2Status::fmi2Error);
    // Error: illegal; reset recovers, then terminate works again.
    assert_eq!(
        unsafe { abi::reset::<Integrator>(inst.0) },
        fmi2Status::fmi2OK
    );
    inst.init();
    assert_eq!(terminate(&inst), fmi2Status::fmi2OK);
    // A null component: no crash.
    unsafe { abi::free_instance::<Integrator>(std::ptr::null_mut()) };
    assert_eq!(
        unsafe { abi::terminate::<Integrator>(std::ptr::null_mut()) },
        fmi2Status::fmi2Error
    );
}
