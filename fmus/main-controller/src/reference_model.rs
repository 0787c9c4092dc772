//! The translational reference the TrajectoryGenerator produces for a segment we issued (per
//! base-frame axis the unique quintic, or septic with zero boundary jerk, through the boundary
//! states; before the start the start state, after the end the end state, as the TG does).
//! The controller uses it to continue the running segment's velocity and acceleration exactly
//! when it switches (so the reference stays C² across the hit), not to replace the TG.

use crate::schedule::Profile;
use crate::segment::SegmentCommand;
use nalgebra::{Matrix4, Vector3, Vector4};

/// Position (m), velocity (m/s) and acceleration (m/s²) of the reference at `t_s`.
pub fn linear_state(
    seg: &SegmentCommand,
    profile: Profile,
    t_s: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let tt = seg.duration_s;
    let s = ((t_s - seg.t0_s) / tt).clamp(0.0, 1.0);
    let mut p = Vector3::zeros();
    let mut v = Vector3::zeros();
    let mut a = Vector3::zeros();
    for k in 0..3 {
        let c = coefficients(
            profile,
            [
                seg.start.translation.vector[k],
                seg.start_v[k] * tt,
                seg.start_a[k] * tt * tt,
            ],
            [
                seg.end.translation.vector[k],
                seg.end_v[k] * tt,
                seg.end_a[k] * tt * tt,
            ],
        );
        let (mut x, mut dx, mut ddx) = (0.0, 0.0, 0.0);
        for j in (0..8).rev() {
            x = x * s + c[j];
            if j >= 1 {
                dx = dx * s + j as f64 * c[j];
            }
            if j >= 2 {
                ddx = ddx * s + (j * (j - 1)) as f64 * c[j];
            }
        }
        p[k] = x;
        v[k] = dx / tt;
        a[k] = ddx / (tt * tt);
    }
    (p, v, a)
}

/// The reference the running segment stands for at `t_s`, continued past its end: the TG holds
/// the end pose after the end, but when the switch to the next segment falls a fraction of a
/// communication step after it (the hit came just before the end), the path the tool follows
/// goes on at the end velocity; starting the next segment from the held end pose would drop that
/// travel at every waypoint (a stall of up to one step, which resets the tracking lag at speed).
/// Past the end: the end state advanced at constant acceleration.
pub fn continued_state(
    seg: &SegmentCommand,
    profile: Profile,
    t_s: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let t_end = seg.t0_s + seg.duration_s;
    let (p, v, a) = linear_state(seg, profile, t_s.min(t_end));
    let dt = (t_s - t_end).max(0.0);
    (p + v * dt + a * (0.5 * dt * dt), v + a * dt, a)
}

/// Largest |acceleration| (units of `d_m` per s²) of the scalar law from 0 at rate `v0`,
/// acceleration `a0` to `d_m` at rate `v1`, acceleration 0, over `duration_s`: the along-path
/// profile of a segment. Sampled at 1/256 of the duration (the acceleration is a polynomial of
/// degree 3 or 5: the sampled peak is within 1e-5 of the true one).
pub fn peak_acceleration(
    profile: Profile,
    d_m: f64,
    v0: f64,
    v1: f64,
    a0: f64,
    duration_s: f64,
) -> f64 {
    let t = duration_s;
    let c = coefficients(profile, [0.0, v0 * t, a0 * t * t], [d_m, v1 * t, 0.0]);
    let mut peak: f64 = 0.0;
    for k in 0..=256 {
        let s = k as f64 / 256.0;
        let mut dd = 0.0;
        for j in (2..8).rev() {
            dd = dd * s + (j * (j - 1)) as f64 * c[j];
        }
        peak = peak.max(dd.abs());
    }
    peak / (t * t)
}

/// Coefficients in normalised time of the polynomial with the given value, first and second
/// s-derivative at s = 0 and s = 1 (and zero third derivative at both ends for the septic).
fn coefficients(profile: Profile, start: [f64; 3], end: [f64; 3]) -> [f64; 8] {
    let mut c = [0.0; 8];
    c[0] = start[0];
    c[1] = start[1];
    c[2] = 0.5 * start[2];
    match profile {
        Profile::Quintic => {
            let (d, v0, v1, a0, a1) = (end[0] - start[0], start[1], end[1], start[2], end[2]);
            c[3] = 10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
            c[4] = -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
            c[5] = 6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
        }
        Profile::Septic => {
            // c3 = 0 (zero start jerk); c4..c7 from value, rate, accel and zero jerk at s = 1.
            let base = [c[0] + c[1] + c[2], c[1] + 2.0 * c[2], 2.0 * c[2], 0.0];
            let m = Matrix4::new(
                1.0, 1.0, 1.0, 1.0, //
                4.0, 5.0, 6.0, 7.0, //
                12.0, 20.0, 30.0, 42.0, //
                24.0, 60.0, 120.0, 210.0,
            );
            let rhs = Vector4::new(
                end[0] - base[0],
                end[1] - base[1],
                end[2] - base[2],
                -base[3],
            );
            let x = m.lu().solve(&rhs).expect("constant invertible matrix");
            c[4..8].copy_from_slice(x.as_slice());
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use crate::segment::Twist;

    #[test]
    fn boundary_states_are_met_for_both_profiles() {
        let start = pose_from_p_rpy([0.1, 0.2, 0.3], [0.0; 3]);
        let end = pose_from_p_rpy([0.13, 0.19, 0.35], [0.0; 3]);
        let tw0 = Twist {
            v_m_s: Vector3::new(0.3, -0.1, 0.2),
            omega_rad_s: Vector3::zeros(),
        };
        let tw1 = Twist {
            v_m_s: Vector3::new(0.5, 0.0, 0.4),
            omega_rad_s: Vector3::zeros(),
        };
        let mut seg = SegmentCommand::moving(2.0, 0.09, start, tw0, end, tw1);
        seg.start_a = Vector3::new(1.0, 2.0, -3.0);
        for profile in [Profile::Quintic, Profile::Septic] {
            let (p0, v0, a0) = linear_state(&seg, profile, 2.0);
            let (p1, v1, a1) = linear_state(&seg, profile, 2.09);
            assert!(
                (p0 - start.translation.vector).norm() < 1e-12
                    && (v0 - tw0.v_m_s).norm() < 1e-9
                    && (a0 - seg.start_a).norm() < 1e-6
            );
            assert!(
                (p1 - end.translation.vector).norm() < 1e-12
                    && (v1 - tw1.v_m_s).norm() < 1e-9
                    && a1.norm() < 1e-6
            );
        }
    }

    #[test]
    fn continued_state_goes_on_at_the_end_velocity() {
        let start = pose_from_p_rpy([0.0, 0.0, 0.0], [0.0; 3]);
        let end = pose_from_p_rpy([0.03, 0.0, 0.0], [0.0; 3]);
        let tw = Twist {
            v_m_s: Vector3::new(1.0, 0.0, 0.0),
            omega_rad_s: Vector3::zeros(),
        };
        let seg = SegmentCommand::moving(1.0, 0.03, start, tw, end, tw);
        let (p_in, _, _) = continued_state(&seg, Profile::Quintic, 1.01);
        let (q_in, _, _) = linear_state(&seg, Profile::Quintic, 1.01);
        assert!(
            (p_in - q_in).norm() < 1e-15,
            "inside the segment: its own state"
        );
        // 0.7 ms past the end at 1 m/s: 0.7 mm further, where the held end pose would lose it
        let (p, v, _) = continued_state(&seg, Profile::Quintic, 1.0307);
        assert!(
            (p.x - 0.0307).abs() < 1e-12 && (v.x - 1.0).abs() < 1e-9,
            "{p} {v}"
        );
        let (held, _, _) = linear_state(&seg, Profile::Quintic, 1.0307);
        assert!((held.x - 0.03).abs() < 1e-12);
    }
}
