//! Policies without learning: uniform random actions and two scripted interceptors.
//!
//! The scripted interceptors read the true state (they are baselines, not observers): each
//! pursuer flies at full speed toward the predicted interception point of its evader (lead
//! pursuit), clamped inside the field; near an edge it turns back in before it leaves.
//! `ScriptedInterceptor` chases its allocated evader and, once that one is captured, the
//! nearest evader still in the game. `ExitAwareInterceptor` chases, among the evaders it can
//! still intercept inside the field, the one that would leave the field first: one exit ends
//! the episode, so the evader about to leave is the one worth catching.

use crate::dynamics::{wrap_angle, UavState};
use crate::env::PursuitEnv;
use rand::Rng;

/// A pursuer policy that fills 2n normalised actions for one environment.
pub trait Policy {
    /// Writes (u_v, u_alpha) in [-1, 1] for every pursuer into `actions`, from the
    /// observations `obs` (n x obs_dim) or, for scripted baselines, the state of `env`.
    fn act(&mut self, env: &PursuitEnv, obs: &[f32], actions: &mut [f32]);
}

/// Uniform random actions in [-1, 1].
pub struct RandomPolicy<R: Rng> {
    rng: R,
}

impl<R: Rng> RandomPolicy<R> {
    /// A random policy drawing from `rng`.
    pub fn new(rng: R) -> Self {
        RandomPolicy { rng }
    }
}

impl<R: Rng> Policy for RandomPolicy<R> {
    fn act(&mut self, _env: &PursuitEnv, _obs: &[f32], actions: &mut [f32]) {
        for a in actions.iter_mut() {
            *a = self.rng.random_range(-1.0..=1.0);
        }
    }
}

/// Lead pursuit of the allocated evader, within the limits.
#[derive(Debug, Clone, Default)]
pub struct ScriptedInterceptor;

impl Policy for ScriptedInterceptor {
    fn act(&mut self, env: &PursuitEnv, _obs: &[f32], actions: &mut [f32]) {
        lead_pursuit(env, actions, |i| allocated_target(env, i));
    }
}

/// Pursuer `i`'s allocated evader while it is in the game, else the nearest active one;
/// None when no evader is active.
fn allocated_target(env: &PursuitEnv, i: usize) -> Option<usize> {
    let own = env.allocation().target[i];
    if env.evader_active()[own] {
        Some(own)
    } else {
        nearest_active(&env.pursuers()[i], env.evaders(), env.evader_active())
    }
}

/// Lead pursuit of the evader that would leave the field first among those the pursuer can
/// reach inside it before they leave; the allocated evader's rule when it can reach none.
#[derive(Debug, Clone, Default)]
pub struct ExitAwareInterceptor;

impl Policy for ExitAwareInterceptor {
    fn act(&mut self, env: &PursuitEnv, _obs: &[f32], actions: &mut [f32]) {
        lead_pursuit(env, actions, |i| exit_aware_target(env, i));
    }
}

/// The evader `ExitAwareInterceptor` chases with pursuer `i` in `env`'s current state: among
/// the active evaders it can reach inside the field before they would leave it flying
/// straight, the one that would leave first; else its allocated evader while that one is in
/// the game, else the nearest active one. None when no evader is active.
pub(crate) fn exit_aware_target(env: &PursuitEnv, i: usize) -> Option<usize> {
    let cfg = env.config();
    let (width, height) = (cfg.field.width, cfg.field.height);
    let top_speed = env.pursuer_limits().speed[1];
    let evaders = env.evaders();
    let active = env.evader_active();
    let p = &env.pursuers()[i];
    let field = |point: [f64; 2]| (0.0..=width).contains(&point[0]) && (0.0..=height).contains(&point[1]);
    // The time to the aim point (the interception point, or the evader itself when there is
    // none) at top speed, against the evader's own time to the edge.
    let reachable = evaders.iter().enumerate().filter_map(|(j, e)| {
        let aim = interception_point(p, top_speed, e);
        let t = (aim[0] - p.x).hypot(aim[1] - p.y) / top_speed;
        let exit = exit_time(e, width, height);
        (active[j] && t < exit && field(aim)).then_some((j, exit))
    });
    match reachable.min_by(|a, b| a.1.total_cmp(&b.1)) {
        Some((j, _)) => Some(j),
        None => allocated_target(env, i),
    }
}

/// Full speed toward the interception point of the evader `target(i)` picks for pursuer i,
/// or the field's centre when it picks none.
fn lead_pursuit(env: &PursuitEnv, actions: &mut [f32], mut target: impl FnMut(usize) -> Option<usize>) {
    let cfg = env.config();
    let dt = cfg.episode.dt;
    let (width, height) = (cfg.field.width, cfg.field.height);
    let limits = env.pursuer_limits();
    let top_speed = limits.speed[1];
    let evaders = env.evaders();
    for (i, p) in env.pursuers().iter().enumerate() {
        let aim = match target(i) {
            Some(j) => {
                let point = interception_point(p, top_speed, &evaders[j]);
                // Aim inside the field: an interception beyond the edge is a failure anyway.
                // A field narrower than two steps of flight has no such inside; aim at
                // its centre line then (clamp needs margin <= side - margin).
                let margin = (top_speed * dt).min(0.5 * width.min(height));
                [
                    point[0].clamp(margin, width - margin),
                    point[1].clamp(margin, height - margin),
                ]
            }
            None => [width * 0.5, height * 0.5],
        };
        let mut desired = (aim[1] - p.y).atan2(aim[0] - p.x);
        if heading_out_soon(p, limits.a_alpha[1], dt, width, height) {
            desired = (height * 0.5 - p.y).atan2(width * 0.5 - p.x);
        }
        let a_alpha = wrap_angle(desired - p.heading) / dt;
        actions[2 * i] = 1.0;
        actions[2 * i + 1] = normalise(a_alpha, limits.a_alpha);
    }
}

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
fn interception_time(p: &UavState, speed: f64, e: &UavState) -> Option<f64> {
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
pub(crate) fn exit_time(e: &UavState, width: f64, height: f64) -> f64 {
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

fn nearest_active(p: &UavState, evaders: &[UavState], active: &[bool]) -> Option<usize> {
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
fn heading_out_soon(p: &UavState, max_rate: f64, dt: f64, width: f64, height: f64) -> bool {
    let turn_steps = (std::f64::consts::PI / (max_rate * dt).max(1e-9)).ceil();
    let reach = p.v * dt * (turn_steps + 1.0);
    let (sin, cos) = p.heading.sin_cos();
    let (x, y) = (p.x + reach * cos * 0.5, p.y + reach * sin * 0.5);
    !(0.0..=width).contains(&x) || !(0.0..=height).contains(&y)
}

/// Maps an acceleration inside `range` to the normalised [-1, 1] action.
fn normalise(value: f64, range: [f64; 2]) -> f32 {
    if range[1] <= range[0] {
        return 0.0;
    }
    ((2.0 * (value - range[0]) / (range[1] - range[0]) - 1.0).clamp(-1.0, 1.0)) as f32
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

    #[test]
    fn normalise_inverts_scale() {
        let range = [-0.5, 0.5];
        assert_eq!(normalise(0.0, range), 0.0);
        assert_eq!(normalise(0.5, range), 1.0);
        assert_eq!(normalise(-3.0, range), -1.0);
    }
}
