//! `export_fmi2!`: emits the 34 `extern "C"` functions of FMI 2.0 CS for one block.

/// Exports a [`Block`](crate::Block) as an FMI 2.0 Co-Simulation FMU.
///
/// `export_fmi2!(MyBlock, MODEL);` where `MODEL` is the generated
/// `static MODEL: fmi2_export::ModelInfo` (see the crate docs). Invoke it once, in the block
/// crate's `lib.rs`; the crate must be a `cdylib`. Each function's type is checked at compile
/// time against the FMI 2.0 function type (`fmi2_export::types::signatures`).
///
/// Two crates that both invoke it cannot be linked into one binary (the C names collide):
/// share logic through a crate that does not export.
#[macro_export]
macro_rules! export_fmi2 {
    ($block:ty, $model:expr) => {
        const _: () = {
            use $crate::abi;
            use $crate::types::*;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
                abi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
                abi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                logging_on: fmi2Boolean,
                n: size_t,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::set_debug_logging::<$block>(c, logging_on, n, categories) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    abi::instantiate::<$block>(
                        &$model,
                        instance_name,
                        fmu_type,
                        guid,
                        resource_location,
                        functions,
                        visible,
                        logging_on,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { abi::free_instance::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start_time: fmi2Real,
                stop_time_defined: fmi2Boolean,
                stop_time: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    abi::setup_experiment::<$block>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::enter_initialization_mode::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::exit_initialization_mode::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { abi::terminate::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { abi::reset::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::get_integer::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::get_boolean::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::get_string::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set_real::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::set_integer::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::set_boolean::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: size_t,
                value: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::set_string::<$block>(c, vr, nvr, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::get_fmu_state::<$block>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::set_fmu_state::<$block>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::free_fmu_state::<$block>(c, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut size_t,
            ) -> fmi2Status {
                unsafe { abi::serialized_fmu_state_size::<$block>(c, state, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: size_t,
            ) -> fmi2Status {
                unsafe { abi::serialize_fmu_state::<$block>(c, state, bytes, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: size_t,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::deserialize_fmu_state::<$block>(c, bytes, size, state) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknown: *const fmi2ValueReference,
                _n_unknown: size_t,
                _known: *const fmi2ValueReference,
                _n_known: size_t,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_directional_derivative::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: size_t,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set_real_input_derivatives::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: size_t,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real_output_derivatives::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                current_communication_point: fmi2Real,
                communication_step_size: fmi2Real,
                no_set_fmu_state_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    abi::do_step::<$block>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { abi::cancel_step::<$block>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { abi::get_status::<$block>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real_status::<$block>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::get_integer_status::<$block>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::get_boolean_status::<$block>(c, kind, value) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::get_string_status::<$block>(c, kind, value) }
            }

            // Compile-time check of every export against the FMI 2.0 function types.
            {
                use $crate::types::signatures as s;
                const _: [(); 34] = [(); $crate::types::C_PROTOTYPES.len()];
                const _: s::fmi2GetTypesPlatform = fmi2GetTypesPlatform;
                const _: s::fmi2GetVersion = fmi2GetVersion;
                const _: s::fmi2SetDebugLogging = fmi2SetDebugLogging;
                const _: s::fmi2Instantiate = fmi2Instantiate;
                const _: s::fmi2FreeInstance = fmi2FreeInstance;
                const _: s::fmi2SetupExperiment = fmi2SetupExperiment;
                const _: s::fmi2EnterInitializationMode = fmi2EnterInitializationMode;
                const _: s::fmi2ExitInitializationMode = fmi2ExitInitializationMode;
                const _: s::fmi2Terminate = fmi2Terminate;
                const _: s::fmi2Reset = fmi2Reset;
                const _: s::fmi2GetReal = fmi2GetReal;
                const _: s::fmi2GetInteger = fmi2GetInteger;
                const _: s::fmi2GetBoolean = fmi2GetBoolean;
                const _: s::fmi2GetString = fmi2GetString;
                const _: s::fmi2SetReal = fmi2SetReal;
                const _: s::fmi2SetInteger = fmi2SetInteger;
                const _: s::fmi2SetBoolean = fmi2SetBoolean;
                const _: s::fmi2SetString = fmi2SetString;
                const _: s::fmi2GetFMUstate = fmi2GetFMUstate;
                const _: s::fmi2SetFMUstate = fmi2SetFMUstate;
                const _: s::fmi2FreeFMUstate = fmi2FreeFMUstate;
                const _: s::fmi2SerializedFMUstateSize = fmi2SerializedFMUstateSize;
                const _: s::fmi2SerializeFMUstate = fmi2SerializeFMUstate;
                const _: s::fmi2DeSerializeFMUstate = fmi2DeSerializeFMUstate;
                const _: s::fmi2GetDirectionalDerivative = fmi2GetDirectionalDerivative;
                const _: s::fmi2SetRealInputDerivatives = fmi2SetRealInputDerivatives;
                const _: s::fmi2GetRealOutputDerivatives = fmi2GetRealOutputDerivatives;
                const _: s::fmi2DoStep = fmi2DoStep;
                const _: s::fmi2CancelStep = fmi2CancelStep;
                const _: s::fmi2GetStatus = fmi2GetStatus;
                const _: s::fmi2GetRealStatus = fmi2GetRealStatus;
                const _: s::fmi2GetIntegerStatus = fmi2GetIntegerStatus;
                const _: s::fmi2GetBooleanStatus = fmi2GetBooleanStatus;
                const _: s::fmi2GetStringStatus = fmi2GetStringStatus;
            }
        };
    };
}
