//! `pursuit-sim`: the battlefield of the multi-UAV pursuit-evasion game of Zhang et al. (2024),
//! stated in docs/model.md sections 1-6 and 8.
//!
//! Data flows config -> environment: a [`ScenarioConfig`] (TOML) builds a [`PursuitEnv`]
//! (one episode at a time, PettingZoo-style) or a [`VecEnv`] (B environments in one call);
//! [`baselines`] has the policies without learning and [`trajectory`] writes episodes as JSON Lines.
//! The crate knows nothing of learning.
//!
//! Its rooms, one folder each: `world/` (the config, the dynamics, the env and `VecEnv`, the
//! observations, rewards, allocation and spatial index), `flyers/` (the evaders' manoeuvres and
//! the baselines, the search among them), `duel/` (the two-sided game: its rules, its config
//! and the env's two-sided API), `evaluation/` (one evaluation for both games, and the
//! reachability bound) and `formats/` (trajectories, overrides).

#![deny(missing_docs)]

// The crate in rooms (one folder each); the modules keep their flat paths
// (`pursuit_sim::config`, `pursuit_sim::trajectory`, ...) through the re-exports below.
mod flyers;
mod formats;
mod world;

pub mod duel;
pub mod error;
pub mod evaluation;

pub use evaluation::{bound, two_sided as duel_eval};
pub use flyers::{baselines, targets};
pub(crate) use flyers::{evader, steering};
pub use formats::{overrides, trajectory};
pub use world::{
    allocation, bench, config, dynamics, env, episode, geometry, observation, policy, reward, seed, side,
    spatial, state, step_pool, vec_env,
};

pub use baselines::{
    Baseline, EvaderBaseline, ExitAwareInterceptor, FleeEvaders, Planner, RandomPolicy, ScriptedInterceptor,
};
pub use bound::{capture_bound, BoundError, CaptureBound};
pub use config::{
    AllocationRule, CaptureCredit, DistanceShaping, DuelConfig, EvaderStrategy, ExitPenaltyScope, ExitRule,
    ObservationEncoding, Reallocation, ScenarioConfig, ShapingTarget, SidePolicy, StrategyChoice,
};
pub use duel::{evader_observation_dim, EvaderRewardTerms};
pub use duel_eval::{evaluate_duel, evaluate_duel_recorded, DuelStats, JointPolicy};
pub use dynamics::{Limits, UavState, ACTION_DIM};
pub use env::{AgentId, Outcome, PursuitEnv, Step, StepInfo};
pub use episode::{play_episode, EpisodeObserver, EpisodeSummary, Watch};
pub use error::{ConfigError, SimError};
pub use evaluation::{
    episode_seed, evaluate, evaluate_parallel, EvalError, EvalPlan, EvalStats, DEFAULT_EVAL_EPISODES,
    DEFAULT_EVAL_SEED, DEVELOPMENT_EVAL_SEED,
};
pub use policy::Policy;
pub use reward::RewardTerms;
pub use seed::derive_seed;
pub use side::Side;
pub use state::StateView;
pub use step_pool::StepPool;
pub use vec_env::{Autoreset, VecEnv};
