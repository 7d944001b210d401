//! Interception geometry on UAV states alone: where and when a pursuer flying straight at a
//! given speed meets an evader holding its velocity, when an evader leaves the field, and
//! whether a pursuer is about to. It sits below the scripted policies and the targeting
//! rules (`targets.rs`), which read it; it knows no environment.

use crate::dynamics::{wrap_angle, UavState};

/// The point where a pursuer flying straight at `speed` meets an evader holding its current
/// velocity: the smallest t > 0 with |E + V_E t - P| = speed t. Without a solution (an evader
/// faster and moving away) it aims at the evader itself.
pub fn interception_point(p: &UavState, speed: f64, e: &UavState) -> [f64; 2] {
    match interception_time(p, speed, e) {
        Some(t) => {
            let (sin, cos) = e.heading.sin_cos();
            [e.x + e.v * cos * t, e.y + e.v * sin * t]
        }
        None => [e.x, e.y],
    }
}

/// The smallest t > 0 with |E + V_E t - P| = speed t, if there is one.
pub fn interception_time(p: &UavState, speed: f64, e: &UavState) -> Option<f64> {
    let (dx, dy) = (e.x - p.x, e.y - p.y);
    let (sin, cos) = e.heading.sin_cos();
    let (vx, vy) = (e.v * cos, e.v * sin);
    let a = vx * vx + vy * vy - speed * speed;
    let b = 2.0 * (dx * vx + dy * vy);
    let c = dx * dx + dy * dy;
    if a.abs() < 1e-12 {
        return (b < 0.0).then(|| -c / b);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let (t1, t2) = ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a));
    let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
    if lo > 0.0 {
        Some(lo)
    } else if hi > 0.0 {
        Some(hi)
    } else {
        None
    }
}

/// Seconds until an evader holding its velocity crosses the field's edge (infinite when it
/// does not move).
pub fn exit_time(e: &UavState, width: f64, height: f64) -> f64 {
    let (sin, cos) = e.heading.sin_cos();
    let axis = |pos: f64, vel: f64, side: f64| {
        if vel > 0.0 {
            (side - pos) / vel
        } else if vel < 0.0 {
            -pos / vel
        } else {
            f64::INFINITY
        }
    };
    axis(e.x, e.v * cos, width).min(axis(e.y, e.v * sin, height))
}

/// The active evader nearest to `p`, if any.
pub fn nearest_active(p: &UavState, evaders: &[UavState], active: &[bool]) -> Option<usize> {
    evaders
        .iter()
        .enumerate()
        .filter(|(j, _)| active[*j])
        .map(|(j, e)| (j, (e.x - p.x).powi(2) + (e.y - p.y).powi(2)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| j)
}

/// True when, turning at the full rate, the pursuer would still be outside the field within
/// the few steps a half turn takes.
pub fn heading_out_soon(p: &UavState, max_rate: f64, dt: f64, width: f64, height: f64) -> bool {
    let turn_steps = (std::f64::consts::PI / (max_rate * dt).max(1e-9)).ceil();
    let reach = p.v * dt * (turn_steps + 1.0);
    let (sin, cos) = p.heading.sin_cos();
    let (x, y) = (p.x + reach * cos * 0.5, p.y + reach * sin * 0.5);
    !(0.0..=width).contains(&x) || !(0.0..=height).contains(&y)
}

/// How far a pursuer can get from its current state in k steps of eq. 2: flying straight at
/// full acceleration up to its top speed, optionally after first turning toward the point at
/// its top heading rate (it speeds up while it turns). The reachability bound (`bound.rs`)
/// and the planner (`planner.rs`) both measure with it.
pub(crate) struct Reach {
    start: UavState,
    /// reach[k]: the distance flown in k steps at full acceleration from the current speed.
    reach: Vec<f64>,
    /// The largest heading change in one step.
    turn_per_step: f64,
    /// The fastest it flies: the top speed, or its current speed if above.
    max_speed: f64,
}

impl Reach {
    /// The reach of a pursuer in `start` over up to `steps` steps of length `dt`.
    pub(crate) fn new(
        start: &UavState,
        top_speed: f64,
        max_accel: f64,
        max_turn: f64,
        dt: f64,
        steps: usize,
    ) -> Self {
        let mut reach = Vec::with_capacity(steps + 1);
        reach.push(0.0);
        let mut v = start.v;
        for _ in 0..steps {
            v = (v + max_accel.max(0.0) * dt).min(top_speed.max(v));
            reach.push(reach.last().expect("starts with 0") + v * dt);
        }
        Reach {
            start: *start,
            reach,
            turn_per_step: max_turn.abs() * dt,
            max_speed: top_speed.max(start.v),
        }
    }

    /// The fastest the pursuer flies (m/s): no k steps take it farther than this times k dt.
    pub(crate) fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// Where it starts.
    pub(crate) fn start(&self) -> &UavState {
        &self.start
    }

    /// Whether the pursuer can be within `radius` of `point` after `k` steps; with `turning`
    /// the steps it needs to turn toward the point, ceil(|heading error| / turn per step),
    /// are lost to the flight.
    pub(crate) fn can_reach(&self, point: [f64; 2], k: usize, radius: f64, turning: bool) -> bool {
        let (dx, dy) = (point[0] - self.start.x, point[1] - self.start.y);
        let need = dx.hypot(dy) - radius;
        if need <= 0.0 {
            return true;
        }
        let lost = if !turning {
            0
        } else if self.turn_per_step > 0.0 {
            (wrap_angle(dy.atan2(dx) - self.start.heading).abs() / self.turn_per_step).ceil() as usize
        } else {
            usize::MAX
        };
        k < self.reach.len() && lost <= k && self.reach[k] - self.reach[lost] >= need
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interception_point_is_reached_at_equal_times() {
        let p = UavState {
            x: 0.0,
            y: 0.0,
            v: 2.0,
            heading: 0.0,
        };
        let e = UavState {
            x: 100.0,
            y: 0.0,
            v: 1.5,
            heading: std::f64::consts::FRAC_PI_2,
        };
        let point = interception_point(&p, 2.5, &e);
        let t_p = (point[0].powi(2) + point[1].powi(2)).sqrt() / 2.5;
        let t_e = ((point[0] - 100.0).powi(2) + point[1].powi(2)).sqrt() / 1.5;
        assert!((t_p - t_e).abs() < 1e-9);
        assert!(point[1] > 0.0);
    }

    #[test]
    fn faster_evader_fleeing_is_aimed_at_directly() {
        let p = UavState {
            x: 0.0,
            y: 0.0,
            v: 2.0,
            heading: 0.0,
        };
        let e = UavState {
            x: 100.0,
            y: 0.0,
            v: 4.0,
            heading: 0.0,
        };
        assert_eq!(interception_point(&p, 2.5, &e), [100.0, 0.0]);
    }

    #[test]
    fn exit_time_is_the_first_edge_crossed() {
        let e = |x, y, v, heading| UavState { x, y, v, heading };
        assert_eq!(exit_time(&e(400.0, 250.0, 4.0, 0.0), 500.0, 500.0), 25.0);
        assert!(
            (exit_time(&e(100.0, 490.0, 2.0, std::f64::consts::FRAC_PI_2), 500.0, 500.0) - 5.0).abs() < 1e-9
        );
        // Up and to the left at 1 m/s on each axis: the left edge, 100 m away, comes first.
        let diagonal = e(100.0, 100.0, 2f64.sqrt(), 0.75 * std::f64::consts::PI);
        assert!((exit_time(&diagonal, 500.0, 500.0) - 100.0).abs() < 1e-9);
        assert_eq!(exit_time(&e(100.0, 100.0, 0.0, 1.0), 500.0, 500.0), f64::INFINITY);
    }

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    #[test]
    fn the_reach_is_the_sum_of_the_speeds_of_eq_2() {
        // From 1 m/s, +1 m/s per 1 s step up to 2.5: speeds 2, 2.5, 2.5, ..
        let r = Reach::new(&uav(0.0, 0.0, 1.0, 0.0), 2.5, 1.0, 0.5, 1.0, 4);
        assert_eq!(r.reach, vec![0.0, 2.0, 4.5, 7.0, 9.5]);
        // A point 10 m ahead with a 2 m radius needs 8 m: reachable after 4 steps, not 3.
        assert!(r.can_reach([10.0, 0.0], 4, 2.0, false));
        assert!(!r.can_reach([10.0, 0.0], 3, 2.0, false));
        // Inside the radius from the start: reachable at once.
        assert!(r.can_reach([1.0, 0.0], 0, 2.0, false));
        // Beyond the steps it was built for: not reachable.
        assert!(!r.can_reach([10.0, 0.0], 5, 2.0, false));
    }

    #[test]
    fn turning_first_costs_the_steps_of_the_turn() {
        // The point is straight behind: pi / 0.5 = 6.3 -> 7 steps of turning.
        let r = Reach::new(&uav(0.0, 0.0, 2.5, 0.0), 2.5, 1.0, 0.5, 1.0, 20);
        assert!(r.can_reach([-20.0, 0.0], 8, 0.0, false));
        assert!(
            !r.can_reach([-20.0, 0.0], 14, 0.0, true),
            "7 turning steps + 8 flying steps are 15"
        );
        assert!(r.can_reach([-20.0, 0.0], 15, 0.0, true));
        // Dead ahead, turning costs nothing.
        assert!(r.can_reach([20.0, 0.0], 8, 0.0, true) && !r.can_reach([20.0, 0.0], 7, 0.0, true));
    }
}
