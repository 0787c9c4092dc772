//! Loading an FMU's shared library and resolving its FMI 2.0 functions.

use super::fmi2::signatures as s;
use super::fmi2::*;
use libloading::Library;
use std::path::Path;

/// The FMI 2.0 functions the orchestrator calls, resolved from one loaded library.
pub struct Fmi2Library {
    pub get_version: s::fmi2GetVersion,
    pub get_types_platform: s::fmi2GetTypesPlatform,
    pub instantiate: s::fmi2Instantiate,
    pub free_instance: s::fmi2FreeInstance,
    pub setup_experiment: s::fmi2SetupExperiment,
    pub enter_initialization_mode: s::fmi2EnterInitializationMode,
    pub exit_initialization_mode: s::fmi2ExitInitializationMode,
    pub terminate: s::fmi2Terminate,
    pub get_real: s::fmi2GetReal,
    pub get_integer: s::fmi2GetInteger,
    pub get_boolean: s::fmi2GetBoolean,
    pub set_real: s::fmi2SetReal,
    pub set_integer: s::fmi2SetInteger,
    pub set_boolean: s::fmi2SetBoolean,
    pub set_string: s::fmi2SetString,
    pub get_string: s::fmi2GetString,
    pub do_step: s::fmi2DoStep,
    pub get_boolean_status: s::fmi2GetBooleanStatus,
    // Last: dropped after the function pointers above are no longer usable.
    _library: Library,
}

impl Fmi2Library {
    /// Loads `path` and resolves every FMI 2.0 CS function; a missing one is an error naming it.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading an FMU runs its initialisers; that is what importing an FMU means.
        let library = unsafe { Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let missing: Vec<&str> = function_names()
            .filter(|name| unsafe { library.get::<*const ()>(name.as_bytes()) }.is_err())
            .collect();
        if missing.len() == function_names().len() {
            return Err(format!(
                "{} exports none of the FMI 2.0 functions (not an FMI 2.0 binary, or built without its exports)",
                path.display()
            ));
        }
        if !missing.is_empty() {
            return Err(format!(
                "{} does not export the FMI 2.0 function{} {}",
                path.display(),
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", ")
            ));
        }
        // SAFETY: each symbol exists (checked above) and has the FMI 2.0 signature by standard.
        unsafe {
            macro_rules! sym {
                ($name:literal) => {
                    *library
                        .get($name.as_bytes())
                        .map_err(|e| format!("{}: {e}", $name))?
                };
            }
            Ok(Self {
                get_version: sym!("fmi2GetVersion"),
                get_types_platform: sym!("fmi2GetTypesPlatform"),
                instantiate: sym!("fmi2Instantiate"),
                free_instance: sym!("fmi2FreeInstance"),
                setup_experiment: sym!("fmi2SetupExperiment"),
                enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
                exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
                terminate: sym!("fmi2Terminate"),
                get_real: sym!("fmi2GetReal"),
                get_integer: sym!("fmi2GetInteger"),
                get_boolean: sym!("fmi2GetBoolean"),
                set_real: sym!("fmi2SetReal"),
                set_integer: sym!("fmi2SetInteger"),
                set_boolean: sym!("fmi2SetBoolean"),
                set_string: sym!("fmi2SetString"),
                get_string: sym!("fmi2GetString"),
                do_step: sym!("fmi2DoStep"),
                get_boolean_status: sym!("fmi2GetBooleanStatus"),
                _library: library,
            })
        }
    }

    /// The version string the library reports (`fmi2GetVersion`), expected "2.0".
    pub fn version(&self) -> String {
        // SAFETY: fmi2GetVersion returns a static NUL-terminated string.
        unsafe {
            let p = (self.get_version)();
            if p.is_null() {
                String::new()
            } else {
                std::ffi::CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        }
    }
}
