//! Reading the file `orchestrator run --timings FILE` writes.

use anyhow::{Context as _, Result, bail};
use std::path::Path;

/// Most components and steps a timings file may hold (it is ours, but a bound keeps a damaged
/// file from sizing anything): the orchestrator times at most 10^6 steps.
const MAX_COMPONENTS: usize = 4096;
const MAX_STEPS: usize = 1_000_000;

#[derive(Debug)]
pub struct Component {
    pub model_identifier: String,
    pub name: String,
}

#[derive(Debug)]
pub struct RunTimings {
    pub first_step_monotonic_ns: Option<u64>,
    pub loop_s: f64,
    pub plots_s: f64,
    pub simulated_s: f64,
    /// Communication steps of the run (also when its steps were not timed).
    pub steps: u64,
    pub components: Vec<Component>,
    /// Per step, per component (ns).
    pub step_ns: Vec<Vec<u64>>,
}

pub fn read(path: &Path) -> Result<RunTimings> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    parse(&text).with_context(|| format!("timings file {}", path.display()))
}

pub fn parse(text: &str) -> Result<RunTimings> {
    let mut t = RunTimings {
        first_step_monotonic_ns: None,
        loop_s: f64::NAN,
        plots_s: f64::NAN,
        simulated_s: f64::NAN,
        steps: 0,
        components: Vec::new(),
        step_ns: Vec::new(),
    };
    let mut lines = text.lines().enumerate();
    for (k, line) in lines.by_ref() {
        let line_no = k + 1;
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        if line == "step_ns" {
            break;
        }
        let (key, value) = line.split_once(' ').unwrap_or((line, ""));
        let number = || -> Result<f64> {
            value
                .parse()
                .with_context(|| format!("line {line_no}: {key} '{value}' is not a number"))
        };
        match key {
            "first_step_monotonic_ns" => {
                t.first_step_monotonic_ns = Some(
                    value
                        .parse()
                        .with_context(|| format!("line {line_no}: {key} '{value}'"))?,
                )
            }
            "loop_s" => t.loop_s = number()?,
            "plots_s" => t.plots_s = number()?,
            "simulated_s" => t.simulated_s = number()?,
            "steps" => {
                t.steps = value
                    .parse()
                    .with_context(|| format!("line {line_no}: steps '{value}' is not a count"))?
            }
            "component" => {
                let (id, name) = value
                    .split_once(' ')
                    .with_context(|| format!("line {line_no}: component needs an id and a name"))?;
                if t.components.len() == MAX_COMPONENTS {
                    bail!("line {line_no}: more than MAX_COMPONENTS = {MAX_COMPONENTS}");
                }
                t.components.push(Component {
                    model_identifier: id.to_owned(),
                    name: name.to_owned(),
                });
            }
            _ => {} // setup_s, timed_steps, ...: not needed here
        }
    }
    for (k, line) in lines {
        if t.step_ns.len() == MAX_STEPS {
            bail!("more than MAX_STEPS = {MAX_STEPS} step lines");
        }
        let row: Vec<u64> = line
            .split(' ')
            .map(|x| x.parse::<u64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("line {}: not a row of ns", k + 1))?;
        if row.len() != t.components.len() {
            bail!(
                "line {}: {} values for {} components",
                k + 1,
                row.len(),
                t.components.len()
            );
        }
        t.step_ns.push(row);
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_phases_components_and_steps() {
        let text = "# x\nfirst_step_monotonic_ns 12\nsetup_s 0.1\nloop_s 0.5\nplots_s 0.25\n\
                    simulated_s 1.5\ncomponent RobotPlant leader plant\ncomponent Main main\n\
                    step_ns\n10 20\n30 40\n";
        let t = parse(text).unwrap();
        assert_eq!(t.first_step_monotonic_ns, Some(12));
        assert_eq!((t.loop_s, t.plots_s, t.simulated_s), (0.5, 0.25, 1.5));
        assert_eq!(t.components[0].name, "leader plant");
        assert_eq!(t.components[1].model_identifier, "Main");
        assert_eq!(t.step_ns, vec![vec![10, 20], vec![30, 40]]);
    }

    #[test]
    fn a_row_of_the_wrong_width_is_an_error_naming_its_line() {
        let text = "component A a\nstep_ns\n1 2\n";
        let e = format!("{:#}", parse(text).unwrap_err());
        assert!(e.contains("line 3") && e.contains("2 values for 1"), "{e}");
    }
}
