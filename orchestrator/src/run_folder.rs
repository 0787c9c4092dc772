//! Where a run's outputs go, so that a killed, failed or interrupted run can never pass for a
//! finished one nor destroy the last finished run's results.
//!
//! A run writes into a staging folder beside its output folder, `.<name>.running-<pid>`, and
//! publishes it at the end with `run.json` (status, exit code, times, message):
//! - a run that finished (or that a component ended, stopped short of its task: exit 5) replaces
//!   the output folder as a whole, so no plot or view of an earlier run stays beside it;
//! - a run that failed or was interrupted goes to the output folder only when that holds no
//!   finished run; otherwise to `<name>.failed`, and the output folder keeps the last finished
//!   run;
//! - a run whose process ended without publishing is published with status `killed` and the
//!   rows it had written: from the exit handler when an FMU called exit() (like a failed run);
//!   after a crash, SIGKILL or power loss, by the next run into the same place (its process is
//!   gone), to `<name>.failed`, since that run is about to write `<name>`; a staging folder
//!   without rows is removed.
//!
//! An output folder that holds files of its own (no `run.json`: the user's folder, or results of
//! a version before run records) is never removed: the run's files are moved into it, each
//! replacing the file of its name.

use serde::Serialize;
use std::path::{Path, PathBuf};

/// The run record's file name in a published folder.
pub const RUN_RECORD: &str = "run.json";

/// How a run ended, as `run.json` says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// To the stop time, or ended by a component that finished its task.
    Finished,
    /// Ended by a component that stopped short of its task (exit 5): results are complete.
    Stopped,
    /// An FMU failed or the results could not be written: results up to the failure.
    Failed,
    /// Stopped by a signal: results up to the last complete row.
    Interrupted,
    /// The process ended without publishing (exit() in an FMU, a crash, SIGKILL): the rows it
    /// had written, the last one possibly cut.
    Killed,
}

impl RunStatus {
    fn complete(self) -> bool {
        matches!(self, RunStatus::Finished | RunStatus::Stopped)
    }
}

/// What `run.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    pub status: RunStatus,
    pub exit_code: i32,
    /// The input the run read (as given).
    pub input: String,
    /// Simulated time reached (s) and steps taken.
    pub simulated_s: f64,
    pub steps: u64,
    /// Seconds since the Unix epoch at the start and at the end of the run.
    pub started_unix_s: f64,
    pub ended_unix_s: f64,
    /// The end line or the error, in words.
    pub message: String,
    pub orchestrator_version: &'static str,
    /// The folder holds this run alone (it was placed whole, so the next run may replace it
    /// whole); false when the run's files were moved into a folder with files of its own.
    pub folder_owned: bool,
}

/// Seconds since the Unix epoch, now.
pub fn unix_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A run's staging folder.
#[derive(Debug)]
pub struct Staging {
    /// The output folder the run was asked for.
    out: PathBuf,
    staging: PathBuf,
}

/// The staging folder of the run in progress and its output folder, for the exit handler
/// ([`publish_after_exit`]).
static IN_PROGRESS: std::sync::Mutex<Option<(PathBuf, PathBuf)>> = std::sync::Mutex::new(None);

/// Where a run that did not end complete goes: `out`, unless that holds a complete run, then
/// `<name>.failed` beside it.
fn failure_target(out: &Path) -> Result<PathBuf, String> {
    Ok(if holds_complete_run(out) {
        parent_of(out).join(format!("{}.failed", name_of(out)?))
    } else {
        out.to_path_buf()
    })
}

/// Publishes a staging folder whose run ended without publishing, as `killed` (or removes it
/// when it holds no rows): at `target`.
fn publish_orphan(
    staging: &Path,
    target: &Path,
    message: &str,
    exit_code: i32,
) -> Result<PathBuf, String> {
    if !staging.join("results.csv").is_file() {
        let _ = std::fs::remove_dir_all(staging);
        return Ok(staging.to_path_buf());
    }
    let now = unix_now_s();
    let record = RunRecord {
        status: RunStatus::Killed,
        exit_code,
        input: String::new(),
        simulated_s: f64::NAN,
        steps: 0,
        started_unix_s: f64::NAN,
        ended_unix_s: now,
        message: message.to_string(),
        orchestrator_version: env!("CARGO_PKG_VERSION"),
        folder_owned: false,
    };
    publish_to(staging, target, &record)
}

/// Called by the exit handler when an FMU calls exit() during a run: the run's rows are
/// published as a killed run (nothing happens when no run is in progress or the state is busy).
pub fn publish_after_exit(exit_code: i32) {
    let Ok(guard) = IN_PROGRESS.try_lock() else {
        return;
    };
    if let Some((staging, out)) = guard.as_ref()
        && let Ok(target) = failure_target(out)
    {
        let _ = publish_orphan(
            staging,
            &target,
            "an FMU ended the process (exit() called during the run); the rows written until then",
            exit_code,
        );
    }
}

fn name_of(out: &Path) -> Result<String, String> {
    out.file_name()
        .and_then(|n| n.to_str())
        .map(str::to_owned)
        .ok_or_else(|| {
            format!(
                "{}: an output folder needs a name (not '.', '..' or '/')",
                out.display()
            )
        })
}

fn parent_of(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether process `pid` is alive (kill(pid, 0) succeeds or is refused for permission).
fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 checks for the process without sending anything.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

impl Staging {
    /// Creates `.<name>.running-<pid>` beside `out` (its parent created if needed), removing
    /// the staging folders of runs into `out` whose process is gone.
    pub fn create(out: &Path) -> Result<Staging, String> {
        let out = std::path::absolute(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let name = name_of(&out)?;
        let parent = parent_of(&out);
        std::fs::create_dir_all(&parent)
            .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        let prefix = format!(".{name}.running-");
        if let Ok(entries) = std::fs::read_dir(&parent) {
            for e in entries.flatten() {
                let file = e.file_name();
                let Some(pid) = file
                    .to_str()
                    .and_then(|f| f.strip_prefix(&prefix))
                    .and_then(|p| p.parse::<i32>().ok())
                else {
                    continue;
                };
                if !alive(pid) {
                    // Beside `out`, which this run is about to write: its rows stay.
                    publish_orphan(
                        &e.path(),
                        &parent.join(format!("{name}.failed")),
                        &format!(
                            "the run's process ({pid}) ended without publishing its outputs (killed, crashed or out of power); the rows it had written, the last one possibly cut"
                        ),
                        -1,
                    )?;
                }
            }
        }
        let staging = parent.join(format!("{prefix}{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging)
                .map_err(|e| format!("cannot remove {}: {e}", staging.display()))?;
        }
        std::fs::create_dir(&staging)
            .map_err(|e| format!("cannot create {}: {e}", staging.display()))?;
        if let Ok(mut g) = IN_PROGRESS.lock() {
            *g = Some((staging.clone(), out.clone()));
        }
        Ok(Staging { out, staging })
    }

    /// Removes the staging folder: the run wrote nothing worth keeping (it failed before its
    /// first row could be written).
    pub fn discard(self) {
        forget_in_progress();
        let _ = std::fs::remove_dir_all(&self.staging);
    }

    /// The folder the run writes into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Writes `run.json` and moves the outputs where they belong (see the module's doc);
    /// returns the folder they are in now.
    pub fn publish(self, record: &RunRecord) -> Result<PathBuf, String> {
        forget_in_progress();
        let target = if record.status.complete() {
            self.out.clone()
        } else {
            failure_target(&self.out)?
        };
        publish_to(&self.staging, &target, record)
    }
}

fn forget_in_progress() {
    if let Ok(mut g) = IN_PROGRESS.lock() {
        *g = None;
    }
}

/// Writes the record into `staging` and places it at `target`.
fn publish_to(staging: &Path, target: &Path, record: &RunRecord) -> Result<PathBuf, String> {
    let whole = replaceable(target);
    let record = RunRecord {
        folder_owned: whole,
        ..record.clone()
    };
    let text = serde_json::to_string_pretty(&record).map_err(|e| e.to_string())?;
    let record_path = staging.join(RUN_RECORD);
    std::fs::write(&record_path, text + "\n")
        .map_err(|e| format!("cannot write {}: {e}", record_path.display()))?;
    if whole {
        replace(staging, target)?;
    } else {
        merge(staging, target)?;
    }
    Ok(target.to_path_buf())
}

/// Whether `dir` may be replaced as a whole: absent, empty, or placed whole by a run.
fn replaceable(dir: &Path) -> bool {
    if !dir.exists() {
        return true;
    }
    if std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_none()) {
        return true;
    }
    std::fs::read_to_string(dir.join(RUN_RECORD))
        .is_ok_and(|t| t.contains("\"folder_owned\": true"))
}

/// Whether `dir` holds a run that ended complete (its record says so), or results of an
/// earlier version without a record.
fn holds_complete_run(dir: &Path) -> bool {
    match std::fs::read_to_string(dir.join(RUN_RECORD)) {
        Ok(text) => {
            text.contains("\"status\": \"finished\"") || text.contains("\"status\": \"stopped\"")
        }
        Err(_) => dir.join("results.csv").is_file(),
    }
}

/// Moves the staged folder to `target`, replacing what is there.
fn replace(staging: &Path, target: &Path) -> Result<(), String> {
    let old = if target.exists() {
        let old =
            target.with_file_name(format!(".{}.old-{}", name_of(target)?, std::process::id()));
        let _ = std::fs::remove_dir_all(&old);
        std::fs::rename(target, &old)
            .map_err(|e| format!("cannot move {} aside: {e}", target.display()))?;
        Some(old)
    } else {
        None
    };
    std::fs::rename(staging, target).map_err(|e| {
        format!(
            "cannot move {} to {}: {e}",
            staging.display(),
            target.display()
        )
    })?;
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}

/// Moves each staged file into `target`, a folder with files of its own, replacing the file of
/// its name.
fn merge(staging: &Path, target: &Path) -> Result<(), String> {
    for e in std::fs::read_dir(staging)
        .map_err(|e| format!("cannot read {}: {e}", staging.display()))?
        .flatten()
    {
        let to = target.join(e.file_name());
        if to.is_dir() {
            std::fs::remove_dir_all(&to)
                .map_err(|err| format!("cannot replace {}: {err}", to.display()))?;
        }
        std::fs::rename(e.path(), &to).map_err(|err| {
            format!(
                "cannot move {} to {}: {err}",
                e.path().display(),
                to.display()
            )
        })?;
    }
    std::fs::remove_dir(staging).map_err(|e| format!("cannot remove {}: {e}", staging.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(status: RunStatus) -> RunRecord {
        RunRecord {
            status,
            exit_code: match status {
                RunStatus::Finished => 0,
                RunStatus::Stopped => 5,
                RunStatus::Failed => 4,
                RunStatus::Interrupted => 130,
                RunStatus::Killed => -1,
            },
            input: "x".into(),
            simulated_s: 1.0,
            steps: 1000,
            started_unix_s: 0.0,
            ended_unix_s: 1.0,
            message: String::new(),
            orchestrator_version: "test",
            folder_owned: false,
        }
    }

    fn run(out: &Path, status: RunStatus, files: &[(&str, &str)]) -> PathBuf {
        let s = Staging::create(out).unwrap();
        for (name, text) in files {
            std::fs::write(s.path().join(name), text).unwrap();
        }
        s.publish(&record(status)).unwrap()
    }

    #[test]
    fn a_finished_run_replaces_the_last_one_whole_and_a_failed_one_never_does() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("results");
        let at = run(
            &out,
            RunStatus::Finished,
            &[("results.csv", "good"), ("old_plot.png", "p")],
        );
        assert_eq!(at, out);
        // A second finished run: the first one's plot is gone with it.
        run(&out, RunStatus::Finished, &[("results.csv", "good2")]);
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "good2"
        );
        assert!(!out.join("old_plot.png").exists());
        // A failed run beside a finished one goes to results.failed; the good results stay.
        let at = run(&out, RunStatus::Failed, &[("results.csv", "header only")]);
        assert_eq!(at, dir.path().join("results.failed"));
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "good2"
        );
        let failed = std::fs::read_to_string(at.join(RUN_RECORD)).unwrap();
        assert!(
            failed.contains("\"status\": \"failed\"") && failed.contains("\"exit_code\": 4"),
            "{failed}"
        );
        // Interrupted likewise; a stopped run (exit 5) is complete and replaces.
        assert_eq!(
            run(&out, RunStatus::Interrupted, &[]),
            dir.path().join("results.failed")
        );
        assert_eq!(run(&out, RunStatus::Stopped, &[("results.csv", "s")]), out);
        // Into an empty place, a failed run is the only result there is: it goes to `out`.
        let fresh = dir.path().join("fresh");
        assert_eq!(
            run(&fresh, RunStatus::Failed, &[("results.csv", "f")]),
            fresh
        );
        // ... and the next finished run replaces it.
        assert_eq!(
            run(&fresh, RunStatus::Finished, &[("results.csv", "ok")]),
            fresh
        );
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert!(
            names.iter().all(|n| !n.to_string_lossy().starts_with('.')),
            "no staging left: {names:?}"
        );
    }

    #[test]
    fn a_killed_runs_staging_is_removed_by_the_next_run_and_a_users_folder_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("results");
        // A staging folder of a process that no longer exists (pid far above pid_max).
        let dead = dir.path().join(".results.running-2147483000");
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dead.join("results.csv"), "cut mid-r").unwrap();
        let empty_dead = dir.path().join(".results.running-2147483001");
        std::fs::create_dir(&empty_dead).unwrap();
        run(&out, RunStatus::Finished, &[("results.csv", "ok")]);
        assert!(!dead.exists() && !empty_dead.exists());
        // The killed run's rows are kept beside the new run's, in results.failed.
        let failed = dir.path().join("results.failed");
        assert_eq!(
            std::fs::read_to_string(failed.join("results.csv")).unwrap(),
            "cut mid-r"
        );
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dead.join("results.csv"), "cut again").unwrap();
        run(&out, RunStatus::Finished, &[("results.csv", "ok2")]);
        assert_eq!(
            std::fs::read_to_string(failed.join("results.csv")).unwrap(),
            "cut again"
        );
        let record = std::fs::read_to_string(failed.join(RUN_RECORD)).unwrap();
        assert!(record.contains("\"status\": \"killed\""), "{record}");
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "ok2"
        );
        // A folder of the user's own: nothing of theirs is removed, our files land in it.
        let mine = dir.path().join("mine");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("notes.txt"), "keep").unwrap();
        assert_eq!(
            run(&mine, RunStatus::Finished, &[("results.csv", "ok")]),
            mine
        );
        assert_eq!(
            std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
            "keep"
        );
        assert!(mine.join("results.csv").is_file() && mine.join(RUN_RECORD).is_file());
        // ... and the next run there too (the record says the folder is not the run's alone).
        run(&mine, RunStatus::Finished, &[("results.csv", "ok2")]);
        assert_eq!(
            std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
            "keep"
        );
        assert_eq!(
            std::fs::read_to_string(mine.join("results.csv")).unwrap(),
            "ok2"
        );
    }
}
