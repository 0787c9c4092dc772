//! The sweep file (TOML): the base system, the axes, the metrics and the plots. Unknown keys are
//! errors (a misspelled key never vanishes); paths are relative to the sweep file.

use super::expr::Expr;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Most runs one sweep may expand to (grids multiply quickly; the message names this bound).
pub const MAX_CASES: usize = 100_000;
/// Largest sweep file read (bytes); the studies' files are a few kB.
pub const MAX_SWEEP_FILE_BYTES: u64 = 4 << 20;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The base system: a folder holding SystemStructure.ssd, an SSD file or an .ssp archive.
    pub system: PathBuf,
    /// Output folder of the sweep (default: `<sweep file stem>.results` beside the file).
    pub out: Option<PathBuf>,
    /// Parallel runs (default: the number of cores).
    pub workers: Option<usize>,
    /// `run` options applied to every case.
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub output_interval: Option<f64>,
    pub algorithm: Option<String>,
    /// Folders searched for FMUs by file name (as `run --fmu-dir`), relative to the sweep file.
    #[serde(default)]
    pub fmu_dirs: Vec<PathBuf>,
    /// The String parameter holding the MainController's scenario (TOML text or a file), which
    /// `scenario` axes edit: a system parameter (every block that reads the scene gets the
    /// edit) or `component.variable`. Default: the system parameter `scenario` when the system
    /// has one, else `main.scenario`.
    pub scenario_parameter: Option<String>,
    /// Deliberate differences between blocks that model one robot or read one scene, as
    /// `run --allow-difference` (`component.fact`, e.g. `follower_jc.base_pose`).
    #[serde(default)]
    pub allow_difference: Vec<String>,
    /// Parameter values every case gets (`component.variable` = value), before the axes.
    #[serde(default)]
    pub set: toml::Table,
    #[serde(default, rename = "axis")]
    pub axes: Vec<AxisSpec>,
    #[serde(default, rename = "metric")]
    pub metrics: Vec<MetricSpec>,
    /// Numbers computed from a run's metrics and numeric axis values (e.g. a ratio to a
    /// reference, a difference of two metrics), in order: each may use the ones before it.
    #[serde(default, rename = "derived")]
    pub derived: Vec<DerivedSpec>,
    #[serde(default, rename = "plot")]
    pub plots: Vec<PlotSpec>,
    #[serde(default, rename = "heatmap")]
    pub heatmaps: Vec<HeatmapSpec>,
}

/// A metric over two axes as coloured cells (one file per combination of the other axes),
/// `<name>.png` and `.svg`; the best cell (largest `z`, or smallest with `best = "min"`) is
/// outlined.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeatmapSpec {
    pub name: Option<String>,
    pub x: String,
    pub y: String,
    pub z: String,
    #[serde(default = "default_best")]
    pub best: String,
}

fn default_best() -> String {
    "max".into()
}

/// One axis: what it sets, and its values.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Column name in the table (default: the parameter or scenario field).
    pub name: Option<String>,
    /// `component.variable`, or a list of them all set to the same value (e.g. both plants).
    pub parameter: Option<OneOrMany>,
    /// A field of the scenario TOML: dotted keys, arrays by 1-based index (`phase.2.speed`).
    /// With neither `parameter` nor `scenario`, the axis only labels the rows (give its `name`).
    pub scenario: Option<String>,
    /// The values are base systems (folders, SSDs or .ssp archives, relative to the sweep
    /// file), replacing `system` for those runs: e.g. the same scan with another follower robot.
    #[serde(default)]
    pub system: bool,
    /// Axes of one group are zipped (equal lengths, taken together); groups form a grid.
    /// Default: each axis its own group.
    pub group: Option<String>,
    pub values: Option<Vec<toml::Value>>,
    pub range: Option<RangeSpec>,
    pub linspace: Option<LinspaceSpec>,
    pub random: Option<RandomSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    pub fn names(&self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

/// start, start + step, ... up to stop (included when within a millionth of a step).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

/// `num` values evenly from start to stop, both included.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinspaceSpec {
    pub start: f64,
    pub stop: f64,
    pub num: usize,
}

/// `samples` values drawn uniformly from [min, max) by a seeded generator (ChaCha8: the same
/// seed gives the same values on every machine and version of this program).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    pub min: f64,
    pub max: f64,
    pub samples: usize,
    pub seed: u64,
}

/// A number per run, from recorded signals (serialized for the stored rows' metrics
/// fingerprint, `key::metric_defs`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    pub name: String,
    /// A signal (`leader_plant.tau_applied[4]`) or an expression over signals (see `expr`).
    pub expr: String,
    /// max, min, mean, rms, final, first, at, time_of_max, time_of_min.
    #[serde(default = "default_reduce")]
    pub reduce: String,
    /// For `reduce = "at"`: the time (s), linearly interpolated between rows.
    pub at: Option<f64>,
    /// Only rows with t0 <= time <= t1 (s).
    pub window: Option<[f64; 2]>,
    /// Only rows where this expression is nonzero (e.g. `main.phase == 2`).
    pub when: Option<String>,
    /// How several lanes (a pattern such as `jc.tau[*]`) combine after the reduction over time:
    /// max (default), min, mean, sum.
    #[serde(default = "default_lanes")]
    pub lanes: String,
}

fn default_reduce() -> String {
    "max".into()
}

fn default_lanes() -> String {
    "max".into()
}

/// `name = expr`, the expression over metric names, earlier derived names and axis names.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DerivedSpec {
    pub name: String,
    pub expr: String,
}

/// A plot of metrics against one axis, written as `<name>.png` and `.svg` in the output folder.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    pub name: Option<String>,
    /// The axis on the horizontal axis (its `name`).
    pub x: String,
    /// Metrics drawn (their `name`s).
    pub y: Vec<String>,
}

/// The sweep file read and checked, with paths made absolute.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub file: PathBuf,
    pub spec: SweepFile,
    pub system: PathBuf,
    pub out: PathBuf,
    pub fmu_dirs: Vec<PathBuf>,
    pub metrics: Vec<(MetricSpec, Expr, Option<Expr>)>,
    pub derived: Vec<(String, Expr)>,
}

/// Reads and checks a sweep file; every message names the file.
pub fn read(file: &Path) -> Result<Sweep, String> {
    let text = crate::files::read_regular_file(file, MAX_SWEEP_FILE_BYTES, "MAX_SWEEP_FILE_BYTES")
        .map_err(|e| format!("{}: cannot read the sweep file: {e}", file.display()))?;
    let spec: SweepFile = toml::from_str(&text)
        .map_err(|e| format!("{}: {}", file.display(), e.to_string().trim_end()))?;
    let file = std::path::absolute(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();
    let at = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            dir.join(p)
        }
    };
    let system = at(&spec.system);
    let out = match &spec.out {
        Some(o) => at(o),
        None => dir.join(format!(
            "{}.results",
            file.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep")
        )),
    };
    let fmu_dirs = spec.fmu_dirs.iter().map(|p| at(p)).collect();
    let here = |what: String| format!("{}: {what}", file.display());
    if spec.workers == Some(0) {
        return Err(here("workers = 0: at least one worker is needed".into()));
    }
    // The run settings every case gets, checked once here rather than failing every case.
    for (key, value) in [
        ("stop", spec.stop),
        ("step", spec.step),
        ("output_interval", spec.output_interval),
    ] {
        if let Some(v) = value
            && !(v.is_finite() && v > 0.0)
        {
            return Err(here(format!(
                "{key} = {v}: a time in seconds must be finite and above 0"
            )));
        }
    }
    if let Some(a) = &spec.algorithm
        && !["sorted", "jacobi"].contains(&a.as_str())
    {
        return Err(here(format!(
            "algorithm = \"{a}\" is neither sorted nor jacobi"
        )));
    }
    let mut metrics = Vec::new();
    for m in &spec.metrics {
        let expr = Expr::parse(&m.expr).map_err(|e| here(format!("metric '{}': {e}", m.name)))?;
        let when = m
            .when
            .as_deref()
            .map(Expr::parse)
            .transpose()
            .map_err(|e| here(format!("metric '{}', when: {e}", m.name)))?;
        const REDUCE: [&str; 9] = [
            "max",
            "min",
            "mean",
            "rms",
            "final",
            "first",
            "at",
            "time_of_max",
            "time_of_min",
        ];
        if !REDUCE.contains(&m.reduce.as_str()) {
            return Err(here(format!(
                "metric '{}': reduce = \"{}\" is none of {}",
                m.name,
                m.reduce,
                REDUCE.join(", ")
            )));
        }
        if (m.reduce == "at") != m.at.is_some() {
            return Err(here(format!(
                "metric '{}': `at` (a time in s) goes with reduce = \"at\", and only with it",
                m.name
            )));
        }
        if !["max", "min", "mean", "sum"].contains(&m.lanes.as_str()) {
            return Err(here(format!(
                "metric '{}': lanes = \"{}\" is none of max, min, mean, sum",
                m.name, m.lanes
            )));
        }
        if let Some([t0, t1]) = m.window
            && !(t0.is_finite() && t1.is_finite() && t0 <= t1)
        {
            return Err(here(format!(
                "metric '{}': window = [{t0}, {t1}] is not a finite interval t0 <= t1",
                m.name
            )));
        }
        metrics.push((m.clone(), expr, when));
    }
    let mut names: Vec<&str> = Vec::new();
    for name in spec
        .metrics
        .iter()
        .map(|m| &m.name)
        .chain(spec.derived.iter().map(|d| &d.name))
    {
        if names.contains(&name.as_str()) {
            return Err(here(format!("two metrics are named '{name}'")));
        }
        names.push(name);
    }
    let mut derived = Vec::new();
    for d in &spec.derived {
        let e = Expr::parse(&d.expr).map_err(|e| here(format!("derived '{}': {e}", d.name)))?;
        derived.push((d.name.clone(), e));
    }
    for h in &spec.heatmaps {
        if !names.contains(&h.z.as_str()) {
            return Err(here(format!(
                "heatmap of '{}': no metric named '{}'",
                h.x, h.z
            )));
        }
        if !["max", "min"].contains(&h.best.as_str()) {
            return Err(here(format!(
                "heatmap of '{}': best = \"{}\" is neither max nor min",
                h.z, h.best
            )));
        }
    }
    for p in &spec.plots {
        for y in &p.y {
            if !names.contains(&y.as_str()) {
                return Err(here(format!("plot of '{}': no metric named '{y}'", p.x)));
            }
        }
    }
    Ok(Sweep {
        file,
        spec,
        system,
        out,
        fmu_dirs,
        metrics,
        derived,
    })
}
