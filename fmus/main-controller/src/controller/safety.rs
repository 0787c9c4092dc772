//! The MainController's reaction to the Safety block (issue 13): its speed scale lowers the
//! cruise speed of the segments started from now on, through the acceleration-limited schedule
//! (`ClockLimits::next_rate` brakes to a lowered cap at the bound, never faster), and its stop
//! holds both robots with stop code [`stop_code::SAFETY`] and the Safety's reason.

use super::{Inputs, MainController, stop_code};

impl MainController {
    /// Sets the Safety's speed scale for the next steps, capped to [0, 1] (a scale above 1 would
    /// raise the speed beyond V_EE; below 0 means stop moving, as 0); refuses a non-finite one.
    pub fn set_safety_speed_scale(&mut self, scale: f64) -> Result<(), String> {
        if !scale.is_finite() {
            return Err(format!("input safety_speed_scale = {scale} is not finite"));
        }
        self.safety_speed_scale = scale.clamp(0.0, 1.0);
        Ok(())
    }

    /// Stops the scan for the Safety: both robots hold at their measured poses, `stop_code` 4,
    /// `stop_reason` the Safety's reason (or, when the master leaves the String input
    /// unconnected, a pointer to the Safety's own `stop_reason` output). Does nothing once the run is already stopped or done
    /// (the first reason stays).
    pub fn stop_for_safety(&mut self, reason: &str, inputs: &Inputs) {
        if self.outputs.stopped || self.outputs.done {
            return;
        }
        // A master that does not connect String variables leaves the reason empty: say where
        // the full message is.
        let m = match reason.trim() {
            "" => "safety: the Safety block requested a stop (its stop_reason output names the \
                   two bodies, the distance and the time)"
                .to_owned(),
            given => format!("safety: {given}"),
        };
        self.warnings
            .push(format!("{m}; holding both robots at their measured poses"));
        self.outputs.stop_reason = m;
        self.outputs.stop_code = stop_code::SAFETY;
        self.outputs.stopped = true;
        self.hold_both(inputs);
        self.publish();
    }
}
