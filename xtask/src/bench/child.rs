//! Running a benchmarked program as a child: its exit status, peak memory and wall time.

use anyhow::{Context as _, Result, bail};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What one child run cost.
pub struct ChildRun {
    /// CLOCK_MONOTONIC (ns) just before the spawn: the child's process start.
    pub spawned_monotonic_ns: u64,
    /// Spawn to exit.
    pub wall: Duration,
    /// Peak resident set of the child (bytes; getrusage's ru_maxrss of that child).
    pub max_rss_bytes: u64,
    pub exit_code: Option<i32>,
    pub stdout: String,
}

/// CLOCK_MONOTONIC in ns, the clock `orchestrator run --timings` reports its first step on.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec; CLOCK_MONOTONIC exists on every Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Runs `command` to its end (stdout captured, stderr inherited). wait4 on the child's pid
/// gives its own rusage, so the peak memory is that run's, not the largest of all children.
pub fn run(mut command: Command) -> Result<ChildRun> {
    use std::io::Read;
    command.stdout(Stdio::piped()).stdin(Stdio::null());
    let spawned_monotonic_ns = monotonic_ns();
    let started = Instant::now();
    let mut child = command
        .spawn()
        .with_context(|| format!("cannot start {command:?}"))?;
    let mut stdout = String::new();
    if let Some(mut out) = child.stdout.take() {
        out.read_to_string(&mut stdout)
            .context("reading the child's output")?;
    }
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: an all-zero rusage is a valid value to be overwritten.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our un-reaped child; wait4 writes status and usage.
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = started.elapsed();
    if reaped != pid {
        bail!(
            "wait4 on {command:?} failed: {}",
            std::io::Error::last_os_error()
        );
    }
    // std's Child must not wait again: the pid is reaped. Forget it (it holds no resources
    // beyond the pipes already taken).
    std::mem::forget(child);
    let exit_code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    Ok(ChildRun {
        spawned_monotonic_ns,
        wall,
        // Linux reports ru_maxrss in KiB.
        max_rss_bytes: usage.ru_maxrss.max(0) as u64 * 1024,
        exit_code,
        stdout,
    })
}
