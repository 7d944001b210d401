//! `pursuit-sim`: the battlefield of the multi-UAV pursuit-evasion game of Zhang et al. (2024),
//! restated in SPEC.md sections 1-6 and 8.
//!
//! Data flows config -> environment: a [`ScenarioConfig`] (TOML) builds a [`PursuitEnv`]
//! (one episode at a time, PettingZoo-style) or a [`VecEnv`] (B environments in one call);
//! [`policy`] has the non-learning baselines and [`trajectory`] writes episodes as JSON Lines.
//! The crate knows nothing of learning.

#![deny(missing_docs)]

pub mod allocation;
pub mod config;
pub mod dynamics;
pub mod env;
pub mod episode;
pub mod error;
pub(crate) mod evader;
pub mod observation;
pub mod overrides;
pub mod policy;
pub mod reward;
pub mod step_pool;
pub mod trajectory;
pub mod vec_env;

pub use config::{
    AllocationRule, CaptureCredit, DistanceShaping, EvaderStrategy, ExitPenaltyScope, ObservationEncoding,
    ScenarioConfig, ShapingTarget, StrategyChoice,
};
pub use dynamics::{Limits, UavState};
pub use env::{AgentId, Outcome, PursuitEnv, Step, StepInfo};
pub use episode::{play_episode, run_episode, EpisodeObserver, EpisodeSummary, EvalStats};
pub use error::{ConfigError, SimError};
pub use policy::{ExitAwareInterceptor, Policy, RandomPolicy, ScriptedInterceptor};
pub use reward::RewardTerms;
pub use step_pool::StepPool;
pub use vec_env::{derive_seed, VecEnv};
