//! Time scaling toward a desired error (thesis §4.2.7, eq. 4.11): v_des = v_curr · e_des / e_curr.
//!
//! Conditions (§4.2.7): no change in the last 0.05 s; not while the schedule accelerates or
//! decelerates (the start ramp, the look-ahead slowdown, or the ramp after a change); the error
//! is at least 10 % above or below the desired one. `e_curr` is the error while cruising: the
//! largest error of a window of `hold_s` (so the error settles at or below e_des, the goal being
//! to stay under 1 mm), taken only once it has settled, i.e. once two successive windows' peaks
//! agree within half the band. Eq. 4.11 assumes the steady error proportional to the speed; the
//! peak of a window still inside the tracking transient after a speed change (longer than 0.05 s
//! for a soft joint controller) underestimates it after a rise and overestimates it after a fall,
//! which made the speed oscillate. The new speed is a cruise target: the schedule reaches it
//! within the acceleration budget, waypoint by waypoint (the step-wise approach of Fig. 4.23).
//!
//! Times are the master's communication points, which masters compute differently (t0 + n·h, or
//! a sum t += h: 1.441999999999952 for 1.442 after 1442 steps of 1 ms). A difference of two of
//! them that is 0.05 s on paper is then 0.05 s give or take a few ulps, and a plain
//! `t - since >= 0.05` lands a window's end a step early or late depending on the master. Both
//! time tests here ([`TimeScaler::update`]) hold within [`SAME_INSTANT_S`] (1 ns, a millionth of
//! the 1 ms step; far above the rounding of either form, far below any step): the window's end
//! and the hold time fall on the same communication point in every master.

use crate::controller::SAME_INSTANT_S;

/// Whether `elapsed_s` has reached `duration_s`, to within [`SAME_INSTANT_S`].
fn reached(elapsed_s: f64, duration_s: f64) -> bool {
    elapsed_s >= duration_s - SAME_INSTANT_S
}

/// Time-scaling settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScalingConfig {
    /// Desired error e_des (m); thesis 0.8 mm.
    pub desired_error_m: f64,
    /// Minimum time between two changes (s); thesis 0.05 s.
    pub hold_s: f64,
    /// Relative dead band; thesis 10 %.
    pub band: f64,
    /// Bounds on the speed scale (cruise speed / V_EE).
    pub min_scale: f64,
    pub max_scale: f64,
}

impl TimeScalingConfig {
    pub fn thesis(max_scale: f64) -> Self {
        Self {
            desired_error_m: 0.8e-3,
            hold_s: 0.05,
            band: 0.1,
            min_scale: 0.05,
            max_scale,
        }
    }
}

/// State of the time scaler of one clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScaler {
    pub config: TimeScalingConfig,
    /// Current speed scale (1 = V_EE).
    pub scale: f64,
    last_change_s: f64,
    /// Start of the current observation window while cruising.
    cruising_since_s: Option<f64>,
    /// Largest error of the current window (m).
    peak_error_m: f64,
    /// Largest error of the previous window of this cruise (m), NaN if none yet.
    previous_peak_error_m: f64,
}

impl TimeScaler {
    pub fn new(config: TimeScalingConfig, t_start_s: f64) -> Self {
        Self {
            config,
            scale: 1.0,
            last_change_s: t_start_s,
            cruising_since_s: None,
            peak_error_m: 0.0,
            previous_peak_error_m: f64::NAN,
        }
    }

    /// Feeds one sample; returns the new scale when it changes. `cruising` is true while the
    /// commanded speed is neither rising nor falling.
    pub fn update(&mut self, t_s: f64, error_m: f64, cruising: bool) -> Option<f64> {
        if !cruising || !error_m.is_finite() {
            self.restart_observation();
            return None;
        }
        let since = *self.cruising_since_s.get_or_insert(t_s);
        self.peak_error_m = self.peak_error_m.max(error_m);
        let c = self.config;
        if !reached(t_s - since, c.hold_s) {
            return None;
        }
        // A window is complete: compare it with the previous one, then start the next.
        let peak = self.peak_error_m;
        let previous = self.previous_peak_error_m;
        self.previous_peak_error_m = peak;
        self.cruising_since_s = Some(t_s);
        self.peak_error_m = 0.0;
        let settled = previous.is_finite() && (peak - previous).abs() <= 0.5 * c.band * previous;
        let held_long_enough = reached(t_s - self.last_change_s, c.hold_s);
        if !(settled && held_long_enough) || peak <= 0.0 {
            return None;
        }
        let ratio = peak / c.desired_error_m;
        if (ratio - 1.0).abs() < c.band {
            return None;
        }
        let new_scale = (self.scale / ratio).clamp(c.min_scale, c.max_scale);
        if (new_scale - self.scale).abs() <= 1e-12 * self.scale {
            return None;
        }
        self.scale = new_scale;
        self.last_change_s = t_s;
        self.restart_observation();
        Some(new_scale)
    }

    fn restart_observation(&mut self) {
        self.cruising_since_s = None;
        self.peak_error_m = 0.0;
        self.previous_peak_error_m = f64::NAN;
    }
}

impl TimeScaler {
    /// Dynamic state as numbers (scale, last change, window start or NaN, window peak error,
    /// previous window's peak error or NaN).
    pub fn to_numbers(&self) -> [f64; 5] {
        [
            self.scale,
            self.last_change_s,
            self.cruising_since_s.unwrap_or(f64::NAN),
            self.peak_error_m,
            self.previous_peak_error_m,
        ]
    }

    pub fn from_numbers(&mut self, x: [f64; 5]) {
        self.scale = x[0];
        self.last_change_s = x[1];
        self.cruising_since_s = if x[2].is_nan() { None } else { Some(x[2]) };
        self.peak_error_m = x[3];
        self.previous_peak_error_m = x[4];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_change_while_not_cruising_or_inside_the_band() {
        let mut ts = TimeScaler::new(TimeScalingConfig::thesis(4.0), 0.0);
        for k in 0..200 {
            assert_eq!(ts.update(k as f64 * 1e-3, 5e-3, false), None);
        }
        for k in 200..400 {
            assert_eq!(
                ts.update(k as f64 * 1e-3, 0.85e-3, true),
                None,
                "0.85 mm is within 10 % of 0.8 mm"
            );
        }
    }

    #[test]
    fn changes_are_spaced_by_the_hold_time() {
        let mut ts = TimeScaler::new(TimeScalingConfig::thesis(100.0), 0.0);
        let mut changes = vec![];
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            if ts.update(t, 0.4e-3, true).is_some() {
                changes.push(t);
            }
        }
        assert!(changes.len() >= 2);
        assert!(changes.windows(2).all(|w| w[1] - w[0] >= 0.05 - 1e-9));
    }

    /// A tracking transient after a speed change: the error rises towards 0.4 mm like a
    /// critically damped second-order system (w_n = 30 rad/s, settling ~0.2 s). Eq. 4.11 applied
    /// to the first window's peak would double the speed on an error still far below its steady
    /// value; the scaler waits until two windows agree, then scales by the settled error.
    #[test]
    fn waits_for_the_error_to_settle_before_scaling() {
        let mut ts = TimeScaler::new(TimeScalingConfig::thesis(100.0), 0.0);
        let omega = 30.0;
        let steady_m = 0.4e-3;
        let mut change = None;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let e = steady_m * (1.0 - (1.0 + omega * t) * (-omega * t).exp());
            if let Some(scale) = ts.update(t, e, true) {
                change = Some((t, scale, e));
                break;
            }
        }
        let (t, scale, e) = change.expect("the error stays at half the desired one: speed up");
        assert!(
            t >= 0.15,
            "decided at {t} s, inside the transient (error {e})"
        );
        assert!(
            (scale - 2.0).abs() < 0.1,
            "scale {scale}: the settled error is half the desired one"
        );
    }

    /// The time scaling of one error history under two representations of the same
    /// communication points: t0 + n·h (our orchestrator, libcosim) and a running sum t += h
    /// (OMSimulator). The decisions (when, and to which scale) must be the same; the times fed
    /// differ by rounding only.
    fn decisions(times: &[f64], error_m: impl Fn(usize) -> f64) -> Vec<(usize, f64)> {
        let mut ts = TimeScaler::new(TimeScalingConfig::thesis(100.0), times[0]);
        let mut out = vec![];
        for (k, &t) in times.iter().enumerate() {
            if let Some(scale) = ts.update(t, error_m(k), true) {
                out.push((k, scale));
            }
        }
        out
    }

    #[test]
    fn summed_and_multiplied_time_give_the_same_decisions() {
        let h = 1e-3;
        for t0 in [0.0, 0.293, 1.0] {
            let n = 2000;
            let multiplied: Vec<f64> = (0..n).map(|k| t0 + k as f64 * h).collect();
            let mut summed = Vec::with_capacity(n);
            let mut t = t0;
            for _ in 0..n {
                summed.push(t);
                t += h;
            }
            let rounding = multiplied
                .iter()
                .zip(&summed)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                rounding > 0.0 && rounding < 1e-12,
                "the two forms differ by rounding only ({rounding:e} s)"
            );
            // An error that steps down at each decision (the speed changed), so several
            // windows and holds are counted from communication points of both forms.
            for error in [0.4e-3, 1.3e-3] {
                let a = decisions(&multiplied, |_| error);
                let b = decisions(&summed, |_| error);
                assert!(a.len() >= 2, "t0 {t0}, error {error}: {a:?}");
                assert_eq!(a, b, "t0 {t0}, error {error}");
                // Windows of exactly 50 steps: the first decision after two windows.
                assert_eq!(a[0].0, 100, "t0 {t0}, error {error}: {a:?}");
            }
        }
    }

    /// Before the tolerance, a window whose end fell an ulp short of 0.05 s (here 53·h − 3·h,
    /// 0.049999999999999996 in doubles; in either form of time about 40 % of the windows of
    /// 50 steps of 1 ms do, at different points) was not complete and the decision came one
    /// step later.
    #[test]
    fn a_window_that_is_one_ulp_short_is_complete() {
        let h = 1e-3;
        assert!(53.0 * h - 3.0 * h < 0.05, "the doubles land an ulp short");
        assert!(reached(53.0 * h - 3.0 * h, 0.05));
        assert!(!reached(0.05 - 2e-9, 0.05));
    }

    #[test]
    fn a_pause_in_cruising_restarts_the_settling() {
        let mut ts = TimeScaler::new(TimeScalingConfig::thesis(100.0), 0.0);
        for k in 0..80 {
            assert_eq!(ts.update(k as f64 * 1e-3, 0.4e-3, true), None);
        }
        assert_eq!(ts.update(0.08, 0.4e-3, false), None);
        let first_change = (81..300)
            .map(|k| k as f64 * 1e-3)
            .find(|&t| ts.update(t, 0.4e-3, true).is_some())
            .expect("a settled error of half the desired one changes the speed");
        // cruising again from 0.081 s: two full windows of 0.05 s are needed
        assert!(
            (0.18..0.185).contains(&first_change),
            "first change at {first_change} s"
        );
    }
}
