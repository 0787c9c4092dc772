//! The importer's `fmi2CallbackLogger`. The standard's logger is a variadic, printf-style C
//! function, which stable Rust cannot define; the C shim `csrc/fmi2_logger.c` (compiled by
//! build.rs) is the callback the FMUs get. It formats each message with its arguments by
//! `vsnprintf` into a fixed stack buffer of [`LOG_CAPACITY`] bytes and calls [`sink`] with the
//! text. A longer message is cut to `LOG_CAPACITY - 1` bytes and the log line says so, with the
//! full length.

use super::fmi2::*;
use crate::log;
use std::cell::RefCell;
use std::ffi::{CStr, c_char, c_int, c_void};

/// Bytes of the shim's message buffer, NUL included (`ORCHESTRATOR_LOG_CAPACITY` in
/// csrc/fmi2_logger.h).
pub const LOG_CAPACITY: usize = 4096;

type Sink = unsafe extern "C" fn(
    context: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    text: *const c_char,
    full_length: usize,
    format_failed: c_int,
);

/// `orchestrator_log_environment` of csrc/fmi2_logger.h: what the FMUs get as their
/// `fmi2ComponentEnvironment`.
#[repr(C)]
struct CEnvironment {
    sink: Option<Sink>,
    context: *mut c_void,
}

unsafe extern "C" {
    /// The C shim (csrc/fmi2_logger.c), of the standard's `fmi2CallbackLogger` type.
    fn orchestrator_fmi2_logger(
        environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// What one instance's log messages update.
struct LoggerState {
    /// The last message logged with status Discard/Error/Fatal, for the failure report.
    last_error: RefCell<String>,
}

/// The logger of one FMU instance: the callback to pass in `fmi2CallbackFunctions` and its
/// component environment, which must stay at a fixed address (both are boxed) while the
/// instance lives.
pub struct InstanceLogger {
    environment: Box<CEnvironment>,
    state: Box<LoggerState>,
}

impl InstanceLogger {
    pub fn new() -> Self {
        let state = Box::new(LoggerState {
            last_error: RefCell::new(String::new()),
        });
        let environment = Box::new(CEnvironment {
            sink: Some(sink),
            context: &*state as *const LoggerState as *mut c_void,
        });
        Self { environment, state }
    }

    /// The `logger` entry of `fmi2CallbackFunctions`.
    pub fn callback(&self) -> fmi2CallbackLogger {
        orchestrator_fmi2_logger
    }

    /// The `componentEnvironment` entry of `fmi2CallbackFunctions`.
    pub fn component_environment(&self) -> fmi2ComponentEnvironment {
        &*self.environment as *const CEnvironment as *mut c_void
    }

    /// The last message logged with status Discard, Error or Fatal ("" if none).
    pub fn last_error(&self) -> String {
        self.state.last_error.borrow().clone()
    }
}

impl Default for InstanceLogger {
    fn default() -> Self {
        Self::new()
    }
}

unsafe fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the shim passes NUL-terminated strings that live during the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The text of a log line from what the shim passes.
fn message_text(text: String, full_length: usize, format_failed: bool) -> String {
    // FMI 2.0 writes a literal '#' as "##" ('#' alone opens a variable reference, #r12#).
    let mut message = if text.contains("##") {
        text.replace("##", "#")
    } else {
        text
    };
    if format_failed {
        message.push_str(" [unformatted: vsnprintf refused the format]");
    } else if full_length >= LOG_CAPACITY {
        message.push_str(&format!(
            " [truncated: {} of {full_length} bytes shown]",
            LOG_CAPACITY - 1
        ));
    }
    message
}

/// Called by the C shim with one formatted message.
#[allow(non_upper_case_globals)] // the status constants keep the standard's C names
unsafe extern "C" fn sink(
    context: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    text: *const c_char,
    full_length: usize,
    format_failed: c_int,
) {
    // No panic may cross back into C.
    let _ = std::panic::catch_unwind(|| {
        let level = match status {
            fmi2OK | fmi2Pending => log::Level::Info,
            fmi2Warning => log::Level::Warning,
            _ => log::Level::Error,
        };
        // A message nobody sees and no failure report needs costs no allocation (an FMU may
        // log at every step).
        if !log::enabled(level) && status < fmi2Discard {
            return;
        }
        // SAFETY: the strings are valid for the duration of the callback.
        let (instance, category, text) =
            unsafe { (c_text(instance_name), c_text(category), c_text(text)) };
        let message = message_text(text, full_length, format_failed != 0);
        if status >= fmi2Discard && !context.is_null() {
            // SAFETY: context is the LoggerState boxed by the InstanceLogger, alive while the
            // instance is.
            let state = unsafe { &*(context as *const LoggerState) };
            if let Ok(mut last) = state.last_error.try_borrow_mut() {
                last.clone_from(&message);
            }
        }
        log::emit(
            level,
            &format!("[{instance}] {} {category}: {message}", status_name(status)),
        );
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    #[test]
    fn an_escaped_hash_is_shown_as_one() {
        assert_eq!(
            message_text("capsule link##2 at 0.01 m".into(), 10, false),
            "capsule link#2 at 0.01 m"
        );
    }

    /// Calls the shim the way a C FMU does (a variadic call) and returns the instance's last
    /// error message.
    #[test]
    fn the_shim_formats_printf_arguments() {
        let logger = InstanceLogger::new();
        let name = CString::new("inst").unwrap();
        let category = CString::new("logAll").unwrap();
        let format = CString::new("%s %d %g %%").unwrap();
        let word = CString::new("word").unwrap();
        // SAFETY: a well-formed printf call with matching arguments.
        unsafe {
            (logger.callback())(
                logger.component_environment(),
                name.as_ptr(),
                fmi2Error,
                category.as_ptr(),
                format.as_ptr(),
                word.as_ptr(),
                42 as c_int,
                0.25f64,
            );
        }
        assert_eq!(logger.last_error(), "word 42 0.25 %");
    }

    #[test]
    fn a_long_message_is_cut_and_says_so() {
        let logger = InstanceLogger::new();
        let name = CString::new("inst").unwrap();
        let format = CString::new("%s!").unwrap();
        let long = CString::new("x".repeat(2 * LOG_CAPACITY)).unwrap();
        // SAFETY: as above.
        unsafe {
            (logger.callback())(
                logger.component_environment(),
                name.as_ptr(),
                fmi2Fatal,
                std::ptr::null(),
                format.as_ptr(),
                long.as_ptr(),
            );
        }
        let message = logger.last_error();
        let shown = "x".repeat(LOG_CAPACITY - 1);
        assert_eq!(
            message,
            format!(
                "{shown} [truncated: {} of {} bytes shown]",
                LOG_CAPACITY - 1,
                2 * LOG_CAPACITY + 1
            )
        );
    }

    #[test]
    fn a_null_environment_or_message_is_ignored_safely() {
        let logger = InstanceLogger::new();
        // SAFETY: the shim accepts null pointers for the environment and every string.
        unsafe {
            (logger.callback())(
                std::ptr::null_mut(),
                std::ptr::null(),
                fmi2Error,
                std::ptr::null(),
                std::ptr::null(),
            );
            (logger.callback())(
                logger.component_environment(),
                std::ptr::null(),
                fmi2Error,
                std::ptr::null(),
                std::ptr::null(),
            );
        }
        assert_eq!(logger.last_error(), "");
    }
}
