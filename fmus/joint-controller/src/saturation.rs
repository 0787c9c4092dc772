//! Which saturation messages the FMU sends, free of FMI and of formatting.
//!
//! A message means something in any master only if it is about torques a step actually held:
//! masters evaluate outputs during initialization (libcosim in several passes, before every
//! input is consistent), and may read them more than once at one communication point. So the
//! judgement is made at each `doStep`, on the `saturated` flags of the outputs as last read
//! before it (those the master holds over the step), and never before the first `doStep`.
//!
//! Each transition of a joint from unsaturated (over the previous step, or before the first)
//! to saturated is a *start*. A start is reported at once unless a message about that joint
//! went out less than [`MESSAGE_INTERVAL_S`] of simulated time earlier; then it is counted, and
//! the count (with the times of the first and last such start) goes out with the joint's next
//! reported start, or on its own as a summary at the first step where the interval has passed,
//! or at the step that reaches the stop time. So a joint gets at most one message per
//! interval and no start goes unaccounted for (except those within one interval of the end of
//! a run without a stop time: the layer tells a block neither of fmi2Terminate nor of the last
//! step).

use fmi2_export::{BlockResult, StateReader, StateWriter};
use rigid_body::MAX_JOINTS;

/// At most one message per joint in this much simulated time, s.
pub const MESSAGE_INTERVAL_S: f64 = 0.1;

/// Times closer than this (relative to |t|, at least 1 s) are the same: the layer's tolerance on
/// communication points, so that 100 steps of 1 ms count as 0.1 s.
const TIME_TOLERANCE_RELATIVE: f64 = 1e-9;

/// Starts of one joint that were not reported one by one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Suppressed {
    pub count: u32,
    /// Time of the first and of the last of them, s.
    pub first_s: f64,
    pub last_s: f64,
}

/// One message to send.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Notice {
    /// The saturation of joint `joint` (0-based) starts with the step from `time_s`;
    /// `earlier`: the starts of that joint not reported since its last message.
    Start {
        joint: usize,
        time_s: f64,
        earlier: Option<Suppressed>,
    },
    /// Starts of joint `joint` not reported since its last message, sent when no reported
    /// start has carried them within the interval (or at the stop time).
    Summary {
        joint: usize,
        suppressed: Suppressed,
        time_s: f64,
    },
}

/// The per-joint memory behind the messages; part of the FMU state (`save` / `load`).
#[derive(Clone, Debug, PartialEq)]
pub struct SaturationLog {
    /// Saturated over the last step taken (false before the first).
    saturated: [bool; MAX_JOINTS],
    /// Time of the last message about the joint, s (−∞: none yet).
    last_message_s: [f64; MAX_JOINTS],
    /// Starts not reported since that message (count 0: none).
    suppressed: [Suppressed; MAX_JOINTS],
}

impl Default for SaturationLog {
    fn default() -> Self {
        Self::new()
    }
}

const NONE_SUPPRESSED: Suppressed = Suppressed {
    count: 0,
    first_s: 0.0,
    last_s: 0.0,
};

impl SaturationLog {
    /// No step taken yet, nothing reported.
    pub fn new() -> Self {
        Self {
            saturated: [false; MAX_JOINTS],
            last_message_s: [f64::NEG_INFINITY; MAX_JOINTS],
            suppressed: [NONE_SUPPRESSED; MAX_JOINTS],
        }
    }

    /// Whether joint `joint` was saturated over the last step taken.
    pub fn saturated(&self, joint: usize) -> bool {
        self.saturated.get(joint).copied().unwrap_or(false)
    }

    /// One communication step from `time_s`, held with `saturated` (one flag per joint of the
    /// robot; at most [`MAX_JOINTS`] are read). `final_step`: the step reaches the stop time,
    /// so every pending count goes out now. Calls `notify` for each message, at most one per
    /// joint. Allocates nothing.
    pub fn step(
        &mut self,
        time_s: f64,
        saturated: &[bool],
        final_step: bool,
        mut notify: impl FnMut(Notice),
    ) {
        let tolerance = TIME_TOLERANCE_RELATIVE * time_s.abs().max(1.0);
        for (joint, &now) in saturated.iter().enumerate().take(MAX_JOINTS) {
            let started = now && !self.saturated[joint];
            self.saturated[joint] = now;
            let interval_passed =
                time_s - self.last_message_s[joint] >= MESSAGE_INTERVAL_S - tolerance;
            let pending = self.suppressed[joint];
            if started && interval_passed {
                notify(Notice::Start {
                    joint,
                    time_s,
                    earlier: (pending.count > 0).then_some(pending),
                });
                self.last_message_s[joint] = time_s;
                self.suppressed[joint] = NONE_SUPPRESSED;
                continue;
            }
            if started {
                let s = &mut self.suppressed[joint];
                if s.count == 0 {
                    s.first_s = time_s;
                }
                s.count = s.count.saturating_add(1);
                s.last_s = time_s;
            }
            let pending = self.suppressed[joint];
            if pending.count > 0 && (interval_passed || final_step) {
                notify(Notice::Summary {
                    joint,
                    suppressed: pending,
                    time_s,
                });
                self.last_message_s[joint] = time_s;
                self.suppressed[joint] = NONE_SUPPRESSED;
            }
        }
    }

    /// Writes the memory for fmi2SerializeFMUstate.
    pub fn save(&self, out: &mut StateWriter<'_>) {
        for joint in 0..MAX_JOINTS {
            out.bool(self.saturated[joint]);
            out.f64(self.last_message_s[joint]);
            let s = self.suppressed[joint];
            out.u32(s.count);
            out.f64(s.first_s);
            out.f64(s.last_s);
        }
    }

    /// Reads what [`Self::save`] wrote.
    pub fn load(&mut self, input: &mut StateReader<'_>) -> BlockResult<()> {
        for joint in 0..MAX_JOINTS {
            self.saturated[joint] = input.bool()?;
            self.last_message_s[joint] = input.f64()?;
            self.suppressed[joint] = Suppressed {
                count: input.u32()?,
                first_s: input.f64()?,
                last_s: input.f64()?,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `flags[k]` (joint 1 only) over steps of `h` from 0; returns the notices with the
    /// step index at which each came. `stop_after`: the index of the step reaching the stop.
    fn run(flags: &[bool], h: f64, stop_after: Option<usize>) -> Vec<(usize, Notice)> {
        let mut log = SaturationLog::new();
        let mut notices = Vec::new();
        for (k, &f) in flags.iter().enumerate() {
            log.step(k as f64 * h, &[f], stop_after == Some(k), |n| {
                notices.push((k, n))
            });
        }
        notices
    }

    #[test]
    fn every_start_is_reported_when_starts_are_far_apart() {
        // Saturated at steps 0-1, 300-301 and 600 (1 ms steps): three starts, 0.3 s apart.
        let mut flags = vec![false; 700];
        for k in [0, 1, 300, 301, 600] {
            flags[k] = true;
        }
        let notices = run(&flags, 1e-3, None);
        let starts: Vec<_> = notices.iter().map(|(k, _)| *k).collect();
        assert_eq!(starts, [0, 300, 600], "{notices:?}");
        assert!(notices.iter().all(|(_, n)| matches!(
            n,
            Notice::Start {
                joint: 0,
                earlier: None,
                ..
            }
        )));
    }

    #[test]
    fn a_joint_that_stays_saturated_is_reported_once() {
        let notices = run(&[true; 500], 1e-3, Some(499));
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(matches!(notices[0], (0, Notice::Start { time_s, .. }) if time_s == 0.0));
    }

    #[test]
    fn chattering_is_rate_limited_and_every_start_is_counted() {
        // On and off every other step of 1 ms for 0.25 s: 125 starts, at 0, 2, 4, ... ms.
        let flags: Vec<bool> = (0..250).map(|k| k % 2 == 0).chain([false; 100]).collect();
        let notices = run(&flags, 1e-3, None);
        // Messages at 0 ms (start), 100 ms (start, with the 49 at 2..98 ms), 200 ms (start,
        // with 49 more), and a summary of the 24 at 202..248 ms once 300 ms have passed.
        let mut accounted = 0;
        for (_, notice) in &notices {
            match notice {
                Notice::Start { earlier, .. } => {
                    accounted += 1 + earlier.map_or(0, |s| s.count);
                }
                Notice::Summary { suppressed, .. } => accounted += suppressed.count,
            }
        }
        assert_eq!(accounted, 125, "{notices:?}");
        let at: Vec<usize> = notices.iter().map(|(k, _)| *k).collect();
        assert_eq!(at, [0, 100, 200, 300], "{notices:?}");
        match notices[1].1 {
            Notice::Start {
                joint: 0,
                time_s,
                earlier: Some(earlier),
            } => {
                assert!((time_s - 0.1).abs() < 1e-12);
                assert_eq!(earlier.count, 49);
                assert!((earlier.first_s - 0.002).abs() < 1e-12);
                assert!((earlier.last_s - 0.098).abs() < 1e-12);
            }
            other => panic!("expected a start carrying a count, got {other:?}"),
        }
        match notices[3].1 {
            Notice::Summary {
                suppressed, time_s, ..
            } => {
                assert_eq!(suppressed.count, 24);
                assert!((suppressed.first_s - 0.202).abs() < 1e-12);
                assert!((suppressed.last_s - 0.248).abs() < 1e-12);
                assert!((time_s - 0.3).abs() < 1e-12);
            }
            other => panic!("expected a summary, got {other:?}"),
        }
        // At most one message per joint per interval.
        for pair in notices.windows(2) {
            let t = |n: &Notice| match *n {
                Notice::Start { time_s, .. } | Notice::Summary { time_s, .. } => time_s,
            };
            assert!(t(&pair[1].1) - t(&pair[0].1) >= MESSAGE_INTERVAL_S - 1e-9);
        }
    }

    #[test]
    fn the_step_reaching_the_stop_time_reports_the_pending_count() {
        // Starts at 0, 10 and 20 ms (1 ms steps); the run stops after the step from 30 ms,
        // within the interval of the message at 0: the last step carries the count.
        let mut flags = [false; 31];
        for k in [0, 10, 20] {
            flags[k] = true;
        }
        let notices = run(&flags, 1e-3, Some(30));
        assert_eq!(notices.len(), 2, "{notices:?}");
        assert!(matches!(
            notices[0],
            (0, Notice::Start { earlier: None, .. })
        ));
        match notices[1] {
            (30, Notice::Summary { suppressed, .. }) => {
                assert_eq!(suppressed.count, 2);
                assert!((suppressed.first_s - 0.01).abs() < 1e-12);
                assert!((suppressed.last_s - 0.02).abs() < 1e-12);
            }
            other => panic!("expected a summary at the last step, got {other:?}"),
        }
        // Without a stop time the count waits for the interval to pass.
        assert_eq!(run(&flags, 1e-3, None).len(), 1);
    }

    #[test]
    fn joints_are_independent_and_entries_beyond_seven_are_ignored() {
        let mut log = SaturationLog::new();
        let mut notices = Vec::new();
        let mut flags = [false; 9];
        flags[2] = true;
        flags[8] = true;
        log.step(0.0, &flags, false, |n| notices.push(n));
        flags[4] = true;
        log.step(0.001, &flags, false, |n| notices.push(n));
        let joints: Vec<usize> = notices
            .iter()
            .map(|n| match *n {
                Notice::Start { joint, .. } | Notice::Summary { joint, .. } => joint,
            })
            .collect();
        assert_eq!(joints, [2, 4]);
        assert!(log.saturated(2) && log.saturated(4) && !log.saturated(0));
        assert!(!log.saturated(8));
    }
}
