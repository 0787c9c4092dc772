//! Log messages through the importer's `fmi2CallbackLogger`, filtered by the categories the
//! importer enabled with fmi2SetDebugLogging.
//!
//! Policy: messages with status Warning, Error or Fatal are always sent (an importer must learn
//! why a call failed); status-OK debug messages only when debug logging is on and their
//! category (or `logAll`) is enabled. A message that is filtered out is never formatted, so
//! the per-step paths allocate nothing.

use std::ffi::CString;
use std::fmt;

use crate::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// Categories the layer itself logs under; every modelDescription must declare them.
pub const CATEGORY_EVENTS: &str = "logEvents";
pub const CATEGORY_STATUS_WARNING: &str = "logStatusWarning";
pub const CATEGORY_STATUS_ERROR: &str = "logStatusError";
pub const CATEGORY_STATUS_FATAL: &str = "logStatusFatal";
pub const CATEGORY_ALL: &str = "logAll";
/// The categories a modelDescription must list in `<LogCategories>`.
pub const REQUIRED_CATEGORIES: &[&str] = &[
    CATEGORY_EVENTS,
    CATEGORY_STATUS_WARNING,
    CATEGORY_STATUS_ERROR,
    CATEGORY_STATUS_FATAL,
    CATEGORY_ALL,
];

/// The text of a message as `fmi2CallbackLogger` receives it (FMI 2.0 §2.1.5): the logger is
/// printf-like, the message being the format, so a literal '%' is written "%%"; and '#' is
/// reserved for variable references (`#r12#` is the name of Real variable 12), so a literal '#'
/// is written "##". A NUL (which would end the C string early) becomes a space. The layer writes
/// no variable references: every '#' of every message of every block is literal.
pub fn escape_message(text: &str) -> String {
    let extra = text.bytes().filter(|&b| b == b'%' || b == b'#').count();
    let mut out = String::with_capacity(text.len() + extra);
    for c in text.chars() {
        match c {
            '%' => out.push_str("%%"),
            '#' => out.push_str("##"),
            '\0' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// The logger handle of one instance (block code gets it as `ctx.log`).
pub struct Logger {
    callback: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    debug_logging: bool,
    /// Indices into `categories` enabled for debug messages (all when `None`).
    enabled: Option<Vec<usize>>,
    categories: &'static [&'static str],
}

impl Logger {
    pub(crate) fn new(
        callback: Option<fmi2CallbackLogger>,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        debug_logging: bool,
        categories: &'static [&'static str],
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name: CString::new(instance_name.replace('\0', "")).unwrap_or_default(),
            debug_logging,
            enabled: None,
            categories,
        }
    }

    /// A logger without an importer callback: every message is dropped unformatted. For a Rust
    /// program that drives an [`Instance`](crate::instance::Instance) directly (no C
    /// importer), which learns of a failure from the returned status alone.
    pub fn without_callback(instance_name: &str, categories: &'static [&'static str]) -> Self {
        Self::new(None, std::ptr::null_mut(), instance_name, false, categories)
    }

    /// fmi2SetDebugLogging: `None` categories = all. Unknown names are refused (the error
    /// names the first one) and leave the settings unchanged.
    pub(crate) fn configure(&mut self, on: bool, names: Option<&[&str]>) -> Result<(), String> {
        let enabled = match names {
            None => None,
            Some(names) => {
                let mut indices = Vec::with_capacity(names.len());
                for name in names {
                    match self.categories.iter().position(|c| c == name) {
                        Some(i) => indices.push(i),
                        None => {
                            return Err(format!(
                                "unknown log category '{name}' (known: {})",
                                self.categories.join(", ")
                            ));
                        }
                    }
                }
                Some(indices)
            }
        };
        self.debug_logging = on;
        if on {
            self.enabled = enabled;
        }
        Ok(())
    }

    fn wants(&self, status: fmi2Status, category: &str) -> bool {
        if self.callback.is_none() {
            return false;
        }
        if status >= fmi2Status::fmi2Warning {
            return true;
        }
        if !self.debug_logging {
            return false;
        }
        match &self.enabled {
            None => true,
            Some(indices) => indices.iter().any(|&i| {
                let enabled = self.categories[i];
                enabled == category || enabled == CATEGORY_ALL
            }),
        }
    }

    /// Sends one message (formatted only if it passes the filter).
    pub fn log(&self, status: fmi2Status, category: &str, message: fmt::Arguments<'_>) {
        if !self.wants(status, category) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let text = CString::new(escape_message(&fmt::format(message))).unwrap_or_default();
        let category = CString::new(category.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer gave this callback and environment in fmi2Instantiate and keeps
        // them valid for the instance's lifetime (FMI 2.0 §2.1.5); all strings are NUL-ended.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                text.as_ptr(),
            );
        }
    }

    /// A warning from block code (e.g. an input repaired), category logStatusWarning.
    pub fn warning(&self, message: fmt::Arguments<'_>) {
        self.log(fmi2Status::fmi2Warning, CATEGORY_STATUS_WARNING, message);
    }

    /// An error (status Error, category logStatusError); the failing call returns fmi2Error.
    pub fn error(&self, message: fmt::Arguments<'_>) {
        self.log(fmi2Status::fmi2Error, CATEGORY_STATUS_ERROR, message);
    }

    /// A debug message (status OK, category logEvents), sent only with debug logging on.
    pub fn event(&self, message: fmt::Arguments<'_>) {
        self.log(fmi2Status::fmi2OK, CATEGORY_EVENTS, message);
    }

    /// Whether event messages would be sent (to skip building expensive ones).
    pub fn events_enabled(&self) -> bool {
        self.wants(fmi2Status::fmi2OK, CATEGORY_EVENTS)
    }
}

#[cfg(test)]
mod tests {
    use super::escape_message;

    #[test]
    fn percent_and_hash_are_doubled_and_nul_is_a_space() {
        assert_eq!(escape_message("plain text"), "plain text");
        assert_eq!(
            escape_message("line breaks as &#10; in 100% of .ssv files"),
            "line breaks as &##10; in 100%% of .ssv files"
        );
        assert_eq!(escape_message("link#2\0end"), "link##2 end");
        assert_eq!(escape_message("##"), "####");
        // Undoing the standard's escapes gives the text back.
        let text = "a # b % c #r12# d";
        let escaped = escape_message(text);
        assert_eq!(escaped.replace("##", "#").replace("%%", "%"), text);
        // No single '#' is left: every one is half of a "##" pair.
        assert!(!escaped.replace("##", "").contains('#'));
    }
}
