//! Interrupted runs: SIGINT, SIGTERM and SIGHUP stop a run between two recorded rows (so the CSV
//! ends with complete rows and the temporary folders are removed as the run unwinds), and an FMU
//! that calls `exit()` during a run cannot make it look successful.
//!
//! The handlers only store the signal number; the results writer checks it before each row.
//! A second signal while the first is being handled ends the process at once (the default
//! action), for a run stuck inside an FMU call.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Exit code when an FMU called `exit()` during a run (see [`crate::exit_code`]).
pub const EXIT_DURING_RUN: i32 = crate::exit_code::SIMULATION;

static RECEIVED: AtomicI32 = AtomicI32::new(0);
static RUNNING: AtomicBool = AtomicBool::new(false);

const SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

extern "C" fn on_signal(signal: libc::c_int) {
    if RECEIVED
        .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        // A second signal: give up at once with the default action.
        // SAFETY: signal() and raise() are async-signal-safe.
        unsafe {
            libc::signal(signal, libc::SIG_DFL);
            libc::raise(signal);
        }
    }
}

extern "C" fn at_exit() {
    if RUNNING.load(Ordering::SeqCst) {
        const MESSAGE: &[u8] =
            b"error: an FMU ended the process (exit() called during the run); the run failed\n";
        // exit() runs this in the calling thread's normal context (not a signal handler): the
        // rows written so far are published as a killed run before the process ends.
        crate::run_folder::publish_after_exit(EXIT_DURING_RUN);
        // SAFETY: write() and _exit() are async-signal-safe.
        unsafe {
            libc::write(2, MESSAGE.as_ptr().cast(), MESSAGE.len());
            libc::_exit(EXIT_DURING_RUN);
        }
    }
}

/// Installs the handlers (once per process; the binary calls it, library users may).
pub fn install() {
    // SAFETY: the handler only touches atomics and async-signal-safe calls.
    unsafe {
        for s in SIGNALS {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            action.sa_flags = libc::SA_RESTART;
            libc::sigaction(s, &action, std::ptr::null_mut());
        }
        libc::atexit(at_exit);
    }
}

/// The signal received, if any (0: none).
pub fn received() -> i32 {
    RECEIVED.load(Ordering::Relaxed)
}

/// The name of a signal this module handles.
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// While alive, a call of `exit()` (by an FMU) ends the process with [`EXIT_DURING_RUN`]
/// and a message instead of the FMU's status.
pub struct RunGuard(());

impl RunGuard {
    pub fn new() -> Self {
        RUNNING.store(true, Ordering::SeqCst);
        RunGuard(())
    }
}

impl Default for RunGuard {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for RunGuard {
    fn drop(&mut self) {
        RUNNING.store(false, Ordering::SeqCst);
    }
}
