//! Time scaling toward a desired error (thesis §4.2.7, eq. 4.11): v_des = v_curr · e_des / e_curr.
//!
//! Conditions (§4.2.7): no change in the last 0.05 s; not while the schedule accelerates or
//! decelerates (the start ramp, the look-ahead slowdown, or the ramp after a change); the error
//! is at least 10 % above or below the desired one. `e_curr` is the largest error seen while
//! cruising since the last change (so the error settles at or below e_des, the goal being to stay
//! under 1 mm). The new speed is a cruise target: the schedule reaches it within the acceleration
//! budget, waypoint by waypoint (the step-wise approach of Fig. 4.23).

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
    cruising_since_s: Option<f64>,
    peak_error_m: f64,
}

impl TimeScaler {
    pub fn new(config: TimeScalingConfig, t_start_s: f64) -> Self {
        Self {
            config,
            scale: 1.0,
            last_change_s: t_start_s,
            cruising_since_s: None,
            peak_error_m: 0.0,
        }
    }

    /// Feeds one sample; returns the new scale when it changes. `cruising` is true while the
    /// commanded speed is neither rising nor falling.
    pub fn update(&mut self, t_s: f64, error_m: f64, cruising: bool) -> Option<f64> {
        if !cruising || !error_m.is_finite() {
            self.cruising_since_s = None;
            self.peak_error_m = 0.0;
            return None;
        }
        let since = *self.cruising_since_s.get_or_insert(t_s);
        self.peak_error_m = self.peak_error_m.max(error_m);
        let c = &self.config;
        let observed_long_enough = t_s - since >= c.hold_s;
        let held_long_enough = t_s - self.last_change_s >= c.hold_s;
        if !(observed_long_enough && held_long_enough) || self.peak_error_m <= 0.0 {
            return None;
        }
        let ratio = self.peak_error_m / c.desired_error_m;
        if (ratio - 1.0).abs() < c.band {
            return None;
        }
        let new_scale = (self.scale / ratio).clamp(c.min_scale, c.max_scale);
        if (new_scale - self.scale).abs() <= 1e-12 * self.scale {
            return None;
        }
        self.scale = new_scale;
        self.last_change_s = t_s;
        self.cruising_since_s = None;
        self.peak_error_m = 0.0;
        Some(new_scale)
    }
}

impl TimeScaler {
    /// Dynamic state as numbers (scale, last change, cruising since or NaN, peak error).
    pub fn to_numbers(&self) -> [f64; 4] {
        [
            self.scale,
            self.last_change_s,
            self.cruising_since_s.unwrap_or(f64::NAN),
            self.peak_error_m,
        ]
    }

    pub fn from_numbers(&mut self, x: [f64; 4]) {
        self.scale = x[0];
        self.last_change_s = x[1];
        self.cruising_since_s = if x[2].is_nan() { None } else { Some(x[2]) };
        self.peak_error_m = x[3];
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
}
