//! The C side of every FMI 2.0 CS function, generic over the block. The `export_fmi2!` macro
//! emits `#[no_mangle] extern "C"` wrappers that call these.
//!
//! Each function checks the instance pointer and the allowed-state mask, runs its body under
//! `catch_unwind` (a panic is logged and becomes fmi2Error, never an unwind into C), and moves
//! the instance to the Error/Fatal state when it returns fmi2Error/fmi2Fatal, as FMI 2.0 asks.
//!
//! # Safety
//! All functions are `unsafe`: they trust the importer to pass pointers as the FMI 2.0
//! standard specifies (arrays of `nvr` elements, a component from our fmi2Instantiate).
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::block::Block;
use crate::instance::{Core, Instance, ModelState, mask};
use crate::logger::Logger;
use crate::model::{ModelInfo, VarType};
use crate::serialize;
use crate::types::*;
use crate::uri::resource_dir_from_uri;

use fmi2Status::*;

static TYPES_PLATFORM: &CStr = c"default";
static VERSION: &CStr = c"2.0";

pub fn get_types_platform() -> *const fmi2Char {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const fmi2Char {
    VERSION.as_ptr()
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}

/// The instance behind `c`, the state check, the panic guard and the error-state rule.
unsafe fn with_instance<B: Block>(
    c: fmi2Component,
    func: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<B>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: a non-null component is one we returned from fmi2Instantiate (caller contract).
    let instance = unsafe { &mut *(c as *mut Instance<B>) };
    let state = instance.core.state;
    if state as u32 & allowed == 0 {
        instance.log.error(format_args!(
            "{func}: illegal call sequence in state {state:?}"
        ));
        if state != ModelState::Fatal {
            instance.core.state = ModelState::Error;
        }
        return fmi2Error;
    }
    let status = match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(status) => status,
        Err(payload) => {
            instance.log.log(
                fmi2Error,
                crate::logger::CATEGORY_STATUS_ERROR,
                format_args!(
                    "{func}: internal error (panic): {}",
                    panic_message(&*payload)
                ),
            );
            fmi2Error
        }
    };
    match status {
        fmi2Error => instance.core.state = ModelState::Error,
        fmi2Fatal => instance.core.state = ModelState::Fatal,
        _ => {}
    }
    status
}

/// A C string argument as &str, or None when null or not UTF-8.
unsafe fn c_str<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-null strings from the importer are NUL-terminated (FMI 2.0 §2.1.2).
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// A C array argument as a slice (empty when n = 0, None when null with n > 0).
unsafe fn slice<'a, T>(p: *const T, n: size_t) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes arrays of n elements (FMI 2.0 §2.1.7).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as for `slice`, and the importer owns the output array exclusively.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

pub unsafe fn instantiate<B: Block>(
    model: &'static ModelInfo,
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the importer's callback struct (caller contract).
        let callbacks = unsafe { *functions };
        let name = unsafe { c_str(instance_name) }.unwrap_or("");
        let log = Logger::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            name,
            logging_on != fmi2False,
            model.log_categories,
        );
        let fail = |message: std::fmt::Arguments<'_>| {
            log.error(format_args!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail(format_args!("instanceName is empty or not UTF-8"));
        }
        if fmu_type != fmi2CoSimulation {
            return fail(format_args!(
                "{} supports Co-Simulation only (fmuType {fmu_type} requested)",
                model.model_identifier
            ));
        }
        match unsafe { c_str(guid) } {
            Some(g) if g == model.guid => {}
            other => {
                return fail(format_args!(
                    "GUID '{}' does not match the modelDescription's '{}'",
                    other.unwrap_or("<null>"),
                    model.guid
                ));
            }
        }
        let resources_dir = match unsafe { c_str(resource_location) } {
            None | Some("") => None,
            Some(uri) => match resource_dir_from_uri(uri) {
                Ok(dir) => Some(dir),
                Err(e) => return fail(format_args!("{e}")),
            },
        };
        match Instance::<B>::new(model, name.to_owned(), resources_dir, log) {
            Ok(instance) => {
                instance.log.event(format_args!(
                    "instantiated {} (resources: {:?})",
                    model.model_identifier, instance.resources_dir
                ));
                Box::into_raw(Box::new(instance)) as fmi2Component
            }
            Err(e) => {
                // `log` moved into the failed constructor; report through a fresh one.
                let log = Logger::new(
                    callbacks.logger,
                    callbacks.componentEnvironment,
                    name,
                    true,
                    model.log_categories,
                );
                log.error(format_args!("fmi2Instantiate: {e}"));
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn free_instance<B: Block>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once (caller contract).
    let instance = unsafe { Box::from_raw(c as *mut Instance<B>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
}

pub unsafe fn set_debug_logging<B: Block>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
            let Some(raw) = slice(categories, n_categories) else {
                return inst.fail("fmi2SetDebugLogging", format_args!("categories is null"));
            };
            let mut names = Vec::with_capacity(raw.len());
            for &p in raw {
                match c_str(p) {
                    Some(name) => names.push(name),
                    None => {
                        return inst.fail(
                            "fmi2SetDebugLogging",
                            format_args!("a category name is null or not UTF-8"),
                        );
                    }
                }
            }
            let selection = (!names.is_empty()).then_some(names.as_slice());
            match inst.log.configure(logging_on != fmi2False, selection) {
                Ok(()) => fmi2OK,
                Err(e) => inst.fail("fmi2SetDebugLogging", format_args!("{e}")),
            }
        })
    }
}

pub unsafe fn setup_experiment<B: Block>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
            inst.setup_experiment(
                start_time,
                (stop_time_defined != fmi2False).then_some(stop_time),
            )
        })
    }
}

pub unsafe fn enter_initialization_mode<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2EnterInitializationMode",
            mask::ENTER_INITIALIZATION_MODE,
            Instance::enter_initialization_mode,
        )
    }
}

pub unsafe fn exit_initialization_mode<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2ExitInitializationMode",
            mask::EXIT_INITIALIZATION_MODE,
            Instance::exit_initialization_mode,
        )
    }
}

pub unsafe fn terminate<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<B>(c, "fmi2Terminate", mask::TERMINATE, Instance::terminate) }
}

pub unsafe fn reset<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<B>(c, "fmi2Reset", mask::RESET, Instance::reset) }
}

pub unsafe fn get_real<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_slices_out::<B, _>(c, "fmi2GetReal", mask::GET, vr, nvr, value, |i, v, o| {
            i.get_reals(v, o)
        })
    }
}

pub unsafe fn get_integer<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_slices_out::<B, _>(c, "fmi2GetInteger", mask::GET, vr, nvr, value, |i, v, o| {
            i.get_integers(v, o)
        })
    }
}

pub unsafe fn get_boolean<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_slices_out::<B, _>(c, "fmi2GetBoolean", mask::GET, vr, nvr, value, |i, v, o| {
            i.get_booleans(v, o)
        })
    }
}

pub unsafe fn get_string<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2String,
) -> fmi2Status {
    // The pointers stay valid until the variable is set again (the store owns the strings).
    unsafe {
        with_slices_out::<B, _>(c, "fmi2GetString", mask::GET, vr, nvr, value, |i, v, o| {
            for (&r, slot) in v.iter().zip(o.iter_mut()) {
                match i.get_string(r) {
                    Ok(s) => *slot = s.as_ptr(),
                    Err(status) => return status,
                }
            }
            fmi2OK
        })
    }
}

/// The instance and the C arrays of a get (`vr` in, `value` out) as slices of `nvr`.
unsafe fn with_slices_out<B: Block, T>(
    c: fmi2Component,
    func: &str,
    allowed: u32,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut T,
    body: impl FnOnce(&mut Instance<B>, &[u32], &mut [T]) -> fmi2Status,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, func, allowed, |inst| {
            match (slice(vr, nvr), slice_mut(value, nvr)) {
                (Some(vrs), Some(out)) => body(inst, vrs, out),
                _ => inst.fail(func, format_args!("null array with nvr = {nvr}")),
            }
        })
    }
}

/// The instance and the C arrays of a set (`vr` and `value` in) as slices of `nvr`.
unsafe fn with_slices_in<B: Block, T>(
    c: fmi2Component,
    func: &str,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const T,
    body: impl FnOnce(&mut Instance<B>, &[u32], &[T]) -> fmi2Status,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, func, mask::SET_TOLERATED, |inst| {
            match (slice(vr, nvr), slice(value, nvr)) {
                (Some(vrs), Some(values)) => body(inst, vrs, values),
                _ => inst.fail(func, format_args!("null array with nvr = {nvr}")),
            }
        })
    }
}

pub unsafe fn set_real<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_slices_in::<B, _>(c, "fmi2SetReal", vr, nvr, value, |i, v, x| {
            i.set_reals(v, x)
        })
    }
}

pub unsafe fn set_integer<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_slices_in::<B, _>(c, "fmi2SetInteger", vr, nvr, value, |i, v, x| {
            i.set_integers(v, x)
        })
    }
}

pub unsafe fn set_boolean<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_slices_in::<B, _>(c, "fmi2SetBoolean", vr, nvr, value, |i, v, x| {
            i.set_booleans(v, x)
        })
    }
}

pub unsafe fn set_string<B: Block>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_slices_in::<B, _>(c, "fmi2SetString", vr, nvr, value, |inst, vrs, values| {
            // All or nothing: every value checked before the first is written, so a refused
            // call leaves the instance as it was (its serialized state stays restorable).
            let check = |v: fmi2String| -> Result<(), &'static str> {
                if v.is_null() {
                    return Err("null string");
                }
                // SAFETY: non-null strings from the importer are NUL-terminated.
                if CStr::from_ptr(v as *const c_char).to_str().is_err() {
                    return Err("not UTF-8");
                }
                Ok(())
            };
            if let Some((r, why)) = vrs
                .iter()
                .zip(values)
                .find_map(|(&r, &v)| check(v).err().map(|why| (r, why)))
            {
                return inst.fail(
                    "fmi2SetString",
                    format_args!("value for vr {r}: {why}; no value of this call was set"),
                );
            }
            inst.set_values("fmi2SetString", VarType::String, vrs, values, |i, r, v| {
                // SAFETY: checked above: non-null, NUL-terminated UTF-8.
                i.core
                    .vars
                    .set_c_string(r, CStr::from_ptr(v as *const c_char));
                Ok(())
            })
        })
    }
}

/// What an `fmi2FMUstate` points to: a copy of the instance core, tagged with the model it
/// belongs to so that a state of another FMU is refused instead of misread.
#[repr(C)]
struct Snapshot<B> {
    model: *const ModelInfo,
    core: Core<B>,
}

/// The snapshot behind `state`, or an error naming `func` when it is null or foreign.
unsafe fn snapshot<'a, B: Block>(
    inst: &Instance<B>,
    func: &str,
    state: fmi2FMUstate,
) -> Result<&'a mut Snapshot<B>, fmi2Status> {
    if state.is_null() {
        return Err(inst.fail(func, format_args!("FMUstate is null")));
    }
    // SAFETY: FMU states come from our fmi2GetFMUstate/fmi2DeSerializeFMUstate (caller
    // contract); the tag, first field of a repr(C) struct, catches states of other FMUs.
    let snapshot = unsafe { &mut *(state as *mut Snapshot<B>) };
    if !std::ptr::eq(snapshot.model, inst.model) {
        return Err(inst.fail(func, format_args!("FMUstate does not belong to this FMU")));
    }
    Ok(snapshot)
}

/// Stores `core` in the importer's state object: a new one if `*state` is null, else the
/// earlier one is reused (FMI 2.0 §2.1.8).
unsafe fn store_snapshot<B: Block>(
    inst: &Instance<B>,
    func: &str,
    state: *mut fmi2FMUstate,
    core: Core<B>,
) -> fmi2Status {
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(Snapshot {
                model: inst.model,
                core,
            })) as fmi2FMUstate;
            return fmi2OK;
        }
        match snapshot(inst, func, *state) {
            Ok(snap) => {
                snap.core = core;
                fmi2OK
            }
            Err(status) => status,
        }
    }
}

pub unsafe fn get_fmu_state<B: Block>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2GetFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate", format_args!("FMUstate pointer is null"));
            }
            store_snapshot(inst, "fmi2GetFMUstate", state, inst.core.clone())
        })
    }
}

pub unsafe fn set_fmu_state<B: Block>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2SetFMUstate",
            mask::FMU_STATE,
            |inst| match snapshot(inst, "fmi2SetFMUstate", state) {
                Ok(snap) => {
                    inst.core.clone_from(&snap.core);
                    fmi2OK
                }
                Err(status) => status,
            },
        )
    }
}

pub unsafe fn free_fmu_state<B: Block>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2FreeFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() || (*state).is_null() {
                return fmi2OK; // nothing to free
            }
            if let Err(status) = snapshot(inst, "fmi2FreeFMUstate", *state) {
                return status;
            }
            drop(Box::from_raw(*state as *mut Snapshot<B>));
            *state = std::ptr::null_mut();
            fmi2OK
        })
    }
}

pub unsafe fn serialized_fmu_state_size<B: Block>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2SerializedFMUstateSize", mask::FMU_STATE, |inst| {
            let func = "fmi2SerializedFMUstateSize";
            if size.is_null() {
                return inst.fail(func, format_args!("size pointer is null"));
            }
            match snapshot(inst, func, state) {
                Ok(snap) => {
                    *size = serialize::serialize(inst.model, &snap.core).len();
                    fmi2OK
                }
                Err(status) => status,
            }
        })
    }
}

pub unsafe fn serialize_fmu_state<B: Block>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2SerializeFMUstate", mask::FMU_STATE, |inst| {
            let func = "fmi2SerializeFMUstate";
            let data = match snapshot(inst, func, state) {
                Ok(snap) => serialize::serialize(inst.model, &snap.core),
                Err(status) => return status,
            };
            let Some(out) = slice_mut(bytes as *mut u8, size) else {
                return inst.fail(func, format_args!("byte array is null"));
            };
            if out.len() < data.len() {
                return inst.fail(
                    func,
                    format_args!("buffer of {size} bytes, the state needs {}", data.len()),
                );
            }
            out[..data.len()].copy_from_slice(&data);
            fmi2OK
        })
    }
}

pub unsafe fn deserialize_fmu_state<B: Block>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: size_t,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| {
            let func = "fmi2DeSerializeFMUstate";
            let (Some(data), false) = (slice(bytes as *const u8, size), state.is_null()) else {
                return inst.fail(func, format_args!("null byte array or FMUstate pointer"));
            };
            let saved = match serialize::deserialize(inst.model, &inst.start_vars, data) {
                Ok(saved) => saved,
                Err(e) => return inst.fail(func, format_args!("{e}")),
            };
            let block = match inst.rebuild_block(&saved) {
                Ok(block) => block,
                Err(e) => return inst.fail(func, format_args!("restoring the block: {e}")),
            };
            let core = Core {
                state: saved.state,
                time_s: saved.time_s,
                start_time_s: saved.start_time_s,
                stop_time_s: saved.stop_time_s,
                vars: saved.vars,
                block,
                outputs_stale: saved.outputs_stale,
                needs_initialize: saved.needs_initialize,
                terminate_requested: saved.terminate_requested,
            };
            store_snapshot(inst, func, state, core)
        })
    }
}

pub unsafe fn get_directional_derivative<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2GetDirectionalDerivative",
            mask::GET_DIRECTIONAL_DERIVATIVE,
            |inst| {
                inst.fail(
                    "fmi2GetDirectionalDerivative",
                    format_args!("not supported (providesDirectionalDerivative=\"false\")"),
                )
            },
        )
    }
}

pub unsafe fn set_real_input_derivatives<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2SetRealInputDerivatives",
            mask::SET_REAL_INPUT_DERIVATIVES,
            |inst| {
                inst.fail(
                    "fmi2SetRealInputDerivatives",
                    format_args!("not supported (canInterpolateInputs=\"false\")"),
                )
            },
        )
    }
}

pub unsafe fn get_real_output_derivatives<B: Block>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<B>(
            c,
            "fmi2GetRealOutputDerivatives",
            mask::GET_REAL_OUTPUT_DERIVATIVES,
            |inst| {
                inst.fail(
                    "fmi2GetRealOutputDerivatives",
                    format_args!("not supported (maxOutputDerivativeOrder=\"0\")"),
                )
            },
        )
    }
}

pub unsafe fn do_step<B: Block>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, "fmi2DoStep", mask::DO_STEP, |inst| {
            inst.do_step(current_communication_point, communication_step_size)
        })
    }
}

pub unsafe fn cancel_step<B: Block>(c: fmi2Component) -> fmi2Status {
    // Steps complete synchronously, so there is never a step to cancel: always illegal.
    unsafe { with_instance::<B>(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| fmi2Error) }
}

/// Shared body of fmi2Get*Status: write the value, or answer fmi2Discard for a kind this
/// FMU does not report (FMI 2.0 §4.2.3).
unsafe fn get_status_value<B: Block, T>(
    c: fmi2Component,
    func: &str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl Fn(&Instance<B>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with_instance::<B>(c, func, mask::GET_STATUS, |inst| {
            if value.is_null() {
                return inst.fail(func, format_args!("value pointer is null"));
            }
            match answer(inst, kind) {
                Some(v) => {
                    *value = v;
                    fmi2OK
                }
                None => fmi2Discard,
            }
        })
    }
}

pub unsafe fn get_status<B: Block>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // fmi2DoStepStatus / fmi2PendingStatus only mean something after fmi2Pending: Discard.
    unsafe { get_status_value::<B, _>(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_real_status<B: Block>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get_status_value::<B, _>(c, "fmi2GetRealStatus", kind, value, |inst, kind| {
            (kind == fmi2LastSuccessfulTime).then_some(inst.core.time_s)
        })
    }
}

pub unsafe fn get_integer_status<B: Block>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { get_status_value::<B, _>(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_boolean_status<B: Block>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_status_value::<B, _>(c, "fmi2GetBooleanStatus", kind, value, |inst, kind| {
            (kind == fmi2Terminated).then_some(fmi2Boolean::from(inst.core.terminate_requested))
        })
    }
}

pub unsafe fn get_string_status<B: Block>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { get_status_value::<B, _>(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}
