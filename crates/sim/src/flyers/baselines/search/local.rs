//! The search at swarm size (the module doc's "At swarm size"): every pursuer's alternatives
//! among its nearest evaders, each scored by rollouts of the sub-team it touches alone, so
//! that a step costs about what n small searches cost.

use super::{state_key, Aim, Problem, Search, CATCH_DELAY};
use crate::config::ExitRule;
use crate::dynamics::{step_eq2, wrap_angle, UavState, ACTION_DIM};
use crate::evader::{evader_accelerations, EvaderContext, EvaderPlan};
use crate::geometry::{interception_point, nearest_active};
use crate::seed::derive_seed;
use crate::state::StateView;
use crate::steering::fly_toward;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Evaders whose aims a pursuer's alternatives try in the local search (its nearest).
pub const LOCAL_ALTERNATIVES: usize = 2;

/// The local search's budget: smaller than the whole search's, since every pursuer runs one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalBudget {
    /// Rollouts per candidate.
    pub samples: usize,
    /// Steps per rollout.
    pub horizon: usize,
    /// Steps past a pair's earliest interception tried as a later aim point (0: none).
    pub slack: usize,
    /// Every `stride`-th pursuer searches at a step (the others fly the belief planner's
    /// assignment), in turn by the step's number: 1 searches every pursuer every step.
    pub stride: usize,
    /// Longest predicted path (steps): an interception further away is chased by lead pursuit.
    pub path: usize,
}

impl Default for LocalBudget {
    /// The budget `--policy search` uses at swarm size (docs/results.md, "Swarms", measures
    /// its time per step against the planner's).
    fn default() -> Self {
        LocalBudget {
            samples: 2,
            horizon: 40,
            slack: 0,
            stride: 2,
            path: 400,
        }
    }
}

impl Search {
    /// The local search of the module doc, for more active evaders or pursuers than `CANDIDATES`.
    pub(super) fn act_local(&self, view: &StateView<'_>, active: Vec<usize>, actions: &mut [f32]) {
        let local = LocalBudget::default();
        let problem = Problem::new(view, active, self.oracle, Some(local.path));
        let mut best = problem.assignment();
        if self.budget.sweeps == 0 {
            return fly_toward(view, actions, |i| problem.aim_point(best[i], &view.pursuers()[i]));
        }
        let samples = problem.samples(local.samples, derive_seed(self.seed, state_key(view)));
        let target = |aim: Aim| match aim {
            Aim::Point { e, .. } | Aim::Lead { e } => e,
        };
        let mut team = Vec::new();
        let mut near = Vec::new();
        let turn = view.t() as usize % local.stride.max(1);
        for i in 0..best.len() {
            if !view.pursuer_active()[i] || i % local.stride.max(1) != turn {
                continue;
            }
            near.clear();
            near.extend(problem.nearest(i, LOCAL_ALTERNATIVES));
            if !near.contains(&target(best[i])) {
                near.push(target(best[i]));
            }
            team.clear();
            team.push(i);
            team.extend(
                (0..best.len())
                    .filter(|&p| p != i && view.pursuer_active()[p] && near.contains(&target(best[p]))),
            );
            // team[0] is i; the others keep their aims while i's alternatives are scored.
            let kept: Vec<Aim> = team.iter().map(|&p| best[p]).collect();
            let score = |aim: Aim| -> f64 {
                let mut aims = kept.clone();
                aims[0] = aim;
                samples
                    .iter()
                    .map(|(plans, seed)| {
                        problem.rollout_team(&team, &near, &aims, plans, *seed, local.horizon)
                    })
                    .sum()
            };
            let mut best_score = score(best[i]);
            for aim in problem.alternatives_among(i, &near, local.slack, target(best[i])) {
                if aim == best[i] {
                    continue;
                }
                let s = score(aim);
                if s > best_score + 1e-9 {
                    best[i] = aim;
                    best_score = s;
                }
            }
        }
        fly_toward(view, actions, |i| problem.aim_point(best[i], &view.pursuers()[i]));
    }
}

impl<'v, 'a> Problem<'v, 'a> {
    /// Pursuer i's `count` nearest active evaders (indices into `active`).
    pub(super) fn nearest(&self, i: usize, count: usize) -> Vec<usize> {
        nearest_of(&self.view.pursuers()[i], &self.active, self.view.evaders(), count)
    }

    /// Pursuer i's aims among the active evaders `near`: each at its earliest point and
    /// `slack` steps later (while the path lasts, unless 0), and lead pursuit of `current`,
    /// its present target.
    fn alternatives_among(&self, i: usize, near: &[usize], slack: usize, current: usize) -> Vec<Aim> {
        let mut aims = Vec::new();
        for &k in near {
            if let Some(s) = self.earliest[i][k] {
                aims.push(Aim::Point { e: k, k: s });
                if slack > 0 && s + slack < self.paths[k].len() {
                    aims.push(Aim::Point { e: k, k: s + slack });
                }
            }
        }
        aims.push(Aim::Lead { e: current });
        aims
    }

    /// The sub-team's game: pursuers `team` (indices into the view's) flying `aims` (one
    /// each), against the active evaders `evs` (indices into `active`) flying their `plans`
    /// (indexed as `active`), nobody else, for up to `horizon` steps; the catches of `evs`,
    /// each worth 1 - CATCH_DELAY * (its step). Exits follow the scenario's rule: under the
    /// paper's any exit ends it, under the swarm rule the UAV that left is out.
    pub(super) fn rollout_team(
        &self,
        team: &[usize],
        evs: &[usize],
        aims: &[Aim],
        plans: &[EvaderPlan],
        seed: u64,
        horizon: usize,
    ) -> f64 {
        let view = self.view;
        let cfg = view.config();
        let dt = cfg.episode.dt;
        let (width, height) = (cfg.field.width, cfg.field.height);
        let (p_limits, e_limits) = (view.pursuer_limits(), view.evader_limits());
        let top_speed = p_limits.speed[1];
        let capture2 = cfg.sensing.capture_radius.powi(2);
        let swarm = cfg.episode.exit_rule == ExitRule::Swarm;
        let mut pursuers: Vec<UavState> = team.iter().map(|&i| view.pursuers()[i]).collect();
        // A pursuer already out of the game (swarm rule) stays out.
        let mut flying: Vec<bool> = team.iter().map(|&i| view.pursuer_active()[i]).collect();
        let mut evaders: Vec<UavState> = evs.iter().map(|&k| view.evaders()[self.active[k]]).collect();
        let local_plans: Vec<EvaderPlan> = evs.iter().map(|&k| plans[k]).collect();
        let local_of = |e: usize| evs.iter().position(|&k| k == e);
        let mut active = vec![true; evaders.len()];
        let mut actions = vec![0.0f32; ACTION_DIM * pursuers.len()];
        let mut requests = vec![(0.0, 0.0); evaders.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let steps = horizon.min(cfg.episode.max_steps.saturating_sub(view.t()) as usize);
        let outside = |s: &UavState| !(0.0..=width).contains(&s.x) || !(0.0..=height).contains(&s.y);
        let mut caught = 0.0;
        for step in 1..=steps {
            let ctx = EvaderContext {
                pursuers: &pursuers,
                detection_radius: cfg.sensing.detection_radius,
                params: &cfg.evader_strategy,
                limits: e_limits,
                dt,
            };
            for k in 0..evaders.len() {
                if active[k] {
                    requests[k] = evader_accelerations(&local_plans[k], &evaders[k], &ctx, &mut rng);
                }
            }
            let here = StateView {
                config: cfg,
                t: view.t() + step as u32 - 1,
                pursuers: &pursuers,
                evaders: &evaders,
                evader_active: &active,
                pursuer_active: &flying,
                allocation: view.allocation,
                pursuer_limits: p_limits,
                evader_limits: e_limits,
                plans: &local_plans,
            };
            fly_toward(&here, &mut actions, |i| {
                let p = &pursuers[i];
                let chase = |e: usize| interception_point(p, top_speed, &evaders[e]);
                let (e, point) = match aims[i] {
                    Aim::Point { e, k } => (local_of(e), (step <= k).then(|| self.paths[e][k])),
                    Aim::Lead { e } => (local_of(e), None),
                };
                match (e, point) {
                    (Some(e), Some(point)) if active[e] => point,
                    (Some(e), _) if active[e] => chase(e),
                    _ => nearest_active(p, &evaders, &active).map_or([width * 0.5, height * 0.5], chase),
                }
            });
            for (i, p) in pursuers.iter_mut().enumerate() {
                if flying[i] {
                    let (u_v, u_alpha) = (actions[ACTION_DIM * i] as f64, actions[ACTION_DIM * i + 1] as f64);
                    let (a_v, a_alpha) = p_limits.scale_normalised(u_v, u_alpha);
                    step_eq2(p, a_v, a_alpha, p_limits, dt);
                    p.heading = wrap_angle(p.heading);
                }
            }
            for k in 0..evaders.len() {
                if active[k] {
                    let (a_v, a_alpha) = requests[k];
                    step_eq2(&mut evaders[k], a_v, a_alpha, e_limits, dt);
                    evaders[k].heading = wrap_angle(evaders[k].heading);
                }
            }
            for k in 0..evaders.len() {
                let e = evaders[k];
                if active[k]
                    && pursuers
                        .iter()
                        .zip(&flying)
                        .any(|(p, &f)| f && (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= capture2)
                {
                    active[k] = false;
                    caught += 1.0 - CATCH_DELAY * step as f64;
                }
            }
            let pursuer_out = pursuers.iter().zip(&flying).any(|(p, &f)| f && outside(p));
            let evader_out = evaders.iter().zip(&active).any(|(e, &a)| a && outside(e));
            if !swarm && (pursuer_out || evader_out) {
                break;
            }
            for (p, f) in pursuers.iter().zip(flying.iter_mut()) {
                *f = *f && !outside(p);
            }
            for (e, a) in evaders.iter().zip(active.iter_mut()) {
                *a = *a && !outside(e);
            }
            if !active.iter().any(|&a| a) || !flying.iter().any(|&f| f) {
                break;
            }
        }
        caught
    }
}

/// The `count` active evaders (indices into `active`) nearest to `p`, nearest first.
pub(super) fn nearest_of(p: &UavState, active: &[usize], evaders: &[UavState], count: usize) -> Vec<usize> {
    let mut order: Vec<(f64, usize)> = active
        .iter()
        .enumerate()
        .map(|(k, &j)| ((evaders[j].x - p.x).powi(2) + (evaders[j].y - p.y).powi(2), k))
        .collect();
    let count = count.min(order.len());
    if count == 0 {
        return Vec::new();
    }
    order.select_nth_unstable_by(count - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order.truncate(count);
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order.into_iter().map(|(_, k)| k).collect()
}
