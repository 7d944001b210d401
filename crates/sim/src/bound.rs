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
//! v_max), so no pursuer policy can capture an evader that is not reachable. The bound
//! (reachable evaders over all evaders) is an upper bound on the expected capture rate:
//! - it ignores the turn rate, the field's edges (a pursuer may fly out to reach a point),
//!   that one exit ends the episode, and that one pursuer cannot be in two places;
//! - a capture changes which random draws the other evaders' straight manoeuvres get, but
//!   not their law: every path is distributed as it is flown here.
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
    /// The upper bound: the fraction of evaders some pursuer could reach.
    pub bound: f64,
    /// The turn-aware estimate: the same, each pursuer first turning toward the point.
    pub turn_aware: f64,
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
    let cfg = env.config().clone();
    let (dt, radius) = (cfg.episode.dt, cfg.sensing.capture_radius);
    let limits = *env.pursuer_limits();
    let (mut evaders, mut reachable, mut turn_reachable) = (0u64, 0u64, 0u64);
    for k in 0..episodes {
        env.reset(derive_seed(seed, k));
        let paths = env.evader_paths(cfg.episode.max_steps);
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
                    cfg.episode.max_steps as usize,
                )
            })
            .collect();
        for path in &paths {
            evaders += 1;
            let caught = |turning: bool| {
                path.iter().enumerate().any(|(t, e)| {
                    pursuers
                        .iter()
                        .any(|p| p.can_reach([e.x, e.y], t + 1, radius, turning))
                })
            };
            reachable += caught(false) as u64;
            turn_reachable += caught(true) as u64;
        }
    }
    let total = evaders.max(1) as f64;
    Ok(CaptureBound {
        episodes,
        strategy,
        evaders,
        bound: reachable as f64 / total,
        turn_aware: turn_reachable as f64 / total,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::UavState;

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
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
