//! The C types of the FMI 2.0 standard (fmi2TypesPlatform.h, fmi2FunctionTypes.h), written by
//! hand so that no bindgen/libclang is needed.
//!
//! Every exported function's type is declared once in [`fmi2_signatures!`]: from that single
//! list come the Rust function-pointer aliases (`fmi2DoStepTYPE`, ...) that the export macro
//! checks each `extern "C"` function against, and the C prototypes ([`C_PROTOTYPES`]) that a
//! test compiles against the official header so that any mismatch fails.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
/// `fmi2Type` is a C enum; received from the caller, so kept as an integer and matched.
pub type fmi2Type = c_int;
/// `fmi2StatusKind` is a C enum; received from the caller, so kept as an integer and matched.
pub type fmi2StatusKind = c_int;
pub type size_t = usize;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// Return status of every FMI function (only ever produced by us, so a Rust enum is sound).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    fmi2OK = 0,
    fmi2Warning = 1,
    fmi2Discard = 2,
    fmi2Error = 3,
    fmi2Fatal = 4,
    fmi2Pending = 5,
}

/// `fmi2CallbackLogger`: printf-style, so messages are passed as the format with `%` escaped
/// (and `#`, reserved for variable references: `logger::escape_message`).
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(size_t, size_t) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

impl fmi2Status {
    /// The status an FMU returned as a raw C `int`; `None` if out of range (a faulty FMU).
    pub fn from_raw(raw: c_int) -> Option<Self> {
        Some(match raw {
            0 => Self::fmi2OK,
            1 => Self::fmi2Warning,
            2 => Self::fmi2Discard,
            3 => Self::fmi2Error,
            4 => Self::fmi2Fatal,
            5 => Self::fmi2Pending,
            _ => return None,
        })
    }

    /// The name the standard gives this status (`"fmi2OK"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::fmi2OK => "fmi2OK",
            Self::fmi2Warning => "fmi2Warning",
            Self::fmi2Discard => "fmi2Discard",
            Self::fmi2Error => "fmi2Error",
            Self::fmi2Fatal => "fmi2Fatal",
            Self::fmi2Pending => "fmi2Pending",
        }
    }
}

pub mod import {
    //! The types for the importing side (a master loading FMUs). Everything an FMU hands back,
    //! return values and the logger's and stepFinished's status argument, is `fmi2Status` as
    //! the raw C `int`: a Rust enum receiving an out-of-range value from a faulty FMU would be
    //! undefined behaviour. All other types are the shared ones.
    #![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

    pub use super::{
        fmi2Boolean, fmi2Byte, fmi2CallbackAllocateMemory, fmi2CallbackFreeMemory, fmi2Char,
        fmi2CoSimulation, fmi2Component, fmi2ComponentEnvironment, fmi2DoStepStatus, fmi2FMUstate,
        fmi2False, fmi2Integer, fmi2LastSuccessfulTime, fmi2ModelExchange, fmi2PendingStatus,
        fmi2Real, fmi2StatusKind, fmi2String, fmi2Terminated, fmi2True, fmi2Type,
        fmi2ValueReference, size_t,
    };
    use std::ffi::c_int;

    /// `fmi2Status` as received from an FMU (see the module comment).
    pub type fmi2Status = c_int;
    pub const fmi2OK: fmi2Status = super::fmi2Status::fmi2OK as c_int;
    pub const fmi2Warning: fmi2Status = super::fmi2Status::fmi2Warning as c_int;
    pub const fmi2Discard: fmi2Status = super::fmi2Status::fmi2Discard as c_int;
    pub const fmi2Error: fmi2Status = super::fmi2Status::fmi2Error as c_int;
    pub const fmi2Fatal: fmi2Status = super::fmi2Status::fmi2Fatal as c_int;
    pub const fmi2Pending: fmi2Status = super::fmi2Status::fmi2Pending as c_int;

    /// Name of a raw status value, or `"invalid fmi2Status"`.
    pub fn status_name(status: fmi2Status) -> &'static str {
        super::fmi2Status::from_raw(status).map_or("invalid fmi2Status", super::fmi2Status::name)
    }

    /// Variadic in C (printf-style); a Rust callback receives the fixed arguments only.
    pub type fmi2CallbackLogger = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );
    pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

    /// Same layout as [`super::fmi2CallbackFunctions`], with the importer's callback types.
    #[repr(C)]
    #[derive(Clone, Copy)]
    pub struct fmi2CallbackFunctions {
        pub logger: Option<fmi2CallbackLogger>,
        pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
        pub freeMemory: Option<fmi2CallbackFreeMemory>,
        pub stepFinished: Option<fmi2StepFinished>,
        pub componentEnvironment: fmi2ComponentEnvironment,
    }

    pub use super::import_signatures as signatures;

    /// Names of every function an FMI 2.0 Co-Simulation FMU must export (common + CS).
    pub fn function_names() -> impl ExactSizeIterator<Item = &'static str> {
        super::C_PROTOTYPES.iter().map(|prototype| prototype.0)
    }
}

/// Declares each FMI 2.0 Co-Simulation function once: a Rust alias `<name>TYPE` and one entry
/// of [`C_PROTOTYPES`] (name, C return type, C parameter types) built from the same tokens.
macro_rules! fmi2_signatures {
    ($( $name:ident => fn( $($arg:ty),* ) -> $ret:ty ;)*) => {
        signature_aliases!($( $name ( $($arg),* ) -> $ret ;)*);
        /// (function name, Rust return type tokens, Rust parameter type tokens) of every export.
        pub const C_PROTOTYPES: &[(&str, &str, &[&str])] = &[
            $( (stringify!($name), stringify!($ret), &[$(stringify!($arg)),*]) ),*
        ];
    };
}

/// Emits `pub type <name>TYPE = unsafe extern "C" fn(..) -> ..;` (names given explicitly
/// because declarative macros cannot concatenate identifiers).
macro_rules! signature_aliases {
    ($( $name:ident ( $($arg:ty),* ) -> $ret:ty ;)*) => {
        pub mod signatures {
            //! `unsafe extern "C" fn` types of the exported functions, one per FMI function,
            //! named like the functions themselves.
            #![allow(non_camel_case_types, non_snake_case)]
            use super::*;
            $( pub type $name = unsafe extern "C" fn($($arg),*) -> $ret; )*
        }
        pub mod import_signatures {
            //! The same function types as seen by an importer: the tokens resolve against
            //! [`super::import`], so every `fmi2Status` is the raw integer. Reached as
            //! `import::signatures`.
            #![allow(non_camel_case_types, non_snake_case)]
            use super::import::*;
            $( pub type $name = unsafe extern "C" fn($($arg),*) -> $ret; )*
        }
    };
}

fmi2_signatures! {
    fmi2GetTypesPlatform => fn() -> *const fmi2Char;
    fmi2GetVersion => fn() -> *const fmi2Char;
    fmi2SetDebugLogging => fn(fmi2Component, fmi2Boolean, size_t, *const fmi2String) -> fmi2Status;
    fmi2Instantiate => fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance => fn(fmi2Component) -> ();
    fmi2SetupExperiment => fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode => fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode => fn(fmi2Component) -> fmi2Status;
    fmi2Terminate => fn(fmi2Component) -> fmi2Status;
    fmi2Reset => fn(fmi2Component) -> fmi2Status;
    fmi2GetReal => fn(fmi2Component, *const fmi2ValueReference, size_t, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger => fn(fmi2Component, *const fmi2ValueReference, size_t, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean => fn(fmi2Component, *const fmi2ValueReference, size_t, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString => fn(fmi2Component, *const fmi2ValueReference, size_t, *mut fmi2String) -> fmi2Status;
    fmi2SetReal => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate => fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate => fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate => fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize => fn(fmi2Component, fmi2FMUstate, *mut size_t) -> fmi2Status;
    fmi2SerializeFMUstate => fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, size_t) -> fmi2Status;
    fmi2DeSerializeFMUstate => fn(fmi2Component, *const fmi2Byte, size_t, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2ValueReference, size_t, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2SetRealInputDerivatives => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivatives => fn(fmi2Component, *const fmi2ValueReference, size_t, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStep => fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep => fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus => fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus => fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus => fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus => fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus => fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

/// Translates a Rust type as `stringify!` renders it (`* const fmi2Real`, `size_t`, `()`)
/// into C (`const fmi2Real*`, `size_t`, `void`).
pub fn rust_type_to_c(rust: &str) -> String {
    let spaced = rust.replace("*const", "* const").replace("*mut", "* mut");
    let compact: String = spaced.split_whitespace().collect::<Vec<_>>().join(" ");
    if compact == "()" {
        return "void".to_owned();
    }
    if let Some(inner) = compact.strip_prefix("* const ") {
        return format!("const {}*", rust_type_to_c(inner));
    }
    if let Some(inner) = compact.strip_prefix("* mut ") {
        return format!("{}*", rust_type_to_c(inner));
    }
    compact
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointer_types_translate_to_c() {
        assert_eq!(rust_type_to_c("* const fmi2Real"), "const fmi2Real*");
        assert_eq!(rust_type_to_c("* mut fmi2String"), "fmi2String*");
        assert_eq!(rust_type_to_c("*mut *mut fmi2Real"), "fmi2Real**");
        assert_eq!(rust_type_to_c("()"), "void");
        assert_eq!(rust_type_to_c("size_t"), "size_t");
    }

    #[test]
    fn raw_status_round_trips_and_rejects_out_of_range() {
        for status in [
            fmi2Status::fmi2OK,
            fmi2Status::fmi2Warning,
            fmi2Status::fmi2Discard,
            fmi2Status::fmi2Error,
            fmi2Status::fmi2Fatal,
            fmi2Status::fmi2Pending,
        ] {
            assert_eq!(fmi2Status::from_raw(status as c_int), Some(status));
            assert_eq!(import::status_name(status as c_int), status.name());
        }
        assert_eq!(fmi2Status::from_raw(6), None);
        assert_eq!(fmi2Status::from_raw(-1), None);
        assert_eq!(import::status_name(6), "invalid fmi2Status");
        assert_eq!(import::fmi2Discard, 2);
    }

    #[test]
    fn import_callbacks_have_the_export_layout() {
        use std::mem::{align_of, size_of};
        assert_eq!(
            size_of::<import::fmi2CallbackFunctions>(),
            size_of::<fmi2CallbackFunctions>()
        );
        assert_eq!(
            align_of::<import::fmi2CallbackFunctions>(),
            align_of::<fmi2CallbackFunctions>()
        );
        assert_eq!(size_of::<fmi2Status>(), size_of::<import::fmi2Status>());
        assert_eq!(import::function_names().len(), 34);
    }

    #[test]
    fn every_cs_function_is_declared_once() {
        assert_eq!(C_PROTOTYPES.len(), 34);
        let mut names: Vec<_> = C_PROTOTYPES.iter().map(|p| p.0).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
    }
}
