//! Wall-clock time per component and communication step, for `orchestrator run --timings`.
//!
//! A component's time in a step is everything the master spends in its calls for that step:
//! its fmi2DoStep, then the fmi2Set*/fmi2Get* of the evaluation and recording at the new
//! communication point. The buffer is sized once before the loop, so timing allocates nothing
//! per step; disabled, it costs one branch per call.

use std::time::Instant;

/// Most steps one run times (8 bytes per step and component): 10^6 steps of 11 components are
/// 88 MB. Later steps run untimed; [`StepTimer::untimed_steps`] counts them.
pub const MAX_TIMED_STEPS: usize = 1_000_000;

/// Per-step, per-component nanoseconds of one run.
#[derive(Debug, Clone, Default)]
pub struct StepTimer {
    enabled: bool,
    components: usize,
    /// Row-major: step × component (ns).
    step_ns: Vec<u64>,
    /// ns spent so far in the step being timed, per component.
    current_ns: Vec<u64>,
    untimed_steps: u64,
}

impl StepTimer {
    /// A timer that measures nothing (the default run).
    pub fn disabled() -> Self {
        Self::default()
    }

    /// A timer for `components` components and up to `expected_steps` steps (capped at
    /// [`MAX_TIMED_STEPS`]).
    pub fn new(components: usize, expected_steps: u64) -> Self {
        let steps = expected_steps.min(MAX_TIMED_STEPS as u64) as usize;
        Self {
            enabled: true,
            components,
            step_ns: Vec::with_capacity(steps.saturating_mul(components)),
            current_ns: vec![0; components],
            untimed_steps: 0,
        }
    }

    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Runs `call` and adds its duration to `component`'s time in the current step.
    #[inline]
    pub(crate) fn time<R>(&mut self, component: usize, call: impl FnOnce() -> R) -> R {
        if !self.enabled {
            return call();
        }
        let start = Instant::now();
        let result = call();
        self.current_ns[component] += start.elapsed().as_nanos() as u64;
        result
    }

    /// Ends the current step: stores its times (while below the cap) and starts the next.
    pub(crate) fn end_step(&mut self) {
        if !self.enabled {
            return;
        }
        // Within the capacity reserved in `new`: extending never reallocates.
        if self.step_ns.len() + self.components <= self.step_ns.capacity() {
            self.step_ns.extend_from_slice(&self.current_ns);
        } else {
            self.untimed_steps += 1;
        }
        self.current_ns.fill(0);
    }

    /// Forgets what was timed since the last step ended (the initialization's calls).
    pub(crate) fn discard_step(&mut self) {
        self.current_ns.fill(0);
    }

    pub fn components(&self) -> usize {
        self.components
    }

    /// Number of steps timed.
    pub fn steps(&self) -> usize {
        self.step_ns.len().checked_div(self.components).unwrap_or(0)
    }

    /// The ns of every component in step `n` (0-based), in the plan's component order.
    pub fn step(&self, n: usize) -> &[u64] {
        &self.step_ns[n * self.components..(n + 1) * self.components]
    }

    /// Steps run after the buffer was full, not timed.
    pub fn untimed_steps(&self) -> u64 {
        self.untimed_steps
    }
}

/// The phases of one run besides the per-step times, for [`write_report`].
#[derive(Debug, Clone, Copy)]
pub struct RunPhases {
    /// CLOCK_MONOTONIC (ns) just before the first doStep ([`monotonic_ns`]).
    pub first_step_monotonic_ns: Option<u64>,
    /// From the call of `app::run` to the first doStep (s).
    pub setup_s: f64,
    /// The simulation loop, first doStep to last (s).
    pub loop_s: f64,
    /// Drawing the plots after the loop (s).
    pub plots_s: f64,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// Communication steps done.
    pub steps: u64,
}

/// Writes the `--timings` file: `key value` lines, then `step_ns` and one line per timed step
/// with each component's ns, in the order of the `component` lines. `components`: (FMU
/// modelIdentifier, component name) in the plan's order.
pub fn write_report(
    path: &std::path::Path,
    components: &[(&str, &str)],
    phases: &RunPhases,
    timer: &StepTimer,
) -> Result<(), String> {
    use std::io::Write;
    let fail = |e: std::io::Error| format!("cannot write the timings file {}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(fail)?;
    let mut out = std::io::BufWriter::new(file);
    writeln!(
        out,
        "# orchestrator run --timings: wall-clock times of one run"
    )
    .map_err(fail)?;
    if let Some(ns) = phases.first_step_monotonic_ns {
        writeln!(out, "first_step_monotonic_ns {ns}").map_err(fail)?;
    }
    writeln!(out, "setup_s {}", phases.setup_s).map_err(fail)?;
    writeln!(out, "loop_s {}", phases.loop_s).map_err(fail)?;
    writeln!(out, "plots_s {}", phases.plots_s).map_err(fail)?;
    writeln!(out, "simulated_s {}", phases.simulated_s).map_err(fail)?;
    writeln!(out, "steps {}", phases.steps).map_err(fail)?;
    writeln!(out, "timed_steps {}", timer.steps()).map_err(fail)?;
    writeln!(out, "untimed_steps {}", timer.untimed_steps()).map_err(fail)?;
    // One line each, `component <modelIdentifier> <name>`: the identifier is a C name, the
    // component's SSP name may hold spaces.
    for (model_identifier, name) in components {
        writeln!(out, "component {model_identifier} {name}").map_err(fail)?;
    }
    writeln!(out, "step_ns").map_err(fail)?;
    for n in 0..timer.steps() {
        let row = timer.step(n);
        for (k, ns) in row.iter().enumerate() {
            let separator = if k + 1 == row.len() { "\n" } else { " " };
            write!(out, "{ns}{separator}").map_err(fail)?;
        }
    }
    out.flush().map_err(fail)
}

/// CLOCK_MONOTONIC in ns: the clock every process on the machine shares, so a parent can
/// subtract the time it spawned a run from the time that run reports for its first step.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec; CLOCK_MONOTONIC exists on every Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_step_holds_the_time_of_its_calls_per_component() {
        let mut timer = StepTimer::new(2, 3);
        timer.time(0, || {
            std::thread::sleep(std::time::Duration::from_millis(2))
        });
        timer.discard_step();
        timer.time(1, || {
            std::thread::sleep(std::time::Duration::from_millis(2))
        });
        timer.end_step();
        timer.time(0, || ());
        timer.end_step();
        assert_eq!(timer.steps(), 2);
        // The discarded call is gone; the slept one is at least its 2 ms.
        assert!(timer.step(0)[0] < 1_000_000, "{:?}", timer.step(0));
        assert!(timer.step(0)[1] >= 2_000_000, "{:?}", timer.step(0));
        assert!(timer.step(1)[1] == 0);
    }

    #[test]
    fn steps_beyond_the_reserved_buffer_are_counted_not_stored() {
        let mut timer = StepTimer::new(3, 2);
        let capacity = timer.step_ns.capacity();
        for _ in 0..5 {
            timer.end_step();
        }
        assert_eq!(timer.steps(), capacity / 3);
        assert_eq!(timer.untimed_steps(), 5 - (capacity / 3) as u64);
        assert_eq!(timer.step_ns.capacity(), capacity, "never reallocates");
    }

    #[test]
    fn a_disabled_timer_records_nothing() {
        let mut timer = StepTimer::disabled();
        assert_eq!(timer.time(0, || 7), 7);
        timer.end_step();
        assert_eq!(timer.steps(), 0);
    }
}
