//! `orchestrator sweep SWEEP.toml`: one base system run over axes of parameter and scenario
//! values, a row of metrics per run, on parallel local workers (each run its own `orchestrator
//! run` process), resumable. The format is in the README ("Sweeps").
//!
//! - [`spec`] reads the sweep file, [`cases`] expands the axes into runs,
//! - [`scenario`] edits scenario fields, [`runner`] runs one case,
//! - [`metrics`] reduces a run's CSV to numbers ([`expr`] parses the expressions),
//! - [`table`] stores rows as they finish and writes the table; [`plot`] draws metrics.

pub mod cases;
pub mod expr;
pub mod metrics;
pub mod plot;
pub mod runner;
pub mod scenario;
pub mod spec;
pub mod table;

use crate::value::Value;
use cases::{Axis, Case, Target};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use table::{Row, Status};

/// A sweep file read, its axes expanded and checked against the base system.
pub struct Plan {
    pub sweep: spec::Sweep,
    pub axes: Vec<Axis>,
    pub cases: Vec<Case>,
    /// The base scenario's TOML text, when an axis edits the scenario.
    base_scenario: Option<String>,
    /// Signal patterns the metrics read (what each run records).
    patterns: Vec<String>,
    /// `--fmu-dir` folders of the command line, after the sweep file's own.
    fmu_dirs: Vec<PathBuf>,
}

fn scenario_parameter(sweep: &spec::Sweep) -> String {
    sweep
        .spec
        .scenario_parameter
        .clone()
        .unwrap_or_else(|| "main.scenario".into())
}

/// Where a sweep comes from: its file, FMU folders added on the command line (after the file's
/// own) and an output folder replacing the file's (`--out`).
#[derive(Debug, Clone)]
pub struct Source {
    pub file: PathBuf,
    pub fmu_dirs: Vec<PathBuf>,
    pub out: Option<PathBuf>,
}

/// Reads the sweep file and expands it.
pub fn plan(source: &Source) -> Result<Plan, String> {
    let (file, fmu_dirs) = (&source.file, &source.fmu_dirs);
    let mut sweep = spec::read(file)?;
    if let Some(o) = &source.out {
        sweep.out = std::path::absolute(o).map_err(|e| format!("{}: {e}", o.display()))?;
    }
    let here = |e: String| format!("{}: {e}", sweep.file.display());
    let axes = cases::axes(&sweep.spec.axes).map_err(here)?;
    let cases = cases::expand(&axes).map_err(here)?;
    let mut dirs = sweep.fmu_dirs.clone();
    dirs.extend(fmu_dirs.iter().cloned());
    let needs_scenario = axes.iter().any(|a| matches!(a.target, Target::Scenario(_)));
    if needs_scenario && axes.iter().any(|a| a.target == Target::System) {
        return Err(here(
            "scenario axes edit the base system's scenario, so they cannot be combined with a system axis"
                .into(),
        ));
    }
    let base_scenario = if needs_scenario {
        let name = scenario_parameter(&sweep);
        let system = crate::app::resolve_without_loading(&sweep.system, &dirs)
            .map_err(|e| here(format!("the base system {}: {e}", sweep.system.display())))?;
        let bound = system
            .bindings
            .iter()
            .find(|b| system.port_name(b.port) == name)
            .map(|b| b.value.clone());
        let text = match bound {
            Some(Value::String(s)) => s,
            Some(other) => {
                return Err(here(format!(
                    "scenario axes edit '{name}', but the base system binds it to {other}, not a String"
                )));
            }
            None => {
                return Err(here(format!(
                    "scenario axes edit '{name}' (scenario_parameter), but the base system {} binds no value to it",
                    sweep.system.display()
                )));
            }
        };
        let ssd_dir = system
            .structure
            .ssd_file
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        Some(scenario::scenario_text(&text, &ssd_dir).map_err(here)?)
    } else {
        None
    };
    let mut patterns = Vec::new();
    for (_, e, w) in &sweep.metrics {
        for p in e
            .patterns()
            .into_iter()
            .chain(w.iter().flat_map(|w| w.patterns()))
        {
            if !patterns.contains(&p) {
                patterns.push(p);
            }
        }
    }
    Ok(Plan {
        sweep,
        axes,
        cases,
        base_scenario,
        patterns,
        fmu_dirs: dirs,
    })
}

impl Plan {
    pub fn axis_names(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.name.clone()).collect()
    }

    /// The metrics, then the derived numbers: the table's value columns.
    pub fn metric_names(&self) -> Vec<String> {
        self.sweep
            .metrics
            .iter()
            .map(|(m, _, _)| m.name.clone())
            .chain(self.sweep.derived.iter().map(|(n, _)| n.clone()))
            .collect()
    }

    pub fn out_dir(&self) -> &Path {
        &self.sweep.out
    }

    pub fn run_dir(&self, case: &Case) -> PathBuf {
        self.sweep
            .out
            .join("runs")
            .join(format!("{:05}", case.index))
    }

    pub fn case(&self, key: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.key == key)
    }

    /// The base system of a case: a system axis's value, else the file's `system`.
    fn system_of(&self, case: &Case) -> Result<PathBuf, String> {
        for (axis, value) in self.axes.iter().zip(&case.values) {
            if axis.target == Target::System {
                let toml::Value::String(path) = value else {
                    return Err(format!(
                        "system axis '{}': {value} is not a path",
                        axis.name
                    ));
                };
                let dir = self.sweep.file.parent().unwrap_or(Path::new("."));
                return Ok(dir.join(path));
            }
        }
        Ok(self.sweep.system.clone())
    }

    /// The `orchestrator run` arguments of a case writing into `run_dir`.
    pub fn run_args(&self, case: &Case, run_dir: &Path) -> Result<Vec<String>, String> {
        let s = &self.sweep.spec;
        let system = self.system_of(case)?;
        let mut args: Vec<String> = vec![
            "run".into(),
            system.display().to_string(),
            "--out".into(),
            run_dir.display().to_string(),
            "--quiet".into(),
            "--no-default-plots".into(),
            "--no-view".into(),
        ];
        for d in &self.fmu_dirs {
            args.push(format!("--fmu-dir={}", d.display()));
        }
        if let Some(v) = s.stop {
            args.extend(["--stop".into(), format!("{v:?}")]);
        }
        if let Some(v) = s.step {
            args.extend(["--step".into(), format!("{v:?}")]);
        }
        if let Some(v) = s.output_interval {
            args.extend(["--output-interval".into(), format!("{v:?}")]);
        }
        if let Some(a) = &s.algorithm {
            args.extend(["--algorithm".into(), a.clone()]);
        }
        if !self.patterns.is_empty() {
            args.push("--signals".into());
            args.extend(self.patterns.iter().cloned());
        }
        let mut sets: Vec<(String, String)> = s
            .set
            .iter()
            .map(|(k, v)| (k.clone(), cases::value_text(v)))
            .collect();
        let mut edits = Vec::new();
        for (axis, value) in self.axes.iter().zip(&case.values) {
            match &axis.target {
                Target::Parameters(names) => {
                    for n in names {
                        sets.retain(|(k, _)| k != n);
                        sets.push((n.clone(), cases::value_text(value)));
                    }
                }
                Target::Scenario(field) => edits.push((field.clone(), value.clone())),
                Target::Label | Target::System => {}
            }
        }
        if let Some(base) = &self.base_scenario {
            let text = scenario::edited(base, &edits)?;
            sets.push((scenario_parameter(&self.sweep), text));
        }
        for (k, v) in sets {
            args.push(format!("--set={k}={v}"));
        }
        Ok(args)
    }

    /// Runs one case in `run_dir` and computes its row.
    pub fn run_case(&self, case: &Case, run_dir: &Path, orchestrator: &Path) -> Row {
        let values: BTreeMap<String, String> = self
            .axes
            .iter()
            .zip(&case.values)
            .map(|(a, v)| (a.name.clone(), cases::value_text(v)))
            .collect();
        let mut row = Row {
            key: case.key.clone(),
            index: case.index,
            values,
            status: Status::Failed,
            exit_code: None,
            message: String::new(),
            wall_time_s: 0.0,
            metrics: self.metric_names().into_iter().map(|m| (m, None)).collect(),
        };
        let args = match self.run_args(case, run_dir) {
            Ok(a) => a,
            Err(e) => {
                row.message = e;
                return row;
            }
        };
        let _ = std::fs::remove_dir_all(run_dir);
        let outcome = runner::run_case(orchestrator, &args);
        row.status = outcome.status;
        row.exit_code = outcome.exit_code;
        row.message = outcome.message;
        row.wall_time_s = outcome.wall_time_s;
        if row.status == Status::Failed {
            return row;
        }
        let csv = run_dir.join("results.csv");
        let recorded = match metrics::Recorded::read(&csv) {
            Ok(r) => r,
            Err(e) => {
                row.status = Status::Failed;
                row.message = e;
                return row;
            }
        };
        let mut problems = Vec::new();
        for (m, e, w) in &self.sweep.metrics {
            match metrics::evaluate(m, e, w.as_ref(), &recorded) {
                Ok(v) => {
                    row.metrics.insert(m.name.clone(), Some(v));
                }
                Err(why) => problems.push(format!("metric {}: {why}", m.name)),
            }
        }
        // Derived numbers over one "row" of named values: metrics so far and numeric axes.
        for (name, e) in &self.sweep.derived {
            let mut names = Vec::new();
            let mut data = Vec::new();
            for (k, v) in row.metrics.iter().filter_map(|(k, v)| v.map(|v| (k, v))) {
                names.push(k.clone());
                data.push(vec![v]);
            }
            for (k, v) in &row.values {
                if let Ok(x) = v.parse::<f64>() {
                    names.push(k.clone());
                    data.push(vec![x]);
                }
            }
            let one = metrics::Recorded::single_row(names, data);
            match e.evaluate(&one) {
                Ok(lanes) if lanes.len() == 1 => {
                    row.metrics.insert(name.clone(), Some(lanes[0][0]));
                }
                Ok(lanes) => problems.push(format!(
                    "derived {name}: {} values where one is needed",
                    lanes.len()
                )),
                Err(why) => problems.push(format!("derived {name}: {why}")),
            }
        }
        if !problems.is_empty() {
            if !row.message.is_empty() {
                problems.insert(0, row.message.clone());
            }
            row.message = problems.join(" / ");
        }
        row
    }

    /// Writes sweep.csv, sweep.md and the plots from the stored rows of the current cases.
    pub fn write_outputs(&self, rows: &[Row]) -> Result<Vec<PathBuf>, String> {
        let current: Vec<Row> = rows
            .iter()
            .filter(|r| self.case(&r.key).is_some())
            .cloned()
            .collect();
        let (csv, md) = table::write(
            self.out_dir(),
            &self.axis_names(),
            &self.metric_names(),
            &current,
        )?;
        let mut written = vec![csv, md];
        for p in &self.sweep.spec.plots {
            written.extend(plot::write(self, p, &current)?);
        }
        for h in &self.sweep.spec.heatmaps {
            written.extend(plot::write_heatmap(self, h, &current)?);
        }
        Ok(written)
    }
}

/// Options of `orchestrator sweep`.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    pub source: Source,
    /// Overrides the file's `workers`.
    pub workers: Option<usize>,
    /// Re-run cases whose stored row failed.
    pub retry_failed: bool,
    pub show_progress: bool,
    /// The binary each case runs (`orchestrator run ...`).
    pub orchestrator: PathBuf,
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    pub total: usize,
    pub skipped: usize,
    pub ok: usize,
    pub stopped: usize,
    pub failed: usize,
    pub workers: usize,
    pub wall_time_s: f64,
    pub outputs: Vec<PathBuf>,
}

impl SweepReport {
    pub fn summary_line(&self) -> String {
        let ran = self.total - self.skipped;
        let throughput = if self.wall_time_s > 0.0 && ran > 0 {
            format!(
                ", throughput {:.3} runs/s ({:.3} s per run)",
                ran as f64 / self.wall_time_s,
                self.wall_time_s / ran as f64
            )
        } else {
            String::new()
        };
        format!(
            "sweep: {} run{}, {} ran now ({} done before, skipped): {} ok, {} stopped, {} failed; {} worker{}, {:.2} s wall{throughput}",
            self.total,
            if self.total == 1 { "" } else { "s" },
            ran,
            self.skipped,
            self.ok,
            self.stopped,
            self.failed,
            self.workers,
            if self.workers == 1 { "" } else { "s" },
            self.wall_time_s,
        )
    }
}

/// The core count, the default number of workers.
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `orchestrator sweep`: runs every case not done yet, `workers` at a time.
pub fn sweep(options: &SweepOptions) -> Result<SweepReport, String> {
    let plan = plan(&options.source)?;
    std::fs::create_dir_all(plan.out_dir())
        .map_err(|e| format!("cannot create {}: {e}", plan.out_dir().display()))?;
    let stored = table::load(plan.out_dir())?;
    let metric_names = plan.metric_names();
    let done = |c: &Case| {
        stored.iter().any(|r| {
            r.key == c.key
                && !(options.retry_failed && r.status == Status::Failed)
                && metric_names.iter().all(|m| r.metrics.contains_key(m))
        })
    };
    let pending: Vec<&Case> = plan.cases.iter().filter(|c| !done(c)).collect();
    let workers = options
        .workers
        .or(plan.sweep.spec.workers)
        .unwrap_or_else(cores)
        .clamp(1, pending.len().max(1));
    let started = Instant::now();
    let bar = if options.show_progress {
        indicatif::ProgressBar::new(pending.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs  {msg}  elapsed {elapsed}, eta {eta}",
        )
        .expect("a valid template"),
    );
    let next = AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel::<Row>();
    let mut counts = (0usize, 0usize, 0usize);
    let mut store_error = None;
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let tx = tx.clone();
            let (plan, pending, next) = (&plan, &pending, &next);
            scope.spawn(move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = pending.get(k) else { break };
                    let row = plan.run_case(case, &plan.run_dir(case), &options.orchestrator);
                    if tx.send(row).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for row in rx {
            match row.status {
                Status::Ok => counts.0 += 1,
                Status::Stopped => counts.1 += 1,
                Status::Failed => counts.2 += 1,
            }
            if let Err(e) = table::append(plan.out_dir(), &row) {
                store_error.get_or_insert(e);
            }
            bar.set_message(format!(
                "{} ok, {} stopped, {} failed",
                counts.0, counts.1, counts.2
            ));
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    if let Some(e) = store_error {
        return Err(format!("storing the sweep's rows: {e}"));
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    let rows = table::load(plan.out_dir())?;
    let outputs = plan.write_outputs(&rows)?;
    Ok(SweepReport {
        total: plan.cases.len(),
        skipped: plan.cases.len() - pending.len(),
        ok: counts.0,
        stopped: counts.1,
        failed: counts.2,
        workers,
        wall_time_s,
        outputs,
    })
}

/// `sweep --plan`: the pending cases as JSON lines (`{"index": .., "key": ..}`), for a
/// distributed runner.
pub fn pending_json(source: &Source, retry_failed: bool) -> Result<String, String> {
    let plan = plan(source)?;
    let stored = table::load(plan.out_dir())?;
    let metric_names = plan.metric_names();
    let mut out = String::new();
    for c in &plan.cases {
        let done = stored.iter().any(|r| {
            r.key == c.key
                && !(retry_failed && r.status == Status::Failed)
                && metric_names.iter().all(|m| r.metrics.contains_key(m))
        });
        if !done {
            out.push_str(&serde_json::json!({"index": c.index, "key": c.key}).to_string());
            out.push('\n');
        }
    }
    Ok(out)
}

/// `sweep --case KEY`: runs one case (in `run_dir`, default its folder in the sweep's output)
/// and returns its row as JSON, without storing it.
pub fn run_one_json(
    source: &Source,
    key: &str,
    run_dir: Option<&Path>,
    orchestrator: &Path,
) -> Result<String, String> {
    let plan = plan(source)?;
    let case = plan.case(key).ok_or_else(|| {
        format!(
            "{}: no case with the key '{key}'",
            plan.sweep.file.display()
        )
    })?;
    let dir = run_dir
        .map(Path::to_path_buf)
        .unwrap_or_else(|| plan.run_dir(case));
    let row = plan.run_case(case, &dir, orchestrator);
    serde_json::to_string(&row).map_err(|e| e.to_string())
}

/// `sweep --add-rows FILE --table`: stores rows computed elsewhere (JSON lines, e.g. by Dask
/// workers) and writes the table from every stored row.
pub fn add_rows_and_write(
    source: &Source,
    rows_file: Option<&Path>,
) -> Result<Vec<PathBuf>, String> {
    let plan = plan(source)?;
    std::fs::create_dir_all(plan.out_dir())
        .map_err(|e| format!("cannot create {}: {e}", plan.out_dir().display()))?;
    if let Some(path) = rows_file {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        for (n, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let row: Row = serde_json::from_str(line)
                .map_err(|e| format!("{}:{}: not a sweep row: {e}", path.display(), n + 1))?;
            if plan.case(&row.key).is_none() {
                return Err(format!(
                    "{}:{}: the row's key '{}' is no case of {}",
                    path.display(),
                    n + 1,
                    row.key,
                    plan.sweep.file.display()
                ));
            }
            table::append(plan.out_dir(), &row)?;
        }
    }
    let rows = table::load(plan.out_dir())?;
    plan.write_outputs(&rows)
}
