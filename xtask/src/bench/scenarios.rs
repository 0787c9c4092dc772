//! The scenarios as `orchestrator run` processes: real-time factor, set-up, plots, peak memory;
//! per component the time per step; the controllers' step latency.

use super::child::{self, ChildRun};
use super::stats::{self, percentile};
use super::timings::{self, RunTimings};
use anyhow::{Context as _, Result, bail};
use std::path::Path;
use std::process::Command;

/// One `orchestrator run` of a scenario, with its timings file read.
pub struct ScenarioRun {
    pub child: ChildRun,
    pub timings: RunTimings,
}

impl ScenarioRun {
    /// Process start (spawn) to the first doStep (s).
    pub fn setup_s(&self) -> f64 {
        self.timings.first_step_monotonic_ns.map_or(f64::NAN, |ns| {
            ns.saturating_sub(self.child.spawned_monotonic_ns) as f64 * 1e-9
        })
    }

    pub fn loop_real_time_factor(&self) -> f64 {
        self.timings.simulated_s / self.timings.loop_s
    }
}

/// Runs `system` once with `orchestrator run ... --timings`, in `work` (a fresh folder), with
/// `extra` options.
pub fn run_once(
    orchestrator: &Path,
    root: &Path,
    system: &Path,
    fmu_dir: &Path,
    work: &Path,
    extra: &[&str],
) -> Result<ScenarioRun> {
    let timings_file = work.join("timings.txt");
    let mut command = Command::new(orchestrator);
    // From the repository root: the examples name their scenario files relative to it.
    command
        .current_dir(root)
        .arg("run")
        .arg(system)
        .arg("--fmu-dir")
        .arg(fmu_dir)
        .arg("--out")
        .arg(work.join("out"))
        .arg("--quiet")
        .arg("--timings")
        .arg(&timings_file)
        .args(extra);
    let child = child::run(command)?;
    // 0: done, 5: stopped by the MainController (still a complete run to time).
    if !matches!(child.exit_code, Some(0 | 5)) {
        bail!(
            "orchestrator run {} exited with {:?}",
            system.display(),
            child.exit_code
        );
    }
    let timings = timings::read(&timings_file)?;
    Ok(ScenarioRun { child, timings })
}

/// Table row of the scenario figures over its runs.
pub fn scenario_row(name: &str, runs: &[ScenarioRun]) -> String {
    let of = |f: &dyn Fn(&ScenarioRun) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
    format!(
        "| {name} | {} | {} | {} | {} | {} |",
        stats::show(&of(&|r| r.loop_real_time_factor()), 1.0, 1),
        stats::show(&of(&|r| r.setup_s()), 1e3, 1),
        stats::show(&of(&|r| r.timings.plots_s), 1.0, 3),
        stats::show(&of(&|r| r.child.wall.as_secs_f64()), 1.0, 3),
        stats::show(&of(&|r| r.child.max_rss_bytes as f64), 1e-6, 1),
    )
}

pub const SCENARIO_HEADER: &str = "| scenario | simulation loop, real-time factor | set-up: process start to first step (ms) | default plots (s) | whole process (s) | peak memory (MB) |\n|---|---|---|---|---|---|";

/// Per component: mean ns per step of each run, shown as median (spread) over the runs, and
/// the median step of all runs pooled.
pub fn component_rows(runs: &[ScenarioRun]) -> Result<Vec<String>> {
    let first = runs.first().context("no runs")?;
    let mut rows = Vec::new();
    for (k, c) in first.timings.components.iter().enumerate() {
        let means: Vec<f64> = runs
            .iter()
            .map(|r| {
                let n = r.timings.step_ns.len().max(1) as f64;
                r.timings.step_ns.iter().map(|s| s[k] as f64).sum::<f64>() / n
            })
            .collect();
        let mut pooled: Vec<u64> = runs
            .iter()
            .flat_map(|r| r.timings.step_ns.iter().map(move |s| s[k]))
            .collect();
        pooled.sort_unstable();
        rows.push(format!(
            "| {} | {} | {} | {} |",
            c.name,
            c.model_identifier,
            stats::show(&means, 1e-3, 1),
            percentile(&pooled, 0.5).map_or("-".into(), |p| format!("{:.1}", p as f64 * 1e-3)),
        ));
    }
    Ok(rows)
}

pub const COMPONENT_HEADER: &str = "| component | FMU | mean per step (µs), median of runs (spread) | median step (µs) |\n|---|---|---|---|";

/// The FMU every 1 kHz loop on a real arm would not run: the simulated robot.
const PLANT: &str = "RobotPlant";

/// Step latency of each controller component and of their sum per step (the whole control
/// loop of the system), pooled over every step of every run: p50, p99.9 and max (µs).
pub fn latency_rows(runs: &[ScenarioRun]) -> Result<Vec<String>> {
    let first = runs.first().context("no runs")?;
    let controllers: Vec<usize> = first
        .timings
        .components
        .iter()
        .enumerate()
        .filter(|(_, c)| c.model_identifier != PLANT)
        .map(|(k, _)| k)
        .collect();
    let row = |label: &str, mut ns: Vec<u64>| {
        ns.sort_unstable();
        let us =
            |p: f64| percentile(&ns, p).map_or("-".into(), |v| format!("{:.1}", v as f64 * 1e-3));
        format!(
            "| {label} | {} | {} | {} | {} |",
            us(0.5),
            us(0.999),
            us(1.0),
            ns.len()
        )
    };
    let mut rows = Vec::new();
    for &k in &controllers {
        let ns = runs
            .iter()
            .flat_map(|r| r.timings.step_ns.iter().map(move |s| s[k]))
            .collect();
        let c = &first.timings.components[k];
        rows.push(row(&format!("{} ({})", c.name, c.model_identifier), ns));
    }
    let sums = runs
        .iter()
        .flat_map(|r| {
            let controllers = &controllers;
            r.timings
                .step_ns
                .iter()
                .map(move |s| controllers.iter().map(|&k| s[k]).sum::<u64>())
        })
        .collect();
    rows.push(row("**all controllers of the system, per step**", sums));
    // The same step of every run is the same computation (the runs are deterministic), while
    // what interrupts a run (the VM descheduled, an interrupt) strikes random steps: the
    // lowest of the runs at each step is the code's own latency, the interruptions removed.
    let steps = runs
        .iter()
        .map(|r| r.timings.step_ns.len())
        .min()
        .unwrap_or(0);
    let lowest = (0..steps)
        .map(|n| {
            runs.iter()
                .map(|r| {
                    controllers
                        .iter()
                        .map(|&k| r.timings.step_ns[n][k])
                        .sum::<u64>()
                })
                .min()
                .unwrap_or(0)
        })
        .collect();
    rows.push(row(
        "all controllers, per step, the lowest of the runs (interruptions removed)",
        lowest,
    ));
    Ok(rows)
}

pub const LATENCY_HEADER: &str = "| controller step (doStep + its get/set) | p50 (µs) | p99.9 (µs) | max (µs) | steps |\n|---|---|---|---|---|";
