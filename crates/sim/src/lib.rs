//! `pursuit-sim`: the battlefield of the multi-UAV pursuit-evasion game of Zhang et al. (2024),
//! stated in docs/model.md sections 1-6 and 8.
//!
//! Data flows config -> environment: a [`ScenarioConfig`] (TOML) builds a [`PursuitEnv`]
//! (one episode at a time, PettingZoo-style) or a [`VecEnv`] (B environments in one call);
//! [`baselines`] has the policies without learning and [`trajectory`] writes episodes as JSON Lines.
//! The crate knows nothing of learning.

#![deny(missing_docs)]

pub mod allocation;
pub mod baselines;
pub mod bench;
pub mod bound;
pub mod config;
pub mod duel;
pub mod duel_eval;
pub mod dynamics;
pub mod env;
pub mod episode;
pub mod error;
pub(crate) mod evader;
pub mod evaluation;
pub mod geometry;
pub mod observation;
pub mod overrides;
pub mod policy;
pub mod reward;
pub mod seed;
pub mod side;
pub mod spatial;
pub mod state;
pub(crate) mod steering;
pub mod step_pool;
pub mod targets;
pub mod trajectory;
pub mod vec_env;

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
pub use evaluation::{episode_seed, evaluate, evaluate_parallel, EvalError, EvalPlan, EvalStats};
pub use policy::Policy;
pub use reward::RewardTerms;
pub use seed::derive_seed;
pub use side::Side;
pub use state::StateView;
pub use step_pool::StepPool;
pub use vec_env::{Autoreset, VecEnv};
