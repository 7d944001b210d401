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
use crate::dynamics::{wrap_angle, UavState};
use crate::env::PursuitEnv;
use crate::error::ConfigError;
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
                    cfg.episode.max_steps,
                )
            })
            .collect();
        for path in &paths {
            evaders += 1;
            let caught = |turning: bool| {
                path.iter()
                    .enumerate()
                    .any(|(t, e)| pursuers.iter().any(|p| p.can_reach(e, t + 1, radius, turning)))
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

/// How far one pursuer can get from its initial state.
struct Reach {
    start: UavState,
    /// reach[t]: the farthest distance after t steps (reach[0] = 0).
    reach: Vec<f64>,
    /// The largest heading change per step.
    turn_per_step: f64,
}

impl Reach {
    fn new(start: &UavState, top_speed: f64, max_accel: f64, max_turn: f64, dt: f64, steps: u32) -> Self {
        let mut reach = Vec::with_capacity(steps as usize + 1);
        reach.push(0.0);
        let mut v = start.v;
        for _ in 0..steps {
            v = (v + max_accel.max(0.0) * dt).min(top_speed.max(v));
            reach.push(reach.last().unwrap() + v * dt);
        }
        Reach {
            start: *start,
            reach,
            turn_per_step: max_turn.abs() * dt,
        }
    }

    /// Whether the pursuer can be within `radius` of `e` after `t` steps; `turning` loses the
    /// steps needed to turn toward it first.
    fn can_reach(&self, e: &UavState, t: usize, radius: f64, turning: bool) -> bool {
        let (dx, dy) = (e.x - self.start.x, e.y - self.start.y);
        let need = (dx * dx + dy * dy).sqrt() - radius;
        if need <= 0.0 {
            return true;
        }
        let lost = if turning {
            let error = wrap_angle(dy.atan2(dx) - self.start.heading).abs();
            if self.turn_per_step > 0.0 {
                (error / self.turn_per_step).ceil() as usize
            } else if error > 0.0 {
                usize::MAX
            } else {
                0
            }
        } else {
            0
        };
        // Turning first: the distance covered in the remaining steps, at the speeds it has
        // gained by then (reach[t] - reach[lost]).
        match t.checked_sub(lost) {
            Some(_) if lost < self.reach.len() && t < self.reach.len() => {
                self.reach[t] - self.reach[lost] >= need
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uav(x: f64, y: f64, v: f64, heading: f64) -> UavState {
        UavState { x, y, v, heading }
    }

    #[test]
    fn the_reach_is_the_sum_of_the_speeds_of_eq_2() {
        // From 1 m/s, +1 m/s per 1 s step up to 2.5: speeds 2, 2.5, 2.5, ..
        let r = Reach::new(&uav(0.0, 0.0, 1.0, 0.0), 2.5, 1.0, 0.5, 1.0, 4);
        assert_eq!(r.reach, vec![0.0, 2.0, 4.5, 7.0, 9.5]);
        // A point 10 m ahead with a 2 m radius needs 8 m: reachable after 4 steps, not 3.
        assert!(r.can_reach(&uav(10.0, 0.0, 0.0, 0.0), 4, 2.0, false));
        assert!(!r.can_reach(&uav(10.0, 0.0, 0.0, 0.0), 3, 2.0, false));
        // Inside the radius from the start: reachable at once.
        assert!(r.can_reach(&uav(1.0, 0.0, 0.0, 0.0), 0, 2.0, false));
    }

    #[test]
    fn turning_first_costs_the_steps_of_the_turn() {
        // The point is straight behind: pi / 0.5 = 6.3 -> 7 steps of turning.
        let r = Reach::new(&uav(0.0, 0.0, 2.5, 0.0), 2.5, 1.0, 0.5, 1.0, 20);
        let behind = uav(-20.0, 0.0, 0.0, 0.0);
        assert!(r.can_reach(&behind, 8, 0.0, false));
        assert!(
            !r.can_reach(&behind, 14, 0.0, true),
            "7 turning steps + 8 flying steps are 15"
        );
        assert!(r.can_reach(&behind, 15, 0.0, true));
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
