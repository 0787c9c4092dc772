//! What a stored row stands for, so a resumed sweep reuses a row only when its run would give the
//! same result again:
//!
//! - the case key ([`CaseKey`]): the case's axis values as JSON, `[["name", value], ...]` sorted
//!   by name (strings escaped, so no value can be mistaken for a separator; numbers, booleans
//!   and strings stay distinct: `1`, `1.0` and `"1"` are three cases);
//! - the system fingerprint ([`system_fingerprint`]): SHA-256 over the content of the SSD, the
//!   `.ssv` files its bindings read, the FMU archives the run uses (after `--fmu-dir`), an `.ssp`
//!   archive as a whole, and any file a String binding names (a scenario file);
//! - the settings fingerprint (`Plan::settings_fingerprint`): SHA-256 over the `run` options
//!   that decide the result (stop, step, output interval, algorithm, every `--set`, the edited
//!   scenario text among them) and the content of any file a `--set` String value names;
//! - the metrics fingerprint ([`metric_defs`]): SHA-256 over the metric and derived
//!   definitions. When only this differs, the metrics are computed again from the case's
//!   stored results.csv (when it is still there and recorded every signal they read).
//!
//! Failed rows are never reused.

use super::hash::Sha256;
use super::spec::Sweep;
use crate::value::Value;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Identifies a case across runs: its axis values, canonically written as JSON.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(transparent)]
pub struct CaseKey(String);

#[cfg(test)]
thread_local! {
    /// Comparisons of two case keys on this thread (tests assert that resuming is linear).
    pub static KEY_COMPARISONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

impl PartialEq for CaseKey {
    fn eq(&self, other: &Self) -> bool {
        #[cfg(test)]
        KEY_COMPARISONS.with(|c| c.set(c.get() + 1));
        self.0 == other.0
    }
}

impl Eq for CaseKey {}

/// The text's hash, as `PartialEq` compares the text.
impl std::hash::Hash for CaseKey {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.hash(state);
    }
}

impl CaseKey {
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// A key as given on the command line (`sweep --case KEY`).
    pub fn from_text(text: &str) -> Self {
        CaseKey(text.to_owned())
    }

    /// The key of the values `(axis name, value)`.
    pub fn of<'a>(values: impl IntoIterator<Item = (&'a str, &'a toml::Value)>) -> Self {
        let mut pairs: Vec<(&str, serde_json::Value)> =
            values.into_iter().map(|(n, v)| (n, json_of(v))).collect();
        pairs.sort_by(|a, b| a.0.cmp(b.0));
        CaseKey(serde_json::to_string(&pairs).expect("JSON of strings and numbers"))
    }
}

impl std::fmt::Display for CaseKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// A value in the key: JSON numbers (shortest round-trip digits; a float keeps its `.0`),
/// strings and booleans; non-finite floats as `{"float": "inf"}` (JSON has no such number).
fn json_of(v: &toml::Value) -> serde_json::Value {
    match v {
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map(serde_json::Value::Number)
            .unwrap_or_else(|| serde_json::json!({ "float": format!("{f:?}") })),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::String(s) => s.clone().into(),
        other => serde_json::json!({ "toml": other.to_string() }),
    }
}

/// Why a case runs (again) instead of reusing its stored row, in the order they are checked
/// (the first that applies is the reason).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reason {
    /// No row stored for its key.
    New,
    /// The system's files (SSD, SSVs, FMUs, scenario file) differ from the stored run's.
    SystemChanged,
    /// The system's files could not be read to fingerprint them (the run says why).
    SystemUnreadable,
    /// The run settings (stop, step, algorithm, `--set` values, scenario edits) differ.
    SettingsChanged,
    /// The stored row failed: failures are always run again.
    FailedBefore,
    /// The metrics changed and the stored run's results.csv is gone.
    MetricsNoRun,
    /// The metrics changed and read signals the stored run did not record.
    MetricsNewSignals,
}

impl Reason {
    pub fn text(self) -> &'static str {
        match self {
            Reason::New => "new",
            Reason::FailedBefore => "re-run: failed before",
            Reason::SystemChanged => "re-run: system changed",
            Reason::SystemUnreadable => "re-run: system unreadable",
            Reason::SettingsChanged => "re-run: run settings changed",
            Reason::MetricsNoRun => "re-run: metrics changed, no stored run CSV",
            Reason::MetricsNewSignals => "re-run: metrics read signals the stored run lacks",
        }
    }
}

/// What decides a case's run, besides its values: see the module text.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub system: Result<String, String>,
    pub settings: Result<String, String>,
}

/// The file a String parameter value names, if it names one: a `file:` URI, an absolute path or
/// a path relative to `base` that is an existing regular file. TOML text (a line break or a
/// `=`) and long texts name none.
pub fn named_file(value: &str, base: &Path) -> Option<PathBuf> {
    if value.len() > 4096 || value.contains('\n') || value.contains('=') || value.trim().is_empty()
    {
        return None;
    }
    let path = if let Some(rest) = value.strip_prefix("file://") {
        PathBuf::from(rest)
    } else if let Some(rest) = value.strip_prefix("file:") {
        PathBuf::from(rest)
    } else if Path::new(value).is_absolute() {
        PathBuf::from(value)
    } else {
        base.join(value)
    };
    path.is_file().then_some(path)
}

/// The folder relative paths of a system are read from: the folder itself, or an SSD's folder.
pub fn system_base(system: &Path) -> PathBuf {
    if system.is_dir() {
        system.to_path_buf()
    } else {
        system.parent().map(Path::to_path_buf).unwrap_or_default()
    }
}

/// An FMU where `run --fmu-dir` finds it: at its source, else by file name in the folders.
fn fmu_file(source: &Path, fmu_dirs: &[PathBuf]) -> PathBuf {
    if source.exists() {
        return source.to_path_buf();
    }
    source
        .file_name()
        .and_then(|name| fmu_dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()))
        .unwrap_or_else(|| source.to_path_buf())
}

/// The content hash of a system (module text): the files a run of it reads, not their paths.
pub fn system_fingerprint(system: &Path, fmu_dirs: &[PathBuf]) -> Result<String, String> {
    let mut h = Sha256::new();
    h.item("format", b"sweep-system-1");
    let is_ssp = system
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"));
    if is_ssp {
        // The archive holds the SSD, its SSVs and usually the FMUs: all of it counts.
        h.file("ssp", system)?;
    }
    let opened = crate::ssp::open(system).map_err(|e| e.to_string())?;
    let s = &opened.structure;
    let bindings = s
        .system_bindings
        .iter()
        .chain(&s.parameter_values)
        .chain(s.components.iter().flat_map(|c| &c.bindings));
    if !is_ssp {
        h.file("ssd", &s.ssd_file)?;
        let mut ssvs: Vec<&Path> = Vec::new();
        for b in bindings.clone() {
            let f = b.location.file.as_path();
            if f != s.ssd_file && !ssvs.contains(&f) {
                ssvs.push(f);
            }
        }
        for f in ssvs {
            h.file("ssv", f)?;
        }
    }
    let mut fmus: Vec<PathBuf> = Vec::new();
    for c in &s.components {
        let f = fmu_file(&c.fmu_path, fmu_dirs);
        h.item("component", c.name.as_bytes());
        h.item("fmu", f.file_name().unwrap_or_default().as_encoded_bytes());
        if !fmus.contains(&f) {
            h.file("fmu content", &f)?;
            fmus.push(f);
        }
    }
    let base = s.ssd_file.parent().unwrap_or(Path::new("."));
    for b in bindings {
        if let Value::String(v) = &b.value
            && let Some(f) = named_file(v, base)
        {
            h.item("named by", b.name.as_bytes());
            h.file("named file", &f)?;
        }
    }
    Ok(h.hex())
}

/// The hash of the metric and derived definitions (their order and every field).
pub fn metric_defs(sweep: &Sweep) -> String {
    let metrics: Vec<&super::spec::MetricSpec> = sweep.metrics.iter().map(|(m, _, _)| m).collect();
    let text = serde_json::to_string(&(metrics, &sweep.spec.derived)).expect("JSON of the specs");
    let mut h = Sha256::new();
    h.item("format", b"sweep-metrics-1");
    h.item("definitions", text.as_bytes());
    h.hex()
}

/// The marker a run's folder keeps (`case.json`): which case and inputs its results.csv is of,
/// so metrics are computed again only from the run they belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMarker {
    pub key: CaseKey,
    pub system: String,
    pub settings: String,
}

pub const MARKER_FILE: &str = "case.json";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_json_sorted_by_name_and_typed() {
        let (a, b) = (toml::Value::Float(0.5), toml::Value::String("x".into()));
        let k = CaseKey::of([("speed", &a), ("robot", &b)]);
        assert_eq!(k.as_str(), r#"[["robot","x"],["speed",0.5]]"#);
        let one = |v: toml::Value| CaseKey::of([("n", &v)]).as_str().to_owned();
        let all = [
            one(toml::Value::Integer(1)),
            one(toml::Value::Float(1.0)),
            one(toml::Value::String("1".into())),
            one(toml::Value::Float(f64::INFINITY)),
            one(toml::Value::String("inf".into())),
        ];
        for (i, x) in all.iter().enumerate() {
            for y in &all[i + 1..] {
                assert_ne!(x, y);
            }
        }
        assert_eq!(all[1], r#"[["n",1.0]]"#);
    }

    #[test]
    fn named_files_only_for_existing_files() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.toml"), "a = 1").unwrap();
        assert_eq!(
            named_file("s.toml", dir.path()),
            Some(dir.path().join("s.toml"))
        );
        assert_eq!(named_file("panda", dir.path()), None);
        assert_eq!(named_file("a = 1", dir.path()), None);
        assert_eq!(named_file(".", dir.path()), None, "a folder");
    }
}
