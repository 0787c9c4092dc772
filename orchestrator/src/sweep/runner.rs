//! One case as a separate `orchestrator run` process: a crashing FMU or one that is allowed only
//! once per process costs one row, not the sweep; and the same command runs a case on a Dask
//! worker. Its exit code and the last lines of its error output give the row's status.

use super::table::Status;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// Bytes of a run's error output kept for its row's message.
const STDERR_TAIL_BYTES: usize = 4096;

/// The `run` exit code of a scenario the controller stopped (orchestrator/README.md); any other
/// nonzero code is a failure.
pub const EXIT_STOPPED: i32 = 5;

/// What a case's process reported.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub status: Status,
    pub exit_code: Option<i32>,
    pub message: String,
    pub wall_time_s: f64,
}

/// Waits for the child; a signal the sweep receives meanwhile (SIGINT, SIGTERM, SIGHUP) is
/// passed on to it once, so the run stops with its complete rows kept (a `kill -INT` of the
/// sweep alone reaches no child otherwise, and the sweep would wait for every run to end).
fn wait_passing_signals(
    child: &mut std::process::Child,
) -> std::io::Result<std::process::ExitStatus> {
    let mut passed = false;
    loop {
        if let Some(status) = child.try_wait()? {
            return Ok(status);
        }
        let signal = crate::interrupt::received();
        if signal != 0 && !passed {
            passed = true;
            if let Ok(pid) = libc::pid_t::try_from(child.id()) {
                // SAFETY: kill(2) on our own child's pid, which is not reaped yet.
                unsafe {
                    libc::kill(pid, signal);
                }
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Runs `orchestrator run <args>` and waits for it.
pub fn run_case(orchestrator: &Path, args: &[String]) -> Outcome {
    let started = Instant::now();
    let child = Command::new(orchestrator)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            return Outcome {
                status: Status::Failed,
                exit_code: None,
                message: format!("cannot start {}: {e}", orchestrator.display()),
                wall_time_s: started.elapsed().as_secs_f64(),
            };
        }
    };
    // Read both streams to their end (so the child never blocks on a full pipe), keep the tails:
    // stdout carries the summary and the "run ended at ..." line, stderr warnings and errors.
    let stdout = child
        .stdout
        .take()
        .map(|out| std::thread::spawn(move || tail_of(out)));
    let stderr = child
        .stderr
        .take()
        .map(|err| std::thread::spawn(move || tail_of(err)));
    let status = wait_passing_signals(&mut child);
    let tail = stderr.and_then(|t| t.join().ok()).unwrap_or_default();
    let out_tail = stdout.and_then(|t| t.join().ok()).unwrap_or_default();
    let wall_time_s = started.elapsed().as_secs_f64();
    let out_text = String::from_utf8_lossy(&out_tail);
    let ended = out_text
        .lines()
        .find(|l| l.starts_with("run ended at"))
        .map(str::to_owned);
    let text = String::from_utf8_lossy(&tail);
    // The last meaningful lines: warnings and errors, without the progress bar's noise.
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let last = |n: usize| lines[lines.len().saturating_sub(n)..].join(" / ");
    match status {
        Ok(s) if s.success() => Outcome {
            status: Status::Ok,
            exit_code: Some(0),
            // A run no component ended ran to the stop time: say so, since a scenario that
            // never finished (a stalled controller) looks the same otherwise.
            message: ended
                .unwrap_or_else(|| "ran to the stop time (no component ended the run)".into()),
            wall_time_s,
        },
        Ok(s) => match s.code() {
            Some(EXIT_STOPPED) => Outcome {
                status: Status::Stopped,
                exit_code: Some(EXIT_STOPPED),
                message: ended.unwrap_or_else(|| last(2)),
                wall_time_s,
            },
            Some(code) => Outcome {
                status: Status::Failed,
                exit_code: Some(code),
                message: last(3),
                wall_time_s,
            },
            None => {
                use std::os::unix::process::ExitStatusExt;
                Outcome {
                    status: Status::Failed,
                    exit_code: None,
                    message: format!(
                        "the run was killed by signal {}{}",
                        s.signal().unwrap_or(0),
                        if lines.is_empty() {
                            String::new()
                        } else {
                            format!(": {}", last(2))
                        }
                    ),
                    wall_time_s,
                }
            }
        },
        Err(e) => Outcome {
            status: Status::Failed,
            exit_code: None,
            message: format!("waiting for the run: {e}"),
            wall_time_s,
        },
    }
}

/// The orchestrator binary a sweep starts for its runs: the one running now.
pub fn this_orchestrator() -> Result<PathBuf, String> {
    std::env::current_exe().map_err(|e| format!("cannot find the orchestrator binary: {e}"))
}

/// Everything a stream says, keeping the last [`STDERR_TAIL_BYTES`] or so.
fn tail_of(mut stream: impl Read) -> Vec<u8> {
    let mut tail: Vec<u8> = Vec::new();
    let mut buf = [0u8; 8192];
    while let Ok(n) = stream.read(&mut buf) {
        if n == 0 {
            break;
        }
        tail.extend_from_slice(&buf[..n]);
        if tail.len() > 2 * STDERR_TAIL_BYTES {
            tail.drain(..tail.len() - STDERR_TAIL_BYTES);
        }
    }
    tail
}
