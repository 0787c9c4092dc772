//! The three commands (`run`, `check`, `info`) as library functions the binary and tests call.

use crate::error::{Error, Location, Problem, Result};
use crate::fmu::{self, Causality, LoadedFmu};
use crate::log;
use crate::master::{self, Algorithm, Node, Settings, Slave, Summary};
use crate::results::{
    PlotEntry, PlotSpec, ResultsWriter, Series, resolve_plot, select_signals, write_plot,
};
use crate::ssp::{self, SystemStructure};
use crate::system::{self, Port, ResolvedSystem};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Options of `orchestrator run`.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub input: PathBuf,
    /// s; default: DefaultExperiment stopTime.
    pub stop_time: Option<f64>,
    /// s; default: the vendor annotation's stepSize.
    pub step_size: Option<f64>,
    pub algorithm: Algorithm,
    pub out_dir: PathBuf,
    pub signals: Vec<String>,
    pub plots: Vec<PlotSpec>,
    /// s; default: every step.
    pub output_interval: Option<f64>,
    /// Where to look for an FMU whose `source` does not exist (by file name).
    pub fmu_dirs: Vec<PathBuf>,
    pub show_progress: bool,
    /// Draw the plots the SSD's annotation asks for.
    pub default_plots: bool,
    /// Parameter values over the SSD's bindings (`--set component.variable=value`).
    pub overrides: Vec<crate::overrides::Override>,
}

/// Outcome of a successful run.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub summary: Summary,
    pub step_size: f64,
    pub csv: PathBuf,
    pub plots: Vec<PathBuf>,
}

impl RunReport {
    /// Why the run ended before the stop time, if a component asked it to.
    pub fn end_line(&self) -> Option<String> {
        let e = self.summary.ended_by.as_ref()?;
        let what = match e.stopped {
            Some(true) => "it stopped short of its task (output stopped = true)",
            Some(false) => "it finished (output stopped = false)",
            None => "it has no output 'stopped'",
        };
        let message = if e.message.is_empty() {
            String::new()
        } else {
            format!(" ({})", e.message)
        };
        Some(format!(
            "run ended at t = {} s: component '{}' asked to terminate (fmi2DoStep returned fmi2Discard, fmi2Terminated = true); {what}{message}",
            rounded(e.time),
            e.component
        ))
    }

    /// The process exit code of a run that completed: exit_code::STOPPED when a component
    /// ended it and says it stopped short, else success.
    pub fn exit_code(&self) -> i32 {
        match &self.summary.ended_by {
            Some(e) if e.stopped == Some(true) => crate::exit_code::STOPPED,
            _ => crate::exit_code::SUCCESS,
        }
    }

    pub fn summary_line(&self) -> String {
        let s = &self.summary;
        format!(
            "simulated {} s in {:.3} s wall time (real-time factor {:.2}), {} steps of {} s; results: {}",
            rounded(s.simulated_time),
            s.wall_time.as_secs_f64(),
            s.real_time_factor(),
            s.steps,
            rounded(self.step_size),
            self.csv.display()
        )
    }
}

/// A time for messages: 12 significant digits, so t0 + n·h rounding noise does not show.
fn rounded(t: f64) -> f64 {
    format!("{t:.12e}").parse().unwrap_or(t)
}

/// Uses `fmu_dirs` for components whose FMU is not at its `source`.
fn apply_fmu_dirs(structure: &mut SystemStructure, fmu_dirs: &[PathBuf]) {
    for c in &mut structure.components {
        if c.fmu_path.exists() {
            continue;
        }
        if let Some(file_name) = c.fmu_path.file_name()
            && let Some(found) = fmu_dirs
                .iter()
                .map(|d| d.join(file_name))
                .find(|p| p.is_file())
        {
            c.fmu_path = found;
        }
    }
}

/// Names the components using an FMU, for messages about it.
fn label_fmu_problems(
    structure: &SystemStructure,
    path: &Path,
    problems: Vec<Problem>,
) -> Vec<Problem> {
    let users: Vec<&str> = structure
        .components
        .iter()
        .filter(|c| c.fmu_path == path)
        .map(|c| c.name.as_str())
        .collect();
    let location = structure
        .components
        .iter()
        .find(|c| c.fmu_path == path)
        .map(|c| c.location.clone());
    problems
        .into_iter()
        .map(|p| {
            let message = format!(
                "component{} {}: {}",
                if users.len() > 1 { "s" } else { "" },
                users.join(", "),
                p
            );
            Problem::new(location.clone(), message)
        })
        .collect()
}

fn open_structure(input: &Path, fmu_dirs: &[PathBuf]) -> Result<ssp::OpenedSsp> {
    let mut opened = ssp::open(input)?;
    apply_fmu_dirs(&mut opened.structure, fmu_dirs);
    Ok(opened)
}

fn loop_problem(system: &ResolvedSystem, l: &master::AlgebraicLoop) -> Problem {
    Problem::at(
        Location::file(&system.structure.ssd_file),
        l.describe(system),
    )
}

/// `orchestrator check`: every problem of the SSD and its FMUs, or a short summary.
pub fn check(input: &Path, fmu_dirs: &[PathBuf]) -> Result<String> {
    let system = resolve_without_loading(input, fmu_dirs)?;
    if let Err(l) = master::build(&system, Algorithm::Sorted, &[]) {
        return Err(Error::Input(vec![loop_problem(&system, &l)]));
    }
    Ok(format!(
        "ok: {} components, {} FMUs, {} connections, {} parameter bindings",
        system.components.len(),
        system.fmus.len(),
        system.connections.len(),
        system.bindings.len()
    ))
}

/// Reads the SSD and its FMUs' modelDescriptions (no library loaded).
pub fn resolve_without_loading(input: &Path, fmu_dirs: &[PathBuf]) -> Result<ResolvedSystem> {
    let opened = open_structure(input, fmu_dirs)?;
    let structure = opened.structure.clone();
    let mut problems = Vec::new();
    let mut models = Vec::new();
    for path in system::fmu_paths(&structure) {
        match fmu::inspect(&path) {
            Ok(md) => models.push(Some(md)),
            Err(p) => {
                problems.extend(label_fmu_problems(&structure, &path, p));
                models.push(None);
            }
        }
    }
    let resolved = system::resolve(structure, models);
    match resolved {
        Ok(system) if problems.is_empty() => Ok(system),
        Ok(_) => Err(Error::Input(problems)),
        Err(p) => {
            problems.extend(p);
            Err(Error::Input(problems))
        }
    }
}

/// `orchestrator info`: components, ports, connections and evaluation order.
pub fn info(input: &Path, fmu_dirs: &[PathBuf], algorithm: Algorithm) -> Result<String> {
    use std::fmt::Write;
    let system = resolve_without_loading(input, fmu_dirs)?;
    let mut out = String::new();
    let s = &system.structure;
    let _ = writeln!(out, "system '{}' ({})", s.system_name, s.ssd_file.display());
    let de = &s.default_experiment;
    let show = |v: Option<f64>| v.map(|x| format!("{x} s")).unwrap_or_else(|| "-".into());
    let _ = writeln!(
        out,
        "default experiment: start {}, stop {}, step {}",
        show(de.start_time),
        show(de.stop_time),
        show(de.step_size)
    );
    let _ = writeln!(out, "\ncomponents:");
    for (ci, c) in system.components.iter().enumerate() {
        let md = system.model_description(ci);
        let feedthrough =
            md.variables.iter().enumerate().any(|(vi, v)| {
                v.causality == Causality::Output
                    && md.variables.iter().enumerate().any(|(ii, i)| {
                        i.causality == Causality::Input && system.depends_on(ci, vi, ii)
                    })
            });
        let _ = writeln!(
            out,
            "  {} : {} ({}), direct feedthrough: {}",
            c.name,
            md.model_name,
            system.fmus[c.fmu].path.display(),
            if feedthrough { "yes" } else { "no" }
        );
        for (label, causality) in [
            ("inputs", Causality::Input),
            ("outputs", Causality::Output),
            ("parameters", Causality::Parameter),
        ] {
            let names: Vec<String> = md
                .variables
                .iter()
                .filter(|v| v.causality == causality)
                .map(|v| match &v.unit {
                    Some(u) => format!("{} [{}, {u}]", v.name, v.ty),
                    None => format!("{} [{}]", v.name, v.ty),
                })
                .collect();
            if !names.is_empty() {
                let _ = writeln!(out, "    {label} ({}): {}", names.len(), names.join(", "));
            }
        }
    }
    let _ = writeln!(out, "\nconnections ({}):", system.connections.len());
    for c in &system.connections {
        let map = if c.map.is_identity() {
            String::new()
        } else {
            format!("  (y = {} * x + {})", c.map.factor, c.map.offset)
        };
        let init = if c.init_only {
            "  (initialization only: the end is a parameter)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {} -> {}{map}{init}",
            system.port_name(c.from),
            system.port_name(c.to)
        );
    }
    let _ = writeln!(out, "\nparameter bindings ({}):", system.bindings.len());
    for b in &system.bindings {
        let _ = writeln!(out, "  {} = {}", system.port_name(b.port), b.value);
    }
    let outputs = select_signals(&system, &[])?;
    let plan = master::build(&system, algorithm, &outputs)
        .map_err(|l| Error::Input(vec![loop_problem(&system, &l)]))?;
    let _ = writeln!(
        out,
        "\nevaluation order at each communication point ({:?}):",
        algorithm
    );
    write_order(&mut out, &system, &plan.order);
    if algorithm == Algorithm::Sorted {
        let _ = writeln!(out, "  then doStep(t, h) on every component");
    } else {
        let _ = writeln!(
            out,
            "  (Jacobi: per component set inputs, doStep, get outputs; then transfer all)"
        );
    }
    if let Some(init) = &plan.init {
        let _ = writeln!(
            out,
            "\ninitialization pass (in initialization mode, connections to parameters included):"
        );
        write_order(&mut out, &system, &init.order);
    }
    Ok(out)
}

/// Writes an evaluation order as numbered set/get groups per component.
fn write_order(out: &mut String, system: &ResolvedSystem, order: &[Node]) {
    use std::fmt::Write;
    let mut step = 0;
    let mut i = 0;
    while i < order.len() {
        let component = order[i].component(system);
        let is_input = matches!(order[i], Node::Input(_));
        let mut names = Vec::new();
        while i < order.len()
            && order[i].component(system) == component
            && matches!(order[i], Node::Input(_)) == is_input
        {
            names.push(match order[i] {
                Node::Input(c) => system.variable(system.connections[c].to).name.clone(),
                Node::Output(p) => system.variable(p).name.clone(),
            });
            i += 1;
        }
        step += 1;
        let _ = writeln!(
            out,
            "  {step}. {} {}: {}",
            if is_input { "set" } else { "get" },
            system.components[component].name,
            names.join(", ")
        );
    }
}

/// `orchestrator run`.
pub fn run(options: &RunOptions) -> Result<RunReport> {
    let opened = open_structure(&options.input, &options.fmu_dirs)?;
    let structure = opened.structure.clone();
    let mut problems = Vec::new();
    let mut loaded: Vec<Option<LoadedFmu>> = Vec::new();
    for path in system::fmu_paths(&structure) {
        match LoadedFmu::load(&path) {
            Ok(f) => loaded.push(Some(f)),
            Err(p) => {
                problems.extend(label_fmu_problems(&structure, &path, p));
                loaded.push(None);
            }
        }
    }
    let models = loaded
        .iter()
        .map(|l| l.as_ref().map(|f| f.model_description.clone()))
        .collect();
    let mut system = match system::resolve(structure, models) {
        Ok(s) if problems.is_empty() => s,
        Ok(_) => return Err(Error::Input(problems)),
        Err(p) => {
            problems.extend(p);
            return Err(Error::Input(problems));
        }
    };
    crate::overrides::apply(&mut system, &options.overrides)?;
    let loaded: Vec<LoadedFmu> = loaded
        .into_iter()
        .map(|l| l.expect("no problems, so all loaded"))
        .collect();

    let settings = settings(&system, options)?;
    let mut recorded: Vec<Port> = select_signals(&system, &options.signals)?;
    // Plots from the SSD's annotation, unless the command line names a plot the same.
    let mut plot_specs: Vec<PlotSpec> = system
        .structure
        .default_experiment
        .plots
        .iter()
        .filter(|p| options.default_plots && !options.plots.iter().any(|o| o.name == p.name))
        .map(|p| PlotSpec {
            name: p.name.clone(),
            patterns: p.patterns.clone(),
        })
        .collect();
    plot_specs.extend(options.plots.iter().cloned());
    let mut plot_entries: Vec<Vec<PlotEntry>> = Vec::new();
    for spec in &plot_specs {
        let entries = resolve_plot(&system, spec)?;
        for e in &entries {
            let ports = match *e {
                PlotEntry::Signal(p) => vec![p],
                PlotEntry::Difference(p, q) => vec![p, q],
                PlotEntry::Constant(_) => vec![],
            };
            for p in ports {
                if !recorded.contains(&p) {
                    recorded.push(p);
                }
            }
        }
        plot_entries.push(entries);
    }
    let plan = master::build(&system, options.algorithm, &recorded)
        .map_err(|l| Error::Input(vec![loop_problem(&system, &l)]))?;

    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    for c in &system.components {
        let instance = loaded[c.fmu]
            .instantiate(&c.name, log::enabled(log::Level::Debug))
            .map_err(|m| Error::Simulation(format!("component '{}': {m}", c.name)))?;
        slaves.push(Box::new(instance));
    }

    std::fs::create_dir_all(&options.out_dir).map_err(|e| {
        Error::Simulation(format!("cannot create {}: {e}", options.out_dir.display()))
    })?;
    let csv = options.out_dir.join("results.csv");
    let kept: Vec<usize> = {
        let mut k: Vec<usize> = plot_entries
            .iter()
            .flatten()
            .flat_map(|e| match *e {
                PlotEntry::Signal(p) => vec![p],
                PlotEntry::Difference(p, q) => vec![p, q],
                PlotEntry::Constant(_) => vec![],
            })
            .map(|p| recorded.iter().position(|r| *r == p).expect("recorded"))
            .collect();
        k.sort();
        k.dedup();
        k
    };
    let rows = (settings.step_count() / settings.record_every) as usize + 2;
    let mut writer = ResultsWriter::create(
        &csv,
        plan.columns.clone(),
        kept.clone(),
        if kept.is_empty() { 0 } else { rows },
    )
    .map_err(Error::Simulation)?;

    let mut progress = Progress::new(options.show_progress);
    let outcome = master::simulate(
        &plan,
        &mut slaves,
        settings,
        &mut writer,
        &mut |n, total| progress.update(n, total),
    );
    progress.finish();

    // Plots also after a failure: what was simulated is worth seeing. The simulation's error, if
    // any, is the one reported.
    let mut plots = Vec::new();
    let mut plot_error = None;
    for (spec, entries) in plot_specs.iter().zip(&plot_entries) {
        let column_of = |p: Port| {
            let col = recorded.iter().position(|r| *r == p).expect("recorded");
            let k = kept.iter().position(|&c| c == col).expect("kept");
            (&writer.columns()[col], &writer.series[k])
        };
        let series: Vec<Series> = entries
            .iter()
            .map(|e| match *e {
                PlotEntry::Signal(p) => {
                    let (column, values) = column_of(p);
                    Series {
                        label: column.name.clone(),
                        unit: column.unit.clone(),
                        values: values.clone(),
                    }
                }
                PlotEntry::Difference(p, q) => {
                    let ((a, va), (b, vb)) = (column_of(p), column_of(q));
                    Series {
                        label: format!("{} - {}", a.name, b.name),
                        unit: a.unit.clone(),
                        values: va.iter().zip(vb).map(|(x, y)| x - y).collect(),
                    }
                }
                PlotEntry::Constant(v) => Series {
                    label: if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
                        format!("{v:e}")
                    } else {
                        format!("{v}")
                    },
                    unit: None,
                    values: vec![v; writer.times.len()],
                },
            })
            .collect();
        match write_plot(&options.out_dir, &spec.name, &writer.times, &series) {
            Ok(()) => {
                plots.push(options.out_dir.join(format!("{}.png", spec.name)));
                plots.push(options.out_dir.join(format!("{}.svg", spec.name)));
            }
            Err(m) => plot_error = plot_error.or(Some(Error::Simulation(m))),
        }
    }
    let summary = outcome?;
    if let Some(e) = plot_error {
        return Err(e);
    }
    Ok(RunReport {
        summary,
        step_size: settings.step_size,
        csv,
        plots,
    })
}

fn settings(system: &ResolvedSystem, options: &RunOptions) -> Result<Settings> {
    let de = &system.structure.default_experiment;
    let ssd = Some(Location::file(&system.structure.ssd_file));
    let start_time = de.start_time.unwrap_or(0.0);
    let stop_time = options.stop_time.or(de.stop_time).ok_or_else(|| {
        Error::input(
            ssd.clone(),
            "no stop time: give --stop or <ssd:DefaultExperiment stopTime=...>",
        )
    })?;
    let step_size = options.step_size.or(de.step_size).ok_or_else(|| {
        Error::input(
            ssd.clone(),
            format!(
                "no step size: give --step or an <ssc:Annotation type=\"{}\"> with stepSize",
                ssp::ANNOTATION_TYPE
            ),
        )
    })?;
    if !(step_size > 0.0 && step_size.is_finite()) {
        return Err(Error::Usage(format!(
            "step size {step_size} must be positive"
        )));
    }
    if stop_time < start_time || stop_time.is_nan() {
        return Err(Error::Usage(format!(
            "stop time {stop_time} s is before the start time {start_time} s"
        )));
    }
    let record_every = match options.output_interval {
        None => 1,
        Some(interval) => {
            let ratio = interval / step_size;
            let k = ratio.round();
            if k < 1.0 || (ratio - k).abs() > 1e-6 * k {
                return Err(Error::Usage(format!(
                    "--output-interval {interval} s must be a positive multiple of the step {step_size} s"
                )));
            }
            k as u64
        }
    };
    Ok(Settings {
        start_time,
        stop_time,
        step_size,
        record_every,
    })
}

/// A progress bar on stderr, shown once a run has taken more than a second on a terminal.
struct Progress {
    enabled: bool,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn new(requested: bool) -> Self {
        Self {
            enabled: requested && std::io::stderr().is_terminal(),
            started: Instant::now(),
            bar: None,
        }
    }
    fn update(&mut self, n: u64, total: u64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > Duration::from_secs(1) {
            let bar = indicatif::ProgressBar::new(total);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps, {elapsed} elapsed, eta {eta}",
            ) {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(n);
        }
    }
    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
