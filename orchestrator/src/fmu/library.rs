//! Loading an FMU's shared library and resolving its FMI 2.0 functions.

use super::fmi2::*;
use libloading::Library;
use std::path::Path;

/// The FMI 2.0 functions the orchestrator calls, resolved from one loaded library.
pub struct Fmi2Library {
    pub get_version: fmi2GetVersionTYPE,
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2ComponentFunctionTYPE,
    pub exit_initialization_mode: fmi2ComponentFunctionTYPE,
    pub terminate: fmi2ComponentFunctionTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetIntegerTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetIntegerTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub do_step: fmi2DoStepTYPE,
    // Last: dropped after the function pointers above are no longer usable.
    _library: Library,
}

impl Fmi2Library {
    /// Loads `path` and resolves every FMI 2.0 CS function; a missing one is an error naming it.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading an FMU runs its initialisers; that is what importing an FMU means.
        let library = unsafe { Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let missing: Vec<&str> = REQUIRED_SYMBOLS
            .iter()
            .copied()
            .filter(|name| unsafe { library.get::<*const ()>(name.as_bytes()) }.is_err())
            .collect();
        if missing.len() == REQUIRED_SYMBOLS.len() {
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
                do_step: sym!("fmi2DoStep"),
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
