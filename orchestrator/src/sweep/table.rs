//! The sweep's results. Working state, in `<out>/work/` (never committed: the folder holds a
//! `.gitignore` of `*`): `rows.jsonl`, one JSON object per finished run, appended as runs finish
//! (an interrupted sweep loses nothing; a resumed one reuses what is still valid, see `key`),
//! and `runs/<case>/`, each run's folder. The results, in `<out>/`: the table written from the
//! rows of the current cases, `sweep.csv` and `sweep.md`, a row per case in case order.

use super::key::CaseKey;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// Most bytes of one stored row (a bound on what a damaged rows.jsonl can make us read).
const MAX_ROW_BYTES: usize = 1 << 20;

/// The working folder inside the output folder.
pub const WORK_DIR: &str = "work";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Ran to its end (exit 0).
    Ok,
    /// The controller stopped the scenario (its deviation policy): a result, not a failure.
    Stopped,
    /// The run failed (input error, FMU error, crash); `message` says why.
    Failed,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Stopped => "stopped",
            Status::Failed => "failed",
        }
    }
}

/// One finished run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The case's key: its axis values as JSON (`key::CaseKey`).
    pub key: CaseKey,
    pub index: usize,
    /// Axis name -> value as written to `--set` / the scenario (readable beside the key).
    pub values: BTreeMap<String, String>,
    pub status: Status,
    pub exit_code: Option<i32>,
    /// Why a run failed or stopped, or why a metric has no value ("" when there is nothing to say).
    pub message: String,
    pub wall_time_s: f64,
    /// Metric name -> value (None: not computable, see `message`).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// The fingerprints of what decided the run (`key`): the system's files, the run settings,
    /// the metric definitions. Empty in rows of older versions (never reused).
    #[serde(default)]
    pub system: String,
    #[serde(default)]
    pub settings: String,
    #[serde(default)]
    pub metric_defs: String,
    /// The signal patterns the run recorded (empty: every output).
    #[serde(default)]
    pub signals: Vec<String>,
    /// What the run itself said (`message` without the metrics' problems).
    #[serde(default)]
    pub run_message: String,
    /// The run's folder, relative to the work folder, when the run was kept there (not for a
    /// run in a `--run-dir` elsewhere, e.g. a Dask worker's temporary folder).
    #[serde(default)]
    pub run_dir: Option<String>,
}

/// `<out>/work/`, created with a `.gitignore` that keeps it out of version control.
pub fn work_dir(out: &Path) -> PathBuf {
    out.join(WORK_DIR)
}

pub fn create_work_dir(out: &Path) -> Result<PathBuf, String> {
    let work = work_dir(out);
    std::fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let ignore = work.join(".gitignore");
    if !ignore.exists() {
        std::fs::write(
            &ignore,
            "# The sweep's working state (stored rows, run folders): not results to commit.\n*\n",
        )
        .map_err(|e| format!("{}: {e}", ignore.display()))?;
    }
    Ok(work)
}

pub fn rows_file(out: &Path) -> PathBuf {
    work_dir(out).join("rows.jsonl")
}

/// The rows stored so far, by key (the last one of a key wins), read in one pass. A line cut by
/// an interruption is skipped with a warning; its case runs again.
pub fn load(out: &Path) -> Result<HashMap<CaseKey, Row>, String> {
    let path = rows_file(out);
    let file = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(HashMap::new()),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let mut rows: HashMap<CaseKey, Row> = HashMap::new();
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    let mut number = 0;
    loop {
        line.clear();
        let n = std::io::Read::take(&mut reader, MAX_ROW_BYTES as u64 + 1)
            .read_line(&mut line)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if n == 0 {
            break;
        }
        number += 1;
        if n > MAX_ROW_BYTES {
            return Err(format!(
                "{}:{number}: a row longer than the limit of {MAX_ROW_BYTES} bytes",
                path.display()
            ));
        }
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Row>(&line) {
            Ok(row) => {
                rows.insert(row.key.clone(), row);
            }
            Err(e) => crate::log::warn(&format!(
                "{}:{number}: skipped an unreadable row ({e}); its run is done again",
                path.display()
            )),
        }
    }
    Ok(rows)
}

/// Appends one row and flushes it to disk.
pub fn append(out: &Path, row: &Row) -> Result<(), String> {
    let path = rows_file(out);
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let mut text = serde_json::to_string(row).map_err(|e| e.to_string())?;
    text.push('\n');
    file.write_all(text.as_bytes())
        .and_then(|_| file.sync_data())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A metric as the tables write it: the shortest text that reads back the same number.
fn number(v: Option<f64>) -> String {
    match v {
        Some(x) => format!("{x:?}"),
        None => String::new(),
    }
}

/// For the Markdown table: 6 significant digits.
fn short(v: Option<f64>) -> String {
    match v {
        Some(0.0) => "0".into(),
        Some(x) if (1e-4..1e6).contains(&x.abs()) => {
            let digits = (5 - x.abs().log10().floor() as i32).clamp(0, 10) as usize;
            let t = format!("{x:.digits$}");
            if t.contains('.') {
                t.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                t
            }
        }
        Some(x) => format!("{x:.5e}"),
        None => "–".into(),
    }
}

/// Writes `sweep.csv` and `sweep.md`: columns case, the axes, the metrics, status, exit code,
/// message, wall time. Rows in case order.
pub fn write(
    out: &Path,
    axes: &[String],
    metrics: &[String],
    rows: &[Row],
) -> Result<(PathBuf, PathBuf), String> {
    let mut rows: Vec<&Row> = rows.iter().collect();
    rows.sort_by_key(|r| r.index);
    let csv_path = out.join("sweep.csv");
    let md_path = out.join("sweep.md");
    let mut w =
        csv::Writer::from_path(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut header = vec!["case".to_string()];
    header.extend(axes.iter().cloned());
    header.extend(metrics.iter().cloned());
    header.extend(["status", "exit_code", "message", "wall_time_s"].map(String::from));
    w.write_record(&header).map_err(|e| e.to_string())?;
    let mut md = String::new();
    md.push_str(&format!("| {} |\n", header.join(" | ")));
    md.push_str(&format!("|{}\n", "---|".repeat(header.len())));
    for r in &rows {
        let mut record = vec![r.index.to_string()];
        record.extend(
            axes.iter()
                .map(|a| r.values.get(a).cloned().unwrap_or_default()),
        );
        let mut md_record = record.clone();
        for m in metrics {
            let v = r.metrics.get(m).copied().flatten();
            record.push(number(v));
            md_record.push(short(v));
        }
        let tail = [
            r.status.as_str().to_string(),
            r.exit_code.map(|c| c.to_string()).unwrap_or_default(),
            r.message.clone(),
            format!("{:.3}", r.wall_time_s),
        ];
        record.extend(tail.iter().cloned());
        md_record.extend(
            tail.iter()
                .map(|t| t.replace('|', "\\|").replace('\n', " ")),
        );
        w.write_record(&record).map_err(|e| e.to_string())?;
        md.push_str(&format!("| {} |\n", md_record.join(" | ")));
    }
    w.flush()
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    std::fs::write(&md_path, md).map_err(|e| format!("{}: {e}", md_path.display()))?;
    Ok((csv_path, md_path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: usize, key: &str, status: Status) -> Row {
        Row {
            key: CaseKey::from_text(key),
            index,
            values: BTreeMap::from([("m".to_string(), key.to_string())]),
            status,
            exit_code: Some(0),
            message: String::new(),
            wall_time_s: 0.5,
            metrics: BTreeMap::from([("peak".to_string(), Some(0.1)), ("other".to_string(), None)]),
            system: "s".into(),
            settings: "t".into(),
            metric_defs: "m".into(),
            signals: vec!["p.*".into()],
            run_message: String::new(),
            run_dir: Some("runs/00000".into()),
        }
    }

    #[test]
    fn rows_round_trip_and_the_last_of_a_key_wins() {
        let dir = tempfile::tempdir().unwrap();
        let work = create_work_dir(dir.path()).unwrap();
        assert!(
            std::fs::read_to_string(work.join(".gitignore"))
                .unwrap()
                .ends_with("\n*\n")
        );
        append(dir.path(), &row(1, "b", Status::Failed)).unwrap();
        append(dir.path(), &row(0, "a", Status::Ok)).unwrap();
        append(dir.path(), &row(1, "b", Status::Ok)).unwrap();
        // an interrupted write leaves half a line: skipped, not fatal
        std::fs::OpenOptions::new()
            .append(true)
            .open(rows_file(dir.path()))
            .unwrap()
            .write_all(b"{\"key\": \"c\", \"ind")
            .unwrap();
        let stored = load(dir.path()).unwrap();
        assert_eq!(stored.len(), 2);
        assert_eq!(stored[&CaseKey::from_text("b")], row(1, "b", Status::Ok));
        let rows: Vec<Row> = stored.into_values().collect();
        let (csv_path, md_path) = write(
            dir.path(),
            &["m".into()],
            &["peak".into(), "other".into()],
            &rows,
        )
        .unwrap();
        let csv_text = std::fs::read_to_string(csv_path).unwrap();
        assert_eq!(
            csv_text,
            "case,m,peak,other,status,exit_code,message,wall_time_s\n0,a,0.1,,ok,0,,0.500\n1,b,0.1,,ok,0,,0.500\n"
        );
        let md = std::fs::read_to_string(md_path).unwrap();
        assert!(
            md.contains("| 0 | a | 0.1 | – | ok | 0 |  | 0.500 |"),
            "{md}"
        );
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(Some(61.834567)), "61.8346");
        assert_eq!(short(Some(0.000123456)), "0.000123456");
        assert_eq!(short(Some(2.0)), "2");
        assert_eq!(short(Some(0.0)), "0");
        assert_eq!(short(Some(-0.0)), "0");
        assert_eq!(short(Some(1.5e-7)), "1.50000e-7");
    }
}
