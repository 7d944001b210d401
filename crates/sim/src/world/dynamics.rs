//! The motion model of eqs. 1-3: one Euler step, speed and heading first, then position.

use crate::config::SideConfig;

/// Floats in one UAV's action: (u_v, u_alpha), each normalised to [-1, 1] and scaled to
/// the limits of eq. 2 (docs/model.md §1). Every action buffer is this many per agent.
pub const ACTION_DIM: usize = 2;

/// The state Q = (x, y, v, alpha) of one UAV (eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct UavState {
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Speed v (m/s).
    pub v: f64,
    /// Heading alpha from +x, counter-clockwise positive (rad); not wrapped.
    pub heading: f64,
}

/// One side's kinematic limits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    /// Speed range [lo, hi] (m/s).
    pub speed: [f64; 2],
    /// Linear acceleration range (m/s^2).
    pub a_v: [f64; 2],
    /// Angular acceleration / heading rate range (rad/s^2).
    pub a_alpha: [f64; 2],
}

impl Limits {
    /// The limits of one side of a scenario.
    pub fn of_side(side: &SideConfig) -> Self {
        Limits {
            speed: side.speed_range,
            a_v: side.a_v_range,
            a_alpha: side.a_alpha_range,
        }
    }

    /// Maps a policy output in [-1, 1]^2 to accelerations inside the limits (docs/model.md §2).
    /// Values outside [-1, 1] are clipped.
    pub fn scale_normalised(&self, u_v: f64, u_alpha: f64) -> (f64, f64) {
        (lerp_unit(self.a_v, u_v), lerp_unit(self.a_alpha, u_alpha))
    }
}

fn lerp_unit(range: [f64; 2], u: f64) -> f64 {
    let t = (u.clamp(-1.0, 1.0) + 1.0) * 0.5;
    range[0] + t * (range[1] - range[0])
}

/// Advances `state` by one step of eq. 2 and returns the accelerations actually applied.
///
/// Requested accelerations are clipped to the limits, the new speed is clamped to the speed
/// range, and the position moves with the new speed and heading.
#[inline]
pub fn step_eq2(state: &mut UavState, a_v: f64, a_alpha: f64, limits: &Limits, dt: f64) -> (f64, f64) {
    step_eq2_with_direction(state, a_v, a_alpha, limits, dt).0
}

/// [`step_eq2`] that also returns (sin, cos) of the new heading, the direction of the
/// velocity, so that callers need not evaluate them again.
#[inline]
pub fn step_eq2_with_direction(
    state: &mut UavState,
    a_v: f64,
    a_alpha: f64,
    limits: &Limits,
    dt: f64,
) -> ((f64, f64), (f64, f64)) {
    let a_v = a_v.clamp(limits.a_v[0], limits.a_v[1]);
    let a_alpha = a_alpha.clamp(limits.a_alpha[0], limits.a_alpha[1]);
    // eq. 2: v' = v + a_v dt, alpha' = alpha + a_alpha dt (then clamp v' to the side's range)
    state.v = (state.v + a_v * dt).clamp(limits.speed[0], limits.speed[1]);
    state.heading += a_alpha * dt;
    // eq. 2: x' = x + v' cos(alpha') dt, y' = y + v' sin(alpha') dt
    let (sin, cos) = state.heading.sin_cos();
    state.x += state.v * cos * dt;
    state.y += state.v * sin * dt;
    ((a_v, a_alpha), (sin, cos))
}

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Fast paths: headings are kept wrapped, so angles and their differences are almost
    // always within one turn; the remainder (a slow fmod) is for anything else.
    if angle > -PI && angle <= PI {
        return angle;
    }
    if angle > PI && angle <= 3.0 * PI {
        return angle - TAU;
    }
    if angle <= -PI && angle > -3.0 * PI {
        return angle + TAU;
    }
    let mut a = angle % TAU;
    if a <= -PI {
        a += TAU;
    } else if a > PI {
        a -= TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn pursuer_limits() -> Limits {
        Limits {
            speed: [1.0, 2.5],
            a_v: [-1.0, 1.0],
            a_alpha: [-PI / 6.0, PI / 6.0],
        }
    }

    #[test]
    fn hand_computed_step_turns_before_moving() {
        // v = 2, heading 0, a_v = 0.5, a_alpha = 0.5, dt = 1:
        // v' = 2.5, alpha' = 0.5, x' = 2.5 cos 0.5, y' = 2.5 sin 0.5.
        let mut s = UavState {
            x: 0.0,
            y: 0.0,
            v: 2.0,
            heading: 0.0,
        };
        let applied = step_eq2(&mut s, 0.5, 0.5, &pursuer_limits(), 1.0);
        assert_eq!(applied, (0.5, 0.5));
        assert!((s.v - 2.5).abs() < 1e-12);
        assert!((s.heading - 0.5).abs() < 1e-12);
        assert!((s.x - 2.5 * 0.5f64.cos()).abs() < 1e-12);
        assert!((s.y - 2.5 * 0.5f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn accelerations_are_clipped_and_speed_clamped() {
        let mut s = UavState {
            x: 10.0,
            y: 10.0,
            v: 2.4,
            heading: PI / 2.0,
        };
        let applied = step_eq2(&mut s, 3.0, -2.0, &pursuer_limits(), 0.5);
        assert_eq!(applied, (1.0, -PI / 6.0));
        // 2.4 + 1.0 * 0.5 = 2.9 is clamped to 2.5
        assert_eq!(s.v, 2.5);
        let heading = PI / 2.0 - PI / 12.0;
        assert!((s.heading - heading).abs() < 1e-12);
        assert!((s.x - (10.0 + 2.5 * heading.cos() * 0.5)).abs() < 1e-12);
        assert!((s.y - (10.0 + 2.5 * heading.sin() * 0.5)).abs() < 1e-12);

        let mut slow = UavState {
            x: 0.0,
            y: 0.0,
            v: 1.2,
            heading: 0.0,
        };
        step_eq2(&mut slow, -1.0, 0.0, &pursuer_limits(), 1.0);
        assert_eq!(slow.v, 1.0);
    }

    #[test]
    fn normalised_actions_span_the_limits() {
        let l = pursuer_limits();
        assert_eq!(l.scale_normalised(-1.0, 1.0), (-1.0, PI / 6.0));
        assert_eq!(l.scale_normalised(0.0, 0.0), (0.0, 0.0));
        assert_eq!(l.scale_normalised(7.0, -3.0), (1.0, -PI / 6.0));
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.25 - 4.0 * PI) - 0.25).abs() < 1e-12);
        assert!((wrap_angle(2.5 * PI) - 0.5 * PI).abs() < 1e-12);
        assert!((wrap_angle(-2.5 * PI) + 0.5 * PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI + 1e-9) - (-PI + 1e-9)).abs() < 1e-9);
        assert_eq!(wrap_angle(PI), PI);
        for k in -2000..2000 {
            let a = k as f64 * 0.0123;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(
                ((a - w) / std::f64::consts::TAU - ((a - w) / std::f64::consts::TAU).round()).abs() < 1e-9
            );
        }
    }
}
