//! Figures printed by other programs, read from their `key value` lines: the in-process
//! harness (the FMI boundary's cost) and the Python helper timing libcosim and fmpy.

use super::stats::{self, Spread};
use anyhow::{Context as _, Result, bail};

/// `boundary run <k> <mode> loop_s <s> ...` lines of fmi-boundary-bench: loop times per mode,
/// the per-run ratios shared-library / in-process, and whether every run recorded the same.
pub struct Boundary {
    pub in_process_s: Vec<f64>,
    pub shared_library_s: Vec<f64>,
    pub equal: bool,
}

pub fn parse_boundary(text: &str) -> Result<Boundary> {
    let mut b = Boundary {
        in_process_s: Vec::new(),
        shared_library_s: Vec::new(),
        equal: false,
    };
    let mut verdict = None;
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["boundary", "run", _, mode, "loop_s", s, ..] => {
                let s: f64 = s.parse().with_context(|| format!("in '{line}'"))?;
                match *mode {
                    "in-process" => b.in_process_s.push(s),
                    "shared-library" => b.shared_library_s.push(s),
                    other => bail!("unknown mode {other} in '{line}'"),
                }
            }
            ["boundary", "equal", v] => verdict = Some(*v == "true"),
            _ => {}
        }
    }
    b.equal = verdict.context("fmi-boundary-bench printed no 'boundary equal' line")?;
    if b.in_process_s.is_empty() || b.in_process_s.len() != b.shared_library_s.len() {
        bail!("fmi-boundary-bench printed unpaired runs");
    }
    Ok(b)
}

impl Boundary {
    /// Shared-library loop time over in-process loop time, run by run (paired: same load).
    pub fn ratios(&self) -> Vec<f64> {
        self.shared_library_s
            .iter()
            .zip(&self.in_process_s)
            .map(|(so, direct)| so / direct)
            .collect()
    }
}

/// One tool's runs of the Python helper: (loop s, whole s, steps × components) each.
#[derive(Default)]
pub struct ForeignRuns {
    pub loop_s: Vec<f64>,
    pub whole_s: Vec<f64>,
    pub fmu_steps: Vec<f64>,
    pub skipped: Option<String>,
}

impl ForeignRuns {
    /// ns per FMU step of each run: the loop's time over steps × components.
    pub fn ns_per_fmu_step(&self) -> Vec<f64> {
        self.loop_s
            .iter()
            .zip(&self.fmu_steps)
            .map(|(s, n)| s * 1e9 / n)
            .collect()
    }
}

/// `<tool> run <k> loop_s <s> whole_s <s> steps <n> components <c>` or `<tool> skipped <why>`.
pub fn parse_foreign(text: &str, tool: &str) -> Result<ForeignRuns> {
    let mut runs = ForeignRuns::default();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [
                t,
                "run",
                _,
                "loop_s",
                l,
                "whole_s",
                w,
                "steps",
                n,
                "components",
                c,
            ] if *t == tool => {
                let number =
                    |x: &str| -> Result<f64> { x.parse().with_context(|| format!("in '{line}'")) };
                runs.loop_s.push(number(l)?);
                runs.whole_s.push(number(w)?);
                runs.fmu_steps.push(number(n)? * number(c)?);
            }
            [t, "skipped", ..] if *t == tool => {
                runs.skipped = Some(line[tool.len() + " skipped ".len()..].to_owned());
            }
            _ => {}
        }
    }
    Ok(runs)
}

/// "a / b" of two sets of figures as the ratio of their medians.
pub fn median_ratio(a: &[f64], b: &[f64]) -> String {
    match (Spread::of(a), Spread::of(b)) {
        (Some(a), Some(b)) => format!("{:.3}", a.median / b.median),
        _ => "-".into(),
    }
}

/// `median (spread)` of ns figures shown in µs.
pub fn micros(ns: &[f64]) -> String {
    stats::show(ns, 1e-3, 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_lines_pair_runs_and_the_verdict() {
        let text = "boundary system x components 9 steps 10\n\
                    boundary run 1 in-process loop_s 0.2 rows 3\n\
                    boundary run 1 shared-library loop_s 0.25 rows 3\n\
                    boundary equal true\n";
        let b = parse_boundary(text).unwrap();
        assert!(b.equal);
        assert_eq!(b.ratios(), vec![1.25]);
        let unpaired = "boundary run 1 in-process loop_s 0.2 rows 3\nboundary equal true\n";
        assert!(parse_boundary(unpaired).is_err());
        assert!(parse_boundary("boundary run 1 in-process loop_s 0.2 rows 3\n").is_err());
    }

    #[test]
    fn foreign_lines_per_tool() {
        let text = "libcosim run 1 loop_s 0.3 whole_s 0.4 steps 1500 components 4\n\
                    fmpy skipped fmpy.ssp not importable: x\n";
        let l = parse_foreign(text, "libcosim").unwrap();
        assert_eq!(l.ns_per_fmu_step(), vec![0.3 * 1e9 / 6000.0]);
        let f = parse_foreign(text, "fmpy").unwrap();
        assert!(f.loop_s.is_empty());
        assert_eq!(f.skipped.as_deref(), Some("fmpy.ssp not importable: x"));
        assert_eq!(median_ratio(&[1.0], &[4.0]), "0.250");
        assert_eq!(median_ratio(&[], &[4.0]), "-");
    }
}
