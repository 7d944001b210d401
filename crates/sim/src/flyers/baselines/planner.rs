//! The planning baseline (`--policy planner`): what the scripted interceptor knows (the
//! current states, each evader's motion predicted as a straight line at its current
//! velocity), used to plan rather than to chase.
//!
//! Every step, for each pursuer i and active evader j, the earliest step k (up to the step
//! limit) at which i can be within the capture radius of j's predicted position, under its
//! speed, acceleration and turn limits: i first turns toward the point at its top heading
//! rate, then flies at full acceleration up to top speed (`Reach`). A pair is feasible when
//! that point is inside the field, that is before the evader would leave it. The assignment
//! (`allocation::optimal_assignment`, exact) then gives every active evader a pursuer so
//! that as many evaders as possible get one that can reach them, soonest first; the pursuers
//! left over join the evader they reach soonest, a second line behind the first. Each pursuer
//! flies at full speed toward its planned interception point, with the interceptor's guard
//! against the walls. An infeasible evader is still chased, by the nearest pursuer: the
//! prediction may be wrong.
//!
//! With more than `CANDIDATES` active evaders (swarms), each pursuer plans for its
//! `CANDIDATES` nearest only and counts the others as out of reach, by their distance: the
//! cost per step grows with n x `CANDIDATES`, not n x m (docs/design.md, "Swarms", measures
//! it). Up to that many evaders every pair is planned, as before.

use crate::allocation::optimal_assignment;
use crate::dynamics::UavState;
use crate::geometry::{exit_time, interception_point, Reach};
use crate::policy::Policy;
use crate::state::StateView;
use crate::steering::fly_toward;

/// Advantage of a feasible pair over any infeasible one in the assignment.
const FEASIBLE: f64 = 1e6;

/// Evaders each pursuer plans an interception for (its nearest), when more are active.
pub const CANDIDATES: usize = 8;

/// The planning baseline; it keeps no state between steps.
#[derive(Debug, Clone, Default)]
pub struct Planner;

impl Policy for Planner {
    fn act(&mut self, state: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        let cfg = state.config();
        let dt = cfg.episode.dt;
        let (width, height) = (cfg.field.width, cfg.field.height);
        let limits = state.pursuer_limits();
        let pursuers = state.pursuers();
        let evaders = state.evaders();
        let active: Vec<usize> = (0..evaders.len()).filter(|&j| state.evader_active()[j]).collect();
        if active.is_empty() {
            return fly_toward(state, actions, |_| [width * 0.5, height * 0.5]);
        }
        let horizon = cfg.episode.max_steps.saturating_sub(state.t()).max(1) as usize;
        let radius = cfg.sensing.capture_radius;
        let (n, m) = (pursuers.len(), active.len());
        // plans[i][k]: pursuer i's earliest interception of active evader k, if any.
        let mut plans = vec![vec![None; m]; n];
        let leaves: Vec<f64> = active
            .iter()
            .map(|&j| exit_time(&evaders[j], width, height))
            .collect();
        let mut order: Vec<(f64, usize)> = Vec::with_capacity(m);
        for (i, p) in pursuers.iter().enumerate() {
            let reach = Reach::new(p, limits.speed[1], limits.a_v[1], limits.a_alpha[1], dt, horizon);
            order.clear();
            order.extend(active.iter().enumerate().map(|(k, &j)| {
                let e = &evaders[j];
                ((e.x - p.x).powi(2) + (e.y - p.y).powi(2), k)
            }));
            if m > CANDIDATES {
                order.select_nth_unstable_by(CANDIDATES - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                order.truncate(CANDIDATES);
            }
            for &(_, k) in &order {
                let e = &evaders[active[k]];
                plans[i][k] = earliest_interception(&reach, e, radius, dt, horizon, leaves[k]);
            }
        }
        let target = soonest_assignment(pursuers, state.pursuer_active(), evaders, &active, |i, k| {
            plans[i][k].map(|(steps, _)| steps)
        });
        fly_toward(state, actions, |i| {
            let k = target[i];
            match plans[i][k] {
                Some((_, point)) => point,
                // No reachable interception: lead pursuit, as the interceptor flies.
                None => interception_point(&pursuers[i], limits.speed[1], &evaders[active[k]]),
            }
        })
    }
}

/// The exact assignment of the n pursuers to the active evaders (indices into `active`) that
/// gives as many evaders as possible a pursuer that can reach them (`steps(i, k)`: pursuer
/// i's earliest step on active evader k, if any), soonest first; a pair that cannot meet
/// counts by its distance, so the pursuers left over join the nearest. A pursuer out of the
/// game (swarm rules) is the last choice for every evader. The planner and the search
/// (`search.rs`) assign with it.
pub(super) fn soonest_assignment(
    pursuers: &[UavState],
    pursuer_active: &[bool],
    evaders: &[UavState],
    active: &[usize],
    steps: impl Fn(usize, usize) -> Option<usize>,
) -> Vec<usize> {
    let (n, m) = (pursuers.len(), active.len());
    let mut advantage = vec![0.0; n * m];
    for (i, p) in pursuers.iter().enumerate() {
        for (k, &j) in active.iter().enumerate() {
            let e = &evaders[j];
            advantage[i * m + k] = match steps(i, k) {
                _ if !pursuer_active[i] => -FEASIBLE * FEASIBLE,
                Some(s) => FEASIBLE - s as f64,
                None => -((e.x - p.x).hypot(e.y - p.y)),
            };
        }
    }
    optimal_assignment(&advantage, n, m)
}

/// The earliest step (1..=horizon) at which the pursuer of `reach` can be within `radius` of
/// `e` extrapolated at its current velocity, with the point it meets it at, before the
/// evader leaves the field (`leaves` seconds from now).
fn earliest_interception(
    reach: &Reach,
    e: &UavState,
    radius: f64,
    dt: f64,
    horizon: usize,
    leaves: f64,
) -> Option<(usize, [f64; 2])> {
    let (sin, cos) = e.heading.sin_cos();
    // No step before `first` can make it: the gap shrinks by at most (pursuer's top speed +
    // evader's speed) per second, so skipping them changes no answer (less one step for
    // rounding).
    let p = reach.start();
    let gap = (e.x - p.x).hypot(e.y - p.y) - radius;
    let closing = (reach.max_speed() + e.v) * dt;
    let first = if gap > 0.0 && closing > 0.0 {
        ((gap / closing).floor() as usize).saturating_sub(1).max(1)
    } else {
        1
    };
    (first..=horizon).find_map(|k| {
        let t = k as f64 * dt;
        if t > leaves {
            return None;
        }
        let point = [e.x + e.v * cos * t, e.y + e.v * sin * t];
        reach.can_reach(point, k, radius, true).then_some((k, point))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    #[test]
    fn the_earliest_interception_of_an_evader_flying_across_by_hand() {
        // A pursuer at the origin heading +y at its top speed 2.5 m/s; an evader 100 m up,
        // 50 m to the right, flying left at 2 m/s: after k steps it is at (50 - 2k, 100).
        let reach = Reach::new(
            &uav(0.0, 0.0, 2.5, std::f64::consts::FRAC_PI_2),
            2.5,
            1.0,
            0.5,
            1.0,
            300,
        );
        let e = uav(50.0, 100.0, 2.0, std::f64::consts::PI);
        let (k, point) = earliest_interception(&reach, &e, 0.0, 1.0, 300, f64::INFINITY).unwrap();
        // It is the first k at which the pursuer can make it, turning first, and no sooner
        // than the first k at which flying straight there at once would do.
        let fits = |k: usize| reach.can_reach([50.0 - 2.0 * k as f64, 100.0], k, 0.0, true);
        assert!(fits(k) && !fits(k - 1), "k = {k}");
        let free = (1..300)
            .find(|&k| (50.0 - 2.0 * k as f64).hypot(100.0) <= 2.5 * k as f64)
            .unwrap();
        assert!(k >= free, "turning cannot make it sooner: {k} against {free}");
        assert!((point[0] - (50.0 - 2.0 * k as f64)).abs() < 1e-9 && (point[1] - 100.0).abs() < 1e-9);
        // An evader that leaves the field before that is not interceptable inside it.
        assert!(earliest_interception(&reach, &e, 0.0, 1.0, 300, k as f64 - 1.0).is_none());
    }
}
