//! The evaluation of the two-sided game (docs/model.md §9): N episodes in which one policy
//! moves both teams through the joint layout (a row per pursuer, then per learned evader),
//! summed up as a [`DuelStats`]. The learner crate composes that policy from any pursuer side
//! and any evader side, learned or scripted, for cross-play. Episode k of an evaluation with
//! seed s is `derive_seed(s, k)`, as in [`crate::evaluate`].

use crate::config::ScenarioConfig;
use crate::dynamics::ACTION_DIM;
use crate::env::{Outcome, PursuitEnv};
use crate::evaluation::{episode_seed, EvalError, EvalPlan};
use crate::state::StateView;
use crate::trajectory::TrajectoryWriter;
use serde::{Deserialize, Serialize};

/// Moves both teams of a two-sided episode.
pub trait JointPolicy {
    /// Writes the joint actions (agents x 2, the pursuers' then the evaders') for the state
    /// `view` and the joint observations `obs` (agents x width).
    fn act(&mut self, view: &StateView<'_>, obs: &[f32], actions: &mut [f32]);
}

/// Rates and returns of the two-sided game over a set of episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DuelStats {
    /// Episodes played.
    pub episodes: usize,
    /// Fraction of evaders out of the game at the end, captured or caught by the wall (the
    /// pursuers' score).
    pub caught_rate: f64,
    /// Half-width of the caught rate's 95 % interval (1.96 standard errors of the
    /// per-episode caught shares; 0 for one episode).
    #[serde(default)]
    pub caught_interval: f64,
    /// Fraction of evaders captured by a pursuer.
    pub capture_rate: f64,
    /// Fraction of evaders that left the field.
    pub exit_rate: f64,
    /// Fraction of episodes in which an evader left the field.
    #[serde(default)]
    pub exit_episode_rate: f64,
    /// Fraction of episodes with every evader out of the game.
    pub success_rate: f64,
    /// Fraction of episodes ended by a pursuer leaving the field.
    pub failure_rate: f64,
    /// Fraction of episodes the evaders lasted to the step limit.
    pub truncated_rate: f64,
    /// Mean episode length in steps.
    pub mean_steps: f64,
    /// Mean return per pursuer (each pursuer's rewards summed over the episode, averaged).
    pub pursuer_mean_return: f64,
    /// Mean return per evader.
    pub evader_mean_return: f64,
}

/// Plays `plan.episodes` episodes of the learned-evader `scenario` with `policy` moving both
/// teams. A scenario whose evaders are scripted is refused.
pub fn evaluate_duel(
    scenario: &ScenarioConfig,
    policy: &mut dyn JointPolicy,
    plan: EvalPlan,
) -> Result<DuelStats, EvalError> {
    evaluate_duel_recorded::<std::io::Sink>(scenario, policy, plan, None)
}

/// [`evaluate_duel`], writing every episode to `trajectories` when given (the trajectory
/// format of `crate::trajectory`, learned evaders labelled by the writer).
pub fn evaluate_duel_recorded<W: std::io::Write>(
    scenario: &ScenarioConfig,
    policy: &mut dyn JointPolicy,
    plan: EvalPlan,
    mut trajectories: Option<&mut TrajectoryWriter<W>>,
) -> Result<DuelStats, EvalError> {
    if !scenario.learned_evaders() {
        return Err(EvalError::Plan(
            "a two-sided evaluation needs evaders.policy = \"learned\"".into(),
        ));
    }
    let mut env = PursuitEnv::new(scenario.clone())?;
    let (n, m) = (env.n(), env.m());
    let (agents, width) = (env.joint_agents(), env.joint_observation_dim());
    let mut obs = vec![0.0; agents * width];
    let mut actions = vec![0.0; agents * ACTION_DIM];
    let mut rewards = vec![0.0; agents];
    let mut totals = DuelStats {
        episodes: plan.episodes as usize,
        caught_rate: 0.0,
        caught_interval: 0.0,
        capture_rate: 0.0,
        exit_rate: 0.0,
        exit_episode_rate: 0.0,
        success_rate: 0.0,
        failure_rate: 0.0,
        truncated_rate: 0.0,
        mean_steps: 0.0,
        pursuer_mean_return: 0.0,
        evader_mean_return: 0.0,
    };
    // Sums of the per-episode caught shares and of their squares, for the interval.
    let (mut share_sum, mut share_squares) = (0.0, 0.0);
    for k in 0..plan.episodes {
        env.reset(episode_seed(plan.seed, k));
        env.joint_observations_into(&mut obs).map_err(EvalError::Sim)?;
        if let Some(w) = trajectories.as_deref_mut() {
            w.header(&env, k).map_err(EvalError::Observer)?;
            w.initial_step(&env).map_err(EvalError::Observer)?;
        }
        let (mut captured, mut exited) = (0usize, 0usize);
        loop {
            policy.act(&env.view(), &obs, &mut actions);
            let outcome = env
                .step_joint_into(&actions, &mut obs, &mut rewards)
                .map_err(EvalError::Sim)?;
            if let Some(w) = trajectories.as_deref_mut() {
                w.step(&env).map_err(EvalError::Observer)?;
                if outcome.is_done() {
                    w.end(k, outcome, env.t()).map_err(EvalError::Observer)?;
                }
            }
            captured += env.captured_now().len();
            exited += env.exited_now().len();
            totals.pursuer_mean_return += rewards[..n].iter().map(|&r| r as f64).sum::<f64>() / n as f64;
            totals.evader_mean_return += rewards[n..].iter().map(|&r| r as f64).sum::<f64>() / m as f64;
            if outcome.is_done() {
                match outcome {
                    Outcome::Success => totals.success_rate += 1.0,
                    Outcome::Failure => totals.failure_rate += 1.0,
                    _ => totals.truncated_rate += 1.0,
                }
                break;
            }
        }
        let share = (captured + exited) as f64 / m as f64;
        share_sum += share;
        share_squares += share * share;
        totals.capture_rate += captured as f64 / m as f64;
        totals.exit_rate += exited as f64 / m as f64;
        totals.exit_episode_rate += if exited > 0 { 1.0 } else { 0.0 };
        totals.mean_steps += env.t() as f64;
    }
    let k = plan.episodes.max(1) as f64;
    for rate in [
        &mut totals.capture_rate,
        &mut totals.exit_rate,
        &mut totals.exit_episode_rate,
        &mut totals.success_rate,
        &mut totals.failure_rate,
        &mut totals.truncated_rate,
        &mut totals.mean_steps,
        &mut totals.pursuer_mean_return,
        &mut totals.evader_mean_return,
    ] {
        *rate /= k;
    }
    totals.caught_rate = totals.capture_rate + totals.exit_rate;
    if plan.episodes > 1 {
        let n = plan.episodes as f64;
        let variance = ((share_squares - share_sum * share_sum / n) / (n - 1.0)).max(0.0);
        totals.caught_interval = 1.96 * (variance / n).sqrt();
    }
    Ok(totals)
}
