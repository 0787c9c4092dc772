//! The orchestrator's log: messages to stderr, filtered by a global verbosity.

use std::sync::atomic::{AtomicU8, Ordering};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Error = 0,
    Warning = 1,
    Info = 2,
    Debug = 3,
}

static VERBOSITY: AtomicU8 = AtomicU8::new(Level::Warning as u8);

/// Shows messages up to and including `level`.
pub fn set_verbosity(level: Level) {
    VERBOSITY.store(level as u8, Ordering::Relaxed);
}

pub fn enabled(level: Level) -> bool {
    level as u8 <= VERBOSITY.load(Ordering::Relaxed)
}

pub fn emit(level: Level, message: &str) {
    if enabled(level) {
        let tag = match level {
            Level::Error => "error",
            Level::Warning => "warning",
            Level::Info => "info",
            Level::Debug => "debug",
        };
        eprintln!("{tag}: {message}");
    }
}

pub fn warn(message: &str) {
    emit(Level::Warning, message);
}

pub fn info(message: &str) {
    emit(Level::Info, message);
}
