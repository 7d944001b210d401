//! An optimistic reachability bound on the capture rate against evaders whose paths ignore
//! the pursuers (straight and curve, docs/model.md §4), and a turn-aware estimate beside it.
//!
//! For each episode (the same seeds as an evaluation: episode k is `episode_seed(seed, k)`),
//! every evader's path is flown from its initial state as if no pursuer were there, step by
//! step, until it leaves the field or the step limit (`PursuitEnv::evader_paths`). Evader j
//! counts as reachable when some pursuer i, from its own initial state, could be within the
//! capture radius d_E of the evader's position after some step t:
//!
//! ```text
//! |E_j(t) - P_i(0)| - d_E <= D_i(t),   D_i(t) = sum_{k=1..t} min(v_i + k a_max dt, v_max) dt
//! ```
//!
//! D_i(t) is the farthest a pursuer can be from its start after t steps of eq. 2 (each step
//! moves it by its new speed times dt, and the speed grows by at most a_max dt a step up to
//! v_max), so no pursuer policy can capture an evader that is not reachable.
//!
//! The exit rule (docs/results.md, "The reachable bound"): an evader that no pursuer can reach
//! is never captured, so it leaves the field at the end of its path whatever the pursuers do,
//! and its exit ends the episode (docs/model.md §1, "Failure"). So evader j counts only when it is
//! reachable at some step t no later than its own exit and no later than the earliest exit
//! of an unreachable evader (captures are checked before exits within a step, so a capture in
//! that very step still counts). The bound (evaders counted over all evaders) is an upper
//! bound on the expected capture rate:
//! - every capture in a real episode is of an evader counted here: it happens at a step where
//!   the evader is reachable, before the evader's exit and before the episode ends;
//! - it ignores the turn rate, the field's edges for the pursuers (a pursuer may fly out to
//!   reach a point), the exits of reachable evaders that are not caught, and that one pursuer
//!   cannot be in two places, each of which only lowers the real rate;
//! - a capture changes which random draws the other evaders' straight manoeuvres get, but
//!   not the joint law of their paths (each draw is independent of the past): the paths are
//!   distributed as they are flown here.
//!
//! The turn-aware estimate makes each pursuer first turn toward the evader's position at its
//! top heading rate: the steps spent turning, ceil(|heading error| / (a_alpha_max dt)),
//! are lost to the reach (it still speeds up while turning). That is an estimate, not a
//! bound: a pursuer that turns while flying can also cut the corner.

use crate::config::{ScenarioConfig, StrategyChoice};
use crate::env::PursuitEnv;
use crate::error::ConfigError;
use crate::geometry::Reach;
use crate::seed::derive_seed;
use serde::Serialize;

/// The bound over a set of episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaptureBound {
    /// Episodes played.
    pub episodes: u64,
    /// The evader strategy (straight or curve).
    pub strategy: StrategyChoice,
    /// Evaders over all episodes.
    pub evaders: u64,
    /// The upper bound: the fraction of evaders some pursuer could reach before the evader's
    /// own exit and before the exit of every evader no pursuer can reach.
    pub bound: f64,
    /// The turn-aware estimate: the same, each pursuer first turning toward the point. An
    /// estimate, not a bound (a pursuer may do better than turning first; the data files made
    /// before issue 42 call it `turn_aware`).
    pub turn_aware_estimate: f64,
    /// Evaders reachable before their own exit that the exit rule removed (reachable only
    /// after an unreachable evader's exit has ended the episode), over all episodes.
    pub removed_by_exit_rule: u64,
    /// The same for the turn-aware estimate.
    pub removed_by_exit_rule_turn_aware: u64,
}

/// Why no bound could be computed.
#[derive(Debug)]
pub enum BoundError {
    /// The scenario is not valid.
    Config(ConfigError),
    /// The strategy is not one whose paths ignore the pursuers.
    Strategy(StrategyChoice),
}

impl std::fmt::Display for BoundError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BoundError::Config(e) => e.fmt(f),
            BoundError::Strategy(s) => write!(
                f,
                "the bound needs evaders whose paths ignore the pursuers: straight or curve, not {}",
                s.name()
            ),
        }
    }
}

impl std::error::Error for BoundError {}

impl From<ConfigError> for BoundError {
    fn from(e: ConfigError) -> Self {
        BoundError::Config(e)
    }
}

/// The bound and the turn-aware estimate over `episodes` episodes of `scenario` with every
/// evader flying `strategy` (straight or curve), episode k seeded `episode_seed(seed, k)`.
pub fn capture_bound(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    episodes: u64,
    seed: u64,
) -> Result<CaptureBound, BoundError> {
    if !matches!(strategy, StrategyChoice::Straight | StrategyChoice::Curve) {
        return Err(BoundError::Strategy(strategy));
    }
    let mut scenario = scenario.clone();
    scenario.evader_strategy.kind = strategy;
    scenario.validate()?;
    let mut env = PursuitEnv::new(scenario)?;
    let mut total = EpisodeCount::default();
    for k in 0..episodes {
        env.reset(derive_seed(seed, k));
        let one = count_episode(&env);
        total.evaders += one.evaders;
        for estimate in 0..2 {
            total.counted[estimate] += one.counted[estimate];
            total.removed[estimate] += one.removed[estimate];
        }
    }
    let evaders = total.evaders.max(1) as f64;
    Ok(CaptureBound {
        episodes,
        strategy,
        evaders: total.evaders,
        bound: total.counted[0] as f64 / evaders,
        turn_aware_estimate: total.counted[1] as f64 / evaders,
        removed_by_exit_rule: total.removed[0],
        removed_by_exit_rule_turn_aware: total.removed[1],
    })
}

/// One episode's evaders, and per estimate (turn-free, turn-aware) those counted and those
/// the exit rule removed.
#[derive(Debug, Default, PartialEq)]
struct EpisodeCount {
    evaders: u64,
    counted: [u64; 2],
    removed: [u64; 2],
}

/// The counts of the episode `env` is at the start of.
fn count_episode(env: &PursuitEnv) -> EpisodeCount {
    let cfg = env.config();
    let (dt, radius, max_steps) = (cfg.episode.dt, cfg.sensing.capture_radius, cfg.episode.max_steps);
    let (width, height) = (cfg.field.width, cfg.field.height);
    let outside = |x: f64, y: f64| !(0.0..=width).contains(&x) || !(0.0..=height).contains(&y);
    let limits = env.pursuer_limits();
    let paths = env.evader_paths(max_steps);
    let pursuers: Vec<Reach> = env
        .pursuers()
        .iter()
        .map(|p| {
            Reach::new(
                p,
                limits.speed[1],
                limits.a_v[1],
                limits.a_alpha[1],
                dt,
                max_steps as usize,
            )
        })
        .collect();
    // A path holds the evader's positions after steps 1, 2, ...; it ends at the first
    // position outside the field (that step is the evader's exit) or at the step limit.
    let exits: Vec<Option<usize>> = paths
        .iter()
        .map(|path| path.last().filter(|e| outside(e.x, e.y)).map(|_| path.len()))
        .collect();
    let mut count = EpisodeCount {
        evaders: paths.len() as u64,
        ..EpisodeCount::default()
    };
    for (estimate, turning) in [false, true].into_iter().enumerate() {
        let first_reach: Vec<Option<usize>> = paths
            .iter()
            .map(|path| {
                path.iter()
                    .enumerate()
                    .find(|(t, e)| {
                        pursuers
                            .iter()
                            .any(|p| p.can_reach([e.x, e.y], t + 1, radius, turning))
                    })
                    .map(|(t, _)| t + 1)
            })
            .collect();
        let end = episode_end_by_unreachable_exit(&first_reach, &exits);
        for reach in first_reach.into_iter().flatten() {
            if end.is_none_or(|end| reach <= end) {
                count.counted[estimate] += 1;
            } else {
                count.removed[estimate] += 1;
            }
        }
    }
    count
}

/// The step at which an evader that no pursuer can reach leaves the field, the earliest such
/// exit, if any: that evader is never captured, so its exit happens whatever the pursuers do
/// and ends the episode; captures still count in that step (the step checks captures before
/// exits, docs/design.md).
fn episode_end_by_unreachable_exit(first_reach: &[Option<usize>], exits: &[Option<usize>]) -> Option<usize> {
    first_reach
        .iter()
        .zip(exits)
        .filter(|(reach, _)| reach.is_none())
        .filter_map(|(_, exit)| *exit)
        .min()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::UavState;
    use std::f64::consts::FRAC_PI_2;

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    /// One pursuer and straight evaders at constant speed, by hand: the pursuer's top speed
    /// 10 m/s, acceleration 2 m/s^2, dt 1 s and d_E 10 m, so from 1 m/s its speeds are 3, 5,
    /// 7, 9, 10, ... and its reach D(t) = 3, 8, 15, 24, 34, 44, ..., 84 (t = 10), 94, 104.
    fn hand_env(pursuers: &[UavState], evaders: &[UavState]) -> PursuitEnv {
        let mut cfg = ScenarioConfig::paper(pursuers.len(), evaders.len());
        cfg.evader_strategy.kind = StrategyChoice::Straight;
        cfg.evaders.a_v_range = [0.0, 0.0];
        cfg.pursuers.speed_range = [1.0, 10.0];
        cfg.pursuers.a_v_range = [-2.0, 2.0];
        cfg.episode.dt = 1.0;
        cfg.sensing.capture_radius = 10.0;
        let mut env = PursuitEnv::new(cfg).unwrap();
        let strategies = vec![crate::EvaderStrategy::Straight; evaders.len()];
        env.set_states(pursuers, evaders, &strategies).unwrap();
        env
    }

    #[test]
    fn an_evader_counts_when_reachable_at_its_exit_step_and_not_one_step_later() {
        // The evader flies +x at 5 m/s from x = 450: x = 500 after step 10 (still inside the
        // closed field), 505 after step 11, its exit. From a pursuer at x0 flying +x it needs
        // D(t) >= (450 + 5t - x0) - 10.
        let evader = uav(450.0, 250.0, 5.0, 0.0);
        // x0 = 402: need 38 + 5t; step 10: 88 > 84, step 11: 93 <= 94: reachable at the exit.
        let at_exit = count_episode(&hand_env(&[uav(402.0, 250.0, 1.0, 0.0)], &[evader]));
        assert_eq!(at_exit.counted, [1, 1]);
        // x0 = 400: need 40 + 5t; step 11: 95 > 94, step 12: 100 <= 104: one step too late.
        let late = count_episode(&hand_env(&[uav(400.0, 250.0, 1.0, 0.0)], &[evader]));
        assert_eq!(late.counted, [0, 0]);
        assert_eq!(
            late.removed,
            [0, 0],
            "unreachable before its own exit, not removed"
        );
    }

    #[test]
    fn an_unreachable_evader_s_exit_ends_what_counts() {
        // Evader 0 leaves at step 2 (x = 505), 395 m from the pursuer: never reachable. A
        // second pursuer (n >= m) sits in a corner, hundreds of metres from both evaders.
        let leaver = uav(495.0, 50.0, 5.0, 0.0);
        let far = uav(10.0, 490.0, 1.0, 0.0);
        // Evader 1 flies +y at 5 m/s, 13 m ahead of the pursuer in x: distance sqrt(13^2 +
        // (5t)^2) - 10 is 3.93 > D(1) = 3 and 6.40 <= D(2) = 8: reachable at step 2, the
        // leaver's exit step, so it counts (captures come before exits within a step).
        let at_end = count_episode(&hand_env(
            &[uav(100.0, 250.0, 1.0, 0.0), far],
            &[leaver, uav(113.0, 250.0, 5.0, FRAC_PI_2)],
        ));
        assert_eq!(at_end.counted[0], 1);
        assert_eq!(at_end.removed[0], 0);
        // 25 m ahead instead: 16.9 > 8 at step 2, 19.2 > 15 at step 3, 22.0 <= 24 at step 4:
        // reachable only after the episode has ended at step 2, so the exit rule removes it.
        let after = count_episode(&hand_env(
            &[uav(100.0, 250.0, 1.0, 0.0), far],
            &[leaver, uav(125.0, 250.0, 5.0, FRAC_PI_2)],
        ));
        assert_eq!(after.counted[0], 0);
        assert_eq!(after.removed[0], 1);
    }

    #[test]
    fn an_evader_s_path_ends_at_its_first_state_outside_the_field() {
        let mut cfg = ScenarioConfig::paper(1, 1);
        cfg.evader_strategy.kind = StrategyChoice::Straight;
        cfg.evaders.a_v_range = [0.0, 0.0];
        let mut env = PursuitEnv::new(cfg).unwrap();
        env.set_states(
            &[uav(100.0, 100.0, 1.0, 0.0)],
            &[uav(490.0, 250.0, 5.0, 0.0)],
            &[crate::EvaderStrategy::Straight],
        )
        .unwrap();
        let paths = env.evader_paths(300);
        let xs: Vec<f64> = paths[0].iter().map(|e| e.x).collect();
        assert_eq!(xs, vec![495.0, 500.0, 505.0]);
        // The env itself is untouched: its evader is still where it was placed.
        assert_eq!(env.evaders()[0].x, 490.0);
    }
}
