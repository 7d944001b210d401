//! Running whole episodes with a policy, optionally writing them as trajectories, and the
//! evaluation statistics over many episodes (the rows of `pursuit eval`).

use crate::env::{Outcome, PursuitEnv};
use crate::policy::Policy;
use crate::trajectory::TrajectoryWriter;
use serde::Serialize;
use std::io::{self, Write};

/// What one episode came to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeSummary {
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u32,
    /// Evaders captured.
    pub captures: usize,
    /// Pursuer pairs that came within the danger distance.
    pub collisions: usize,
    /// Sum over pursuers and steps of r_i (the global return).
    pub global_return: f64,
}

/// Watches an episode as it is played (trajectory files, replay-buffer transitions).
pub trait EpisodeObserver {
    /// Right after the reset of episode `episode`.
    fn reset(&mut self, _env: &PursuitEnv, _episode: u64) -> io::Result<()> {
        Ok(())
    }

    /// After every step: the observations it started from, the actions, the rewards and
    /// the observations after it (for the last step, the episode's final ones); `env` is the
    /// state after the step.
    fn step(
        &mut self,
        _env: &PursuitEnv,
        _obs: &[f32],
        _actions: &[f32],
        _rewards: &[f32],
        _next_obs: &[f32],
    ) -> io::Result<()> {
        Ok(())
    }

    /// After the last step.
    fn end(&mut self, _episode: u64, _summary: &EpisodeSummary) -> io::Result<()> {
        Ok(())
    }
}

/// Watches nothing.
impl EpisodeObserver for () {}

impl<W: Write> EpisodeObserver for TrajectoryWriter<W> {
    fn reset(&mut self, env: &PursuitEnv, episode: u64) -> io::Result<()> {
        self.header(env, episode)?;
        self.initial_step(env)
    }

    fn step(&mut self, env: &PursuitEnv, _: &[f32], _: &[f32], _: &[f32], _: &[f32]) -> io::Result<()> {
        TrajectoryWriter::step(self, env)
    }

    fn end(&mut self, episode: u64, summary: &EpisodeSummary) -> io::Result<()> {
        TrajectoryWriter::end(self, episode, summary.outcome, summary.steps)
    }
}

/// Plays episode `seed` to its end with `policy`, showing every step to `observer`.
pub fn play_episode(
    env: &mut PursuitEnv,
    policy: &mut dyn Policy,
    seed: u64,
    episode: u64,
    observer: &mut dyn EpisodeObserver,
) -> io::Result<EpisodeSummary> {
    let n = env.n();
    let mut obs = vec![0.0f32; n * env.observation_dim()];
    let mut next = vec![0.0f32; n * env.observation_dim()];
    let mut rewards = vec![0.0f32; n];
    let mut actions = vec![0.0f32; 2 * n];
    env.reset_state_into(seed, &mut obs);
    observer.reset(env, episode)?;
    let mut summary = EpisodeSummary {
        outcome: Outcome::Running,
        steps: 0,
        captures: 0,
        collisions: 0,
        global_return: 0.0,
    };
    while !summary.outcome.is_done() {
        policy.act(env, &obs, &mut actions);
        summary.outcome = env
            .step_into(&actions, &mut next, &mut rewards)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.to_string()))?;
        summary.steps += 1;
        summary.captures += env.captured_now().len();
        summary.collisions += env.collisions_now();
        summary.global_return += env.reward_terms().iter().map(|t| t.total()).sum::<f64>();
        observer.step(env, &obs, &actions, &rewards, &next)?;
        std::mem::swap(&mut obs, &mut next);
    }
    observer.end(episode, &summary)?;
    Ok(summary)
}

/// Plays episode `seed` to its end with `policy`; with a writer, records it as `episode`.
pub fn run_episode<W: Write>(
    env: &mut PursuitEnv,
    policy: &mut dyn Policy,
    seed: u64,
    episode: u64,
    writer: Option<&mut TrajectoryWriter<W>>,
) -> io::Result<EpisodeSummary> {
    match writer {
        Some(w) => play_episode(env, policy, seed, episode, w),
        None => play_episode(env, policy, seed, episode, &mut ()),
    }
}

/// Rates over a set of evaluation episodes (the `pursuit eval` line).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalStats {
    /// Episodes played.
    pub episodes: usize,
    /// The evader strategy evaluated against.
    pub strategy: String,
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
}

impl EvalStats {
    /// Statistics of `summaries`, each with `m` evaders, against `strategy`.
    pub fn from_summaries(summaries: &[EpisodeSummary], m: usize, strategy: &str) -> Self {
        let k = summaries.len().max(1) as f64;
        let count = |o: Outcome| summaries.iter().filter(|s| s.outcome == o).count() as f64;
        let successes: Vec<f64> = summaries
            .iter()
            .filter(|s| s.outcome == Outcome::Success)
            .map(|s| s.steps as f64)
            .collect();
        EvalStats {
            episodes: summaries.len(),
            strategy: strategy.to_string(),
            capture_rate: summaries.iter().map(|s| s.captures).sum::<usize>() as f64 / (k * m as f64),
            success_rate: count(Outcome::Success) / k,
            failure_rate: count(Outcome::Failure) / k,
            truncated_rate: count(Outcome::Truncated) / k,
            mean_steps_to_success: (!successes.is_empty())
                .then(|| successes.iter().sum::<f64>() / successes.len() as f64),
            collisions_per_episode: summaries.iter().map(|s| s.collisions).sum::<usize>() as f64 / k,
        }
    }
}
