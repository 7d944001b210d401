//! Running whole episodes with a policy, shown step by step to an observer (a trajectory
//! file, a replay buffer); `evaluation.rs` sums many of them up.

use crate::dynamics::ACTION_DIM;
use crate::env::{Outcome, PursuitEnv};
use crate::policy::Policy;
use crate::trajectory::TrajectoryWriter;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// What one episode came to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeSummary {
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u32,
    /// Evaders captured.
    pub captures: usize,
    /// Evaders that escaped (swarm rules, `episode.exit_rule`; 0 under the paper's).
    pub escapes: usize,
    /// The step at which half the evaders (rounded up) had been captured, if it came.
    pub steps_to_half: Option<u32>,
    /// Pursuer pairs that came within the danger distance.
    pub collisions: usize,
    /// Sum over pursuers and steps of r_i (the global return).
    pub global_return: f64,
    /// The global return with step t's rewards weighted by gamma^t (t = 0 first).
    pub discounted_return: f64,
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

/// Plays episode `seed` to its end with `policy`, showing every step to `observer`; returns
/// discounted by `gamma`. An action the env refuses comes back as an `InvalidData` error
/// wrapping the `SimError`.
pub fn play_episode(
    env: &mut PursuitEnv,
    policy: &mut dyn Policy,
    seed: u64,
    episode: u64,
    gamma: f64,
    observer: &mut dyn EpisodeObserver,
) -> io::Result<EpisodeSummary> {
    let n = env.n();
    let mut obs = vec![0.0f32; n * env.observation_dim()];
    let mut next = vec![0.0f32; n * env.observation_dim()];
    let mut rewards = vec![0.0f32; n];
    let mut actions = vec![0.0f32; ACTION_DIM * n];
    env.reset_state_into(seed, &mut obs);
    observer.reset(env, episode)?;
    let mut summary = EpisodeSummary {
        outcome: Outcome::Running,
        steps: 0,
        captures: 0,
        escapes: 0,
        steps_to_half: None,
        collisions: 0,
        global_return: 0.0,
        discounted_return: 0.0,
    };
    let mut weight = 1.0;
    while !summary.outcome.is_done() {
        policy.act(&env.view(), &obs, &mut actions);
        summary.outcome = env
            .step_into(&actions, &mut next, &mut rewards)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
        summary.steps += 1;
        summary.captures += env.captured_now().len();
        if summary.steps_to_half.is_none() && 2 * summary.captures >= env.m() {
            summary.steps_to_half = Some(summary.steps);
        }
        summary.collisions += env.collisions_now();
        let reward = env.reward_terms().iter().map(|t| t.total()).sum::<f64>();
        summary.global_return += reward;
        summary.discounted_return += weight * reward;
        weight *= gamma;
        observer.step(env, &obs, &actions, &rewards, &next)?;
        std::mem::swap(&mut obs, &mut next);
    }
    summary.escapes = env.escaped();
    observer.end(episode, &summary)?;
    Ok(summary)
}

/// What a program watching an evaluation needs: it stops the evaluation at the next episode
/// once `stop` is raised (Ctrl-C), and writes every episode to `writer` when there is one.
pub struct Watch<'a, W: Write> {
    /// Raised to stop between episodes.
    pub stop: Option<&'a AtomicBool>,
    /// Where the episodes go as trajectories.
    pub writer: Option<TrajectoryWriter<W>>,
}

impl<W: Write> EpisodeObserver for Watch<'_, W> {
    fn reset(&mut self, env: &PursuitEnv, episode: u64) -> io::Result<()> {
        if self.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Err(io::Error::new(
                io::ErrorKind::Interrupted,
                "interrupted by Ctrl-C during evaluation",
            ));
        }
        self.writer
            .as_mut()
            .map_or(Ok(()), |w| EpisodeObserver::reset(w, env, episode))
    }

    fn step(
        &mut self,
        env: &PursuitEnv,
        obs: &[f32],
        actions: &[f32],
        rewards: &[f32],
        next: &[f32],
    ) -> io::Result<()> {
        self.writer.as_mut().map_or(Ok(()), |w| {
            EpisodeObserver::step(w, env, obs, actions, rewards, next)
        })
    }

    fn end(&mut self, episode: u64, summary: &EpisodeSummary) -> io::Result<()> {
        self.writer
            .as_mut()
            .map_or(Ok(()), |w| EpisodeObserver::end(w, episode, summary))
    }
}
