//! Speed schedule along the waypoints (thesis §4.2.3, §4.2.4, §4.2.8, §6).
//!
//! Every segment command has zero boundary accelerations (§4.2.3) and a duration
//! `T = 2 d / (v0 + v1)`. For the quintic (and the septic, zero boundary jerk) the
//! TrajectoryGenerator's unique solution is then the polynomial whose speed goes from `v0` to
//! `v1` along a smoothstep, monotone, so the acceleration is continuous (zero at every waypoint)
//! and peaks at `c · |v1 − v0| / T` mid-segment, `c` = 1.5 (quintic) or 1.875 (septic).
//! With `T = 2d/(v0+v1)` the peak is `c · |v1² − v0²| / (2 d)`: the bound `|a| ≤ a_max` is the
//! budget `|v1² − v0²| ≤ 2 a_max d / c` per segment. The speed at each waypoint is then:
//! accelerate from rest at the budget (§4.2.4: zero speed at the start, continuous
//! acceleration: the thesis's modified trapezoid), cruise, and slow down in time for every later
//! stop (the look-ahead of §4.2.8): the speed at waypoint i never exceeds the speed from which
//! the robot can still stop, within the budget, at the next place it must stop (the phase end,
//! or for a conventional follower the leader's last reached waypoint).
//!
//! The schedule is in terms of a progress rate `w` (m/s of the clock's progress parameter);
//! each robot's speed is `w · |velocity_per_progress|`.

use crate::track::Track;

/// Share of `a_max` given to the along-path acceleration on a curved segment; the rest covers the
/// normal acceleration v²κ (capped at [`NORMAL_SHARE`]), so `|a| ≤ a_max` in 3-D:
/// √(0.95² + 0.3²) ≈ 0.996. Straight segments use the whole bound.
pub const TANGENTIAL_SHARE: f64 = 0.95;
/// Share of `a_max` allowed for the normal acceleration at the cruise speed.
pub const NORMAL_SHARE: f64 = 0.3;
/// Turn of the path tangent over a segment (rad) below which it counts as straight and the whole
/// bound is given to the along-path acceleration.
pub const STRAIGHT_TURN_RAD: f64 = 1e-6;

/// The TrajectoryGenerator profile the segments are issued for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    Quintic,
    Septic,
}

impl Profile {
    pub fn parse(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "quintic" => Some(Self::Quintic),
            "septic" => Some(Self::Septic),
            _ => None,
        }
    }

    /// Peak acceleration over mean acceleration for a speed change with zero boundary accelerations.
    pub fn peak_factor(self) -> f64 {
        match self {
            Self::Quintic => 1.5,
            Self::Septic => 1.875,
        }
    }

    /// Peak acceleration of a rest-to-rest move of distance d in time T, in units of d/T².
    pub fn rest_to_rest_factor(self) -> f64 {
        match self {
            Self::Quintic => 10.0 / 3f64.sqrt(),
            Self::Septic => 7.513_188_404_399_29,
        }
    }

    /// Peak speed of a rest-to-rest move of distance d in time T, in units of d/T.
    pub fn rest_to_rest_speed_factor(self) -> f64 {
        match self {
            Self::Quintic => 1.875,
            Self::Septic => 2.1875,
        }
    }

    /// Duration (s) of a rest-to-rest move over `d_m` whose peak acceleration is at most
    /// `a_max_m_s2` and whose peak speed is at most `v_max_m_s`.
    pub fn rest_to_rest_duration(self, d_m: f64, a_max_m_s2: f64, v_max_m_s: f64) -> f64 {
        let by_acceleration = (self.rest_to_rest_factor() * d_m / a_max_m_s2).sqrt();
        let by_speed = self.rest_to_rest_speed_factor() * d_m / v_max_m_s;
        by_acceleration.max(by_speed)
    }

    /// Speed (fraction of the start speed) of a stop from speed v0 with zero boundary
    /// accelerations at normalised time `tau` in [0, 1]: one minus the speed smoothstep.
    pub fn stopping_speed_fraction(self, tau: f64) -> f64 {
        let t = tau.clamp(0.0, 1.0);
        let step = match self {
            Self::Quintic => t * t * (3.0 - 2.0 * t),
            Self::Septic => t * t * t * (10.0 - 15.0 * t + 6.0 * t * t),
        };
        1.0 - step
    }

    /// Share of a stop's travel still ahead at normalised time `tau` in [0, 1] (zero boundary
    /// accelerations): the integral of [`Profile::stopping_speed_fraction`] from `tau` to 1 over
    /// its integral from 0 to 1 (one half).
    pub fn stopping_travel_remaining(self, tau: f64) -> f64 {
        let t = tau.clamp(0.0, 1.0);
        // Travel covered: ∫0^t (1 - S) = t - ∫0^t S, normalised by ∫0^1 (1 - S) = 1/2.
        let integral_s = match self {
            Self::Quintic => t * t * t - 0.5 * t * t * t * t,
            Self::Septic => 2.5 * t.powi(4) - 3.0 * t.powi(5) + t.powi(6),
        };
        1.0 - 2.0 * (t - integral_s)
    }

    /// Mean-velocity term of a start acceleration: the Hermite blend of (v0, a0) to (v1, 0)
    /// over T covers (v0 + v1) T / 2 + k a0 T² with this k.
    pub fn start_acceleration_travel_factor(self) -> f64 {
        match self {
            Self::Quintic => 1.0 / 12.0,
            Self::Septic => 0.1,
        }
    }

    /// Largest change of v² (m²/s²) over distance `d_m` with peak acceleration `a_m_s2`.
    pub fn speed_squared_budget(self, a_m_s2: f64, d_m: f64) -> f64 {
        2.0 * a_m_s2 * d_m / self.peak_factor()
    }

    /// Segment duration (s) for boundary speeds v0, v1 (m/s) over distance `d_m`, starting with
    /// acceleration `a0_m_s2` along the path (zero at waypoints; non-zero when a switch continues
    /// a running segment). The speed then follows the Hermite blend of (v0, a0) to (v1, 0), whose
    /// mean is (v0+v1)/2 + c·a0·T (c = 1/12 quintic, 1/10 septic): T solves d = T·mean.
    /// A move from rest to rest takes the time that keeps its peak acceleration within
    /// `a_max_m_s2` and its peak speed within `v_max_m_s`.
    pub fn segment_duration(
        self,
        d_m: f64,
        v0: f64,
        v1: f64,
        a0_m_s2: f64,
        a_max_m_s2: f64,
        v_max_m_s: f64,
    ) -> f64 {
        let mean = 0.5 * (v0 + v1);
        if mean <= 1e-9 {
            return self.rest_to_rest_duration(d_m, a_max_m_s2, v_max_m_s);
        }
        let c = a0_m_s2 * self.start_acceleration_travel_factor();
        let disc = mean * mean + 4.0 * c * d_m;
        if disc > 0.0 {
            2.0 * d_m / (mean + disc.sqrt())
        } else {
            d_m / mean
        }
    }
}

/// Speed and acceleration limits of one robot (§6: leader and follower may differ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Cruise speed V_EE of the end effector (m/s).
    pub speed_m_s: f64,
    /// Bound on the end-effector acceleration magnitude (m/s²).
    pub acceleration_m_s2: f64,
}

impl MotionLimits {
    pub const THESIS: MotionLimits = MotionLimits {
        speed_m_s: 0.5,
        acceleration_m_s2: 10.0,
    };

    /// Slowest cruise speed accepted (m/s): below it a 0.03 m waypoint segment takes more than
    /// 30 s and the stall timeout, tolerances and time steps lose their meaning.
    pub const MIN_SPEED_M_S: f64 = 1e-3;
    /// Fastest cruise speed accepted (m/s): several times what any arm we model reaches at the
    /// tool (Panda: 1.7 m/s Cartesian); above it a value is a typo, not a scan.
    pub const MAX_SPEED_M_S: f64 = 10.0;
    /// Smallest acceleration bound accepted (m/s²).
    pub const MIN_ACCELERATION_M_S2: f64 = 1e-2;
    /// Largest acceleration bound accepted (m/s²): 100 g.
    pub const MAX_ACCELERATION_M_S2: f64 = 1e3;

    /// Checks a speed (m/s) and an acceleration bound (m/s²) against the documented range; the
    /// error names `speed_name` / `acceleration_name` and the value. Nothing is replaced.
    pub fn checked(
        speed_m_s: f64,
        acceleration_m_s2: f64,
        speed_name: &str,
        acceleration_name: &str,
    ) -> Result<Self, String> {
        check_range(
            speed_m_s,
            Self::MIN_SPEED_M_S,
            Self::MAX_SPEED_M_S,
            speed_name,
            "m/s",
        )?;
        check_range(
            acceleration_m_s2,
            Self::MIN_ACCELERATION_M_S2,
            Self::MAX_ACCELERATION_M_S2,
            acceleration_name,
            "m/s2",
        )?;
        Ok(Self {
            speed_m_s,
            acceleration_m_s2,
        })
    }
}

fn check_range(value: f64, min: f64, max: f64, name: &str, unit: &str) -> Result<(), String> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(format!(
            "{name} = {value} {unit} cannot be honoured: it must be finite and within [{min}, {max}] {unit}"
        ))
    }
}

/// Limits of one clock (a progress parameter driving one or two tracks), precomputed.
#[derive(Debug, Clone)]
pub struct ClockLimits {
    pub profile: Profile,
    /// Progress rate per unit speed scale at each waypoint (m/s): the most restrictive robot's
    /// V_EE / |velocity_per_progress|. Time scaling multiplies it by its scale.
    pub cruise_at_unit_scale: Vec<f64>,
    /// Curvature cap on the progress rate at each waypoint (m/s).
    pub curvature_cap: Vec<f64>,
    /// Effective along-path acceleration of the progress parameter per segment (m/s²).
    pub acceleration: Vec<f64>,
    /// Stopping budget: Σ over the segments from waypoint i to the end of the v² budgets (m²/s²).
    stop_budget: Vec<f64>,
}

impl ClockLimits {
    /// Limits for a clock driving `tracks`, each with its robot's limits. Every track has the
    /// clock's progress parameter.
    /// `margin_m`: progress a segment may lose at its start (the hit happens up to the tolerance
    /// before the waypoint, the bump adds one step of travel); the stopping budget leaves it out
    /// so the robot can always stop at the end within the bound.
    /// `timed[i]`: waypoint i is passed on time (a split of the start-to-end profile, not a
    /// waypoint the tool must hit), so a segment starting there starts exactly on it and its
    /// stopping budget needs no margin.
    pub fn new(
        profile: Profile,
        tracks: &[(&Track, MotionLimits)],
        margin_m: f64,
        timed: &[bool],
    ) -> Self {
        let n = tracks[0].0.waypoints.len();
        let master = tracks[0].0;
        let mut cruise = vec![f64::INFINITY; n];
        let mut curvature_cap = vec![f64::INFINITY; n];
        let mut acceleration = vec![f64::INFINITY; n - 1];
        for (track, limits) in tracks {
            assert_eq!(
                track.waypoints.len(),
                n,
                "tracks of one clock have the same waypoint count"
            );
            for i in 0..n {
                let gain = track.velocity_per_progress[i].norm().max(1e-12);
                cruise[i] = cruise[i].min(limits.speed_m_s / gain);
                let kappa = track.curvature_per_m[i];
                if kappa > 1e-9 {
                    curvature_cap[i] = curvature_cap[i]
                        .min((NORMAL_SHARE * limits.acceleration_m_s2 / kappa).sqrt() / gain);
                }
            }
            for (k, a) in acceleration.iter_mut().enumerate() {
                // robot speed ≈ w · d_robot / d_progress, so its v² budget maps to the clock's by (d_progress/d_robot)².
                let ratio = master.progress_segment_m(k) / track.segment_m[k].max(1e-12);
                // A straight segment has no normal acceleration: the whole bound is along it.
                let turn =
                    track.curvature_per_m[k].max(track.curvature_per_m[k + 1]) * track.segment_m[k];
                let share = if turn < STRAIGHT_TURN_RAD {
                    1.0
                } else {
                    TANGENTIAL_SHARE
                };
                *a = a.min(share * limits.acceleration_m_s2 * ratio);
            }
        }
        let mut stop_budget = vec![0.0; n];
        for k in (0..n - 1).rev() {
            let d = master.progress_segment_m(k);
            let d_safe = if timed.get(k).copied().unwrap_or(false) {
                d
            } else {
                (d - margin_m).max(0.5 * d)
            };
            stop_budget[k] =
                stop_budget[k + 1] + profile.speed_squared_budget(acceleration[k], d_safe);
        }
        Self {
            profile,
            cruise_at_unit_scale: cruise,
            curvature_cap,
            acceleration,
            stop_budget,
        }
    }

    /// Highest progress rate at waypoint `i` from which the clock can still stop at `barrier` (≥ i).
    pub fn stop_cap(&self, i: usize, barrier: usize) -> f64 {
        (self.stop_budget[i] - self.stop_budget[barrier])
            .max(0.0)
            .sqrt()
    }

    /// Progress rate to command at waypoint `i + 1` when the segment from `i` starts at rate `w0`
    /// with `d_m` of progress left, cruise scale `scale`, and a stop required at `barrier`.
    pub fn next_rate(&self, i: usize, w0: f64, d_m: f64, scale: f64, barrier: usize) -> f64 {
        let j = i + 1;
        let budget = self.profile.speed_squared_budget(self.acceleration[i], d_m);
        let up = (w0 * w0 + budget).sqrt();
        let down = (w0 * w0 - budget).max(0.0).sqrt();
        let cap = (scale * self.cruise_at_unit_scale[j])
            .min(self.curvature_cap[j])
            .min(self.stop_cap(j, barrier.max(j)));
        // If a cap fell faster than the budget allows (time scaling, a moving barrier), brake at the bound.
        up.min(cap).max(down)
    }

    /// The whole schedule at a constant scale with a stop only at the end: the rates the
    /// runtime rule produces when nothing interferes.
    pub fn plan(&self, track: &Track, scale: f64) -> Vec<f64> {
        let last = track.last();
        let mut w = vec![0.0; last + 1];
        for i in 0..last {
            w[i + 1] = self.next_rate(i, w[i], track.progress_segment_m(i), scale, last);
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn septic_rest_to_rest_factor_is_the_peak_of_its_second_derivative() {
        // s(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷
        let peak = (0..=200_000)
            .map(|k| k as f64 / 200_000.0)
            .map(|t: f64| {
                420.0 * t.powi(2) - 1680.0 * t.powi(3) + 2100.0 * t.powi(4) - 840.0 * t.powi(5)
            })
            .fold(0.0, f64::max);
        assert!((peak - Profile::Septic.rest_to_rest_factor()).abs() < 1e-6);
    }
}
