//! The one evaluation of the toolkit: N episodes of any pursuer policy (learned, scripted,
//! random) against one evader strategy, summed up as an [`EvalStats`]. `pursuit eval`,
//! `report`, `reproduce`, the trainer's periodic evaluation, PSO-M3DDPG's fitness and the
//! Python package all sum their episodes up with it: [`evaluate`] plays them one after the
//! other with one policy, [`evaluate_parallel`] over the cores with a fresh deterministic
//! policy per episode (the same numbers), and [`EvalStats::from_summaries`] sums up
//! episodes flown elsewhere (PSO-M3DDPG's members, whose transitions also feed the buffer).
//!
//! Episode k of an evaluation with seed s is the episode `derive_seed(s, k)`: two policies
//! evaluated with the same seed meet the same initial states and evader draws.
//!
//! Beside it: [`two_sided`], the same for the two-sided game (both teams' policies), and
//! [`bound`], the reachability bound every policy's capture rate stays under.

pub mod bound;
pub mod two_sided;

use crate::config::{ScenarioConfig, StrategyChoice};
use crate::env::{Outcome, PursuitEnv};
use crate::episode::{play_episode, EpisodeObserver, EpisodeSummary};
use crate::error::{ConfigError, SimError};
use crate::policy::Policy;
use crate::seed::derive_seed;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io;

/// The evaluation seed every evaluating command and Python function uses when none is given:
/// the report seed of `experiments/seeds.toml`, the episodes the results tables are on, so that
/// an evaluation with the defaults reads as the tables do. Choices (screening, tuning, defaults)
/// belong on [`DEVELOPMENT_EVAL_SEED`] instead.
pub const DEFAULT_EVAL_SEED: u64 = 4_000_000;

/// The development evaluation seed of `experiments/seeds.toml`: the episodes every choice is
/// measured on, kept apart from [`DEFAULT_EVAL_SEED`]'s report episodes.
pub const DEVELOPMENT_EVAL_SEED: u64 = 1_000_000;

/// Episodes (per evader strategy) an evaluation plays when none is given: the results tables'
/// count.
pub const DEFAULT_EVAL_EPISODES: u64 = 500;

/// Which episodes an evaluation plays and how it discounts their returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalPlan {
    /// Episodes played.
    pub episodes: u64,
    /// Seed of the whole evaluation; episode k uses [`episode_seed`]`(seed, k)`.
    pub seed: u64,
    /// Discount of `mean_discounted_return`, in (0, 1] (Table 1: 0.98).
    pub gamma: f64,
}

impl EvalPlan {
    /// `episodes` episodes from `seed`, discounted with Table 1's 0.98.
    pub fn new(episodes: u64, seed: u64) -> Self {
        EvalPlan {
            episodes,
            seed,
            gamma: 0.98,
        }
    }

    /// The same plan discounted with `gamma`.
    pub fn with_gamma(self, gamma: f64) -> Self {
        EvalPlan { gamma, ..self }
    }
}

/// The seed of episode `k` of an evaluation seeded with `seed`.
pub fn episode_seed(seed: u64, k: u64) -> u64 {
    derive_seed(seed, k)
}

/// Rates and returns over a set of evaluation episodes against one strategy (one line of
/// `pursuit eval`, one row of a run's `eval.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalStats {
    /// Episodes played.
    pub episodes: usize,
    /// The evader strategy evaluated against.
    pub strategy: StrategyChoice,
    /// Fraction of evaders captured.
    pub capture_rate: f64,
    /// Fraction of episodes with every evader captured.
    pub success_rate: f64,
    /// Fraction of episodes ended by a UAV leaving the field.
    pub failure_rate: f64,
    /// Fraction of episodes truncated at the step limit.
    pub truncated_rate: f64,
    /// Mean steps of the successful episodes (null when none succeeded).
    pub mean_steps_to_success: Option<f64>,
    /// Mean pursuer collisions (pairs coming within the danger distance) per episode.
    pub collisions_per_episode: f64,
    /// Fraction of evaders that escaped (swarm rules, `episode.exit_rule`; 0 under the paper's).
    #[serde(default)]
    pub escape_rate: f64,
    /// Fraction of episodes in which half the evaders (rounded up) were captured.
    #[serde(default)]
    pub half_caught_rate: f64,
    /// Mean step at which half the evaders had been captured, over the episodes where that
    /// came (null when it never did).
    #[serde(default)]
    pub mean_steps_to_half: Option<f64>,
    /// Mean episode length in steps.
    #[serde(default)]
    pub mean_steps: f64,
    /// Mean global return (every pursuer's reward summed over the episode).
    #[serde(default)]
    pub mean_return: f64,
    /// Mean global return discounted by `gamma` per step from the first step.
    #[serde(default)]
    pub mean_discounted_return: f64,
    /// The discount of `mean_discounted_return`.
    #[serde(default)]
    pub gamma: f64,
    /// Evaders per episode: the capture rate is the captures over `episodes * evaders`.
    #[serde(default)]
    pub evaders: usize,
    /// Evaders captured in each episode, in episode order: what an interval that resamples
    /// whole episodes reads (the evaders of one episode are not independent). Kept by the
    /// evaluation; `pursuit eval` prints it only with `--per-episode` ([`EvalStats::summary`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode_captures: Option<Vec<u32>>,
}

impl EvalStats {
    /// Statistics of `summaries`, each with `m` evaders, against `strategy`; returns
    /// discounted with `gamma` (`EpisodeSummary::discounted_return` must use the same).
    pub fn from_summaries(
        summaries: &[EpisodeSummary],
        m: usize,
        strategy: StrategyChoice,
        gamma: f64,
    ) -> Self {
        let k = summaries.len().max(1) as f64;
        let count = |o: Outcome| summaries.iter().filter(|s| s.outcome == o).count() as f64;
        let mean = |f: fn(&EpisodeSummary) -> f64| summaries.iter().map(f).sum::<f64>() / k;
        let successes: Vec<f64> = summaries
            .iter()
            .filter(|s| s.outcome == Outcome::Success)
            .map(|s| s.steps as f64)
            .collect();
        let halves: Vec<f64> = summaries
            .iter()
            .filter_map(|s| s.steps_to_half.map(f64::from))
            .collect();
        EvalStats {
            episodes: summaries.len(),
            strategy,
            capture_rate: summaries.iter().map(|s| s.captures).sum::<usize>() as f64 / (k * m as f64),
            success_rate: count(Outcome::Success) / k,
            failure_rate: count(Outcome::Failure) / k,
            truncated_rate: count(Outcome::Truncated) / k,
            mean_steps_to_success: (!successes.is_empty())
                .then(|| successes.iter().sum::<f64>() / successes.len() as f64),
            collisions_per_episode: summaries.iter().map(|s| s.collisions).sum::<usize>() as f64 / k,
            escape_rate: summaries.iter().map(|s| s.escapes).sum::<usize>() as f64 / (k * m as f64),
            half_caught_rate: halves.len() as f64 / k,
            mean_steps_to_half: (!halves.is_empty())
                .then(|| halves.iter().sum::<f64>() / halves.len() as f64),
            mean_steps: mean(|s| s.steps as f64),
            mean_return: mean(|s| s.global_return),
            mean_discounted_return: mean(|s| s.discounted_return),
            gamma,
            evaders: m,
            episode_captures: Some(summaries.iter().map(|s| s.captures as u32).collect()),
        }
    }

    /// The statistics without the per-episode captures: the line people read.
    pub fn summary(mut self) -> Self {
        self.episode_captures = None;
        self
    }
}

/// Why an evaluation stopped.
#[derive(Debug)]
pub enum EvalError {
    /// The scenario, with the strategy set, is not valid.
    Config(ConfigError),
    /// The plan is not valid (a discount outside (0, 1]).
    Plan(String),
    /// The env refused the policy's actions.
    Sim(SimError),
    /// The observer failed (a trajectory file could not be written, or it asked to stop).
    Observer(io::Error),
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Config(e) => e.fmt(f),
            EvalError::Plan(why) => write!(f, "evaluation: {why}"),
            EvalError::Sim(e) => write!(f, "evaluation episode: {e}"),
            EvalError::Observer(e) => write!(f, "evaluation: {e}"),
        }
    }
}

impl std::error::Error for EvalError {}

impl From<ConfigError> for EvalError {
    fn from(e: ConfigError) -> Self {
        EvalError::Config(e)
    }
}

/// Plays `plan.episodes` episodes of `scenario` with every evader flying `strategy` and
/// `policy` flying the pursuers, showing each to `observer` as episode 0, 1, ...; the
/// statistics over them.
pub fn evaluate(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    policy: &mut dyn Policy,
    plan: EvalPlan,
    observer: &mut dyn EpisodeObserver,
) -> Result<EvalStats, EvalError> {
    policy.check_budget(scenario).map_err(EvalError::Plan)?;
    let mut env = PursuitEnv::new(against(scenario, strategy, plan)?)?;
    let mut summaries = Vec::with_capacity(plan.episodes as usize);
    for k in 0..plan.episodes {
        let seed = episode_seed(plan.seed, k);
        summaries.push(play_episode(&mut env, policy, seed, k, plan.gamma, observer).map_err(episode_error)?);
    }
    Ok(EvalStats::from_summaries(
        &summaries,
        env.m(),
        strategy,
        plan.gamma,
    ))
}

/// [`evaluate`] over the cores, each episode flown by a fresh policy from `policy`, without
/// an observer. For a policy that keeps no state between episodes (a trained actor, the
/// scripted interceptors) the statistics are exactly [`evaluate`]'s, for any thread count;
/// a random policy would draw a different stream per episode.
pub fn evaluate_parallel<P: Policy>(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    policy: impl Fn() -> P + Sync,
    plan: EvalPlan,
) -> Result<EvalStats, EvalError> {
    policy().check_budget(scenario).map_err(EvalError::Plan)?;
    let scenario = against(scenario, strategy, plan)?;
    let m = scenario.n_evaders();
    let summaries: Vec<EpisodeSummary> = (0..plan.episodes)
        .into_par_iter()
        .map(|k| {
            let mut env = PursuitEnv::new(scenario.clone())?;
            let seed = episode_seed(plan.seed, k);
            play_episode(&mut env, &mut policy(), seed, k, plan.gamma, &mut ()).map_err(episode_error)
        })
        .collect::<Result<_, _>>()?;
    Ok(EvalStats::from_summaries(&summaries, m, strategy, plan.gamma))
}

/// `scenario` with every evader flying `strategy`, validated, for a valid `plan`.
fn against(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    plan: EvalPlan,
) -> Result<ScenarioConfig, EvalError> {
    if !(plan.gamma > 0.0 && plan.gamma <= 1.0) {
        return Err(EvalError::Plan(format!(
            "gamma = {} must be in (0, 1]",
            plan.gamma
        )));
    }
    let mut scenario = scenario.clone();
    scenario.evader_strategy.kind = strategy;
    scenario.validate()?;
    Ok(scenario)
}

/// The env's refusal of an action, or the observer's own error.
fn episode_error(e: io::Error) -> EvalError {
    match e.get_ref().and_then(|inner| inner.downcast_ref::<SimError>()) {
        Some(sim) => EvalError::Sim(sim.clone()),
        None => EvalError::Observer(e),
    }
}
