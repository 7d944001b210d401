//! The critic against measured returns: issue 8's second diagnostic. A run's checkpoint flies
//! fresh episodes with its deterministic actors; at every step each pursuer's first critic
//! predicts Q_i(s, mu(o)), and the episode's own rewards give the return that Q_i estimates,
//! G_i,t = sum_k gamma^k reward_scale r_i,t+k up to the episode's end (no bootstrap: every
//! episode ends by capture, exit or the step limit). A critic that agrees with G on the
//! learner's own states is not what limits the actor; a large bias or a low correlation
//! would point at the targets (eq. 22).

use crate::algorithms::m3ddpg::ACTION_DIM;
use crate::error::{LearnError, Result};
use crate::learners::learner_from_checkpoint;
use crate::run::checkpoint::{self, Which};
use pursuit_sim::{derive_seed, PursuitEnv, StrategyChoice};
use serde::Serialize;
use std::path::Path;

/// Predicted against measured values over a span of episode steps.
#[derive(Debug, Clone, Serialize)]
pub struct ValueSpan {
    /// First step of the span.
    pub from_step: u32,
    /// (pursuer, step) pairs in it.
    pub rows: usize,
    /// Mean Q_i(s, mu(o)), in scaled reward units.
    pub mean_q: f64,
    /// Mean measured return G_i,t, in the same units.
    pub mean_return: f64,
}

/// The whole comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ValueCheck {
    /// The critics' units: every return and Q value is in rewards times this (the run's
    /// `train.reward_scale`, which the critics learn in).
    pub reward_scale: f64,
    /// Episodes flown.
    pub episodes: u64,
    /// (pursuer, step) pairs compared.
    pub rows: usize,
    /// Mean Q.
    pub mean_q: f64,
    /// Mean G.
    pub mean_return: f64,
    /// Root mean square of Q - G.
    pub rmse: f64,
    /// Pearson correlation of Q and G over all rows.
    pub correlation: f64,
    /// The same means per span of 10 steps.
    pub by_step: Vec<ValueSpan>,
}

const SPAN: u32 = 10;

/// Flies `episodes` episodes (seeds derived from `seed`, evaders flying `strategy`) with the
/// run's deterministic actors and compares its first critics with the measured returns.
pub fn value_check(
    dir: &Path,
    which: Which,
    strategy: StrategyChoice,
    episodes: u64,
    seed: u64,
) -> Result<ValueCheck> {
    let (tensors, meta, path) = checkpoint::load_which(dir, which)?;
    let (run, _, learner) = learner_from_checkpoint(&tensors, &meta, &path)?;
    let mut scenario = run.scenario.clone();
    scenario.evader_strategy.kind = strategy;
    let mut env = PursuitEnv::new(scenario)?;
    // The joint layout: every agent the learner flies (the pursuers, and a two-sided run's or
    // an exploit's evaders after them); one-sided it is the pursuers' own rows.
    let (n, obs_dim) = (env.joint_agents(), env.joint_observation_dim());
    let (gamma, scale) = (run.train.gamma, run.train.reward_scale);
    let mut obs = vec![0.0f32; n * obs_dim];
    let mut actions = vec![0.0f32; n * ACTION_DIM];
    let mut rewards = vec![0.0f32; n];
    // (q, g, step) for every pursuer and step of every episode.
    let mut pairs: Vec<(f64, f64, u32)> = Vec::new();
    for k in 0..episodes {
        env.reset(derive_seed(seed, k));
        env.joint_observations_into(&mut obs)?;
        // Per step: each pursuer's Q and scaled reward.
        let mut steps: Vec<(Vec<f32>, Vec<f64>)> = Vec::new();
        while !env.outcome().is_done() {
            learner.act(&obs, 1, &mut actions)?;
            let q = learner.q_values(&obs, &actions, 1)?;
            env.step_joint_into(&actions, &mut obs, &mut rewards)
                .map_err(|e| LearnError::Episode(e.to_string()))?;
            steps.push((q, rewards.iter().map(|&r| r as f64 * scale).collect()));
        }
        let mut to_go = vec![0.0f64; n];
        for (t, (q, r)) in steps.iter().enumerate().rev() {
            for i in 0..n {
                to_go[i] = r[i] + gamma * to_go[i];
                pairs.push((q[i] as f64, to_go[i], t as u32));
            }
        }
    }
    Ok(ValueCheck {
        reward_scale: scale,
        ..summarise(&pairs, episodes)
    })
}

fn summarise(pairs: &[(f64, f64, u32)], episodes: u64) -> ValueCheck {
    let rows = pairs.len().max(1) as f64;
    let mean_q = pairs.iter().map(|p| p.0).sum::<f64>() / rows;
    let mean_g = pairs.iter().map(|p| p.1).sum::<f64>() / rows;
    let rmse = (pairs.iter().map(|p| (p.0 - p.1).powi(2)).sum::<f64>() / rows).sqrt();
    let (mut sqq, mut sgg, mut sqg) = (0.0, 0.0, 0.0);
    for &(q, g, _) in pairs {
        sqq += (q - mean_q).powi(2);
        sgg += (g - mean_g).powi(2);
        sqg += (q - mean_q) * (g - mean_g);
    }
    let correlation = if sqq > 0.0 && sgg > 0.0 {
        sqg / (sqq * sgg).sqrt()
    } else {
        0.0
    };
    let spans = pairs.iter().map(|p| p.2 / SPAN).max().map_or(0, |s| s + 1);
    let by_step = (0..spans)
        .filter_map(|s| {
            let in_span: Vec<_> = pairs.iter().filter(|p| p.2 / SPAN == s).collect();
            (!in_span.is_empty()).then(|| ValueSpan {
                from_step: s * SPAN,
                rows: in_span.len(),
                mean_q: in_span.iter().map(|p| p.0).sum::<f64>() / in_span.len() as f64,
                mean_return: in_span.iter().map(|p| p.1).sum::<f64>() / in_span.len() as f64,
            })
        })
        .collect();
    ValueCheck {
        reward_scale: 1.0,
        episodes,
        rows: pairs.len(),
        mean_q,
        mean_return: mean_g,
        rmse,
        correlation,
        by_step,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_hand_made_pairs() {
        // Q = G + 1 everywhere: bias 1, rmse 1, correlation 1; steps 3 and 12 in two spans.
        let pairs = [(2.0, 1.0, 3), (4.0, 3.0, 12), (6.0, 5.0, 12)];
        let s = summarise(&pairs, 1);
        assert_eq!(s.rows, 3);
        assert!((s.mean_q - 4.0).abs() < 1e-12 && (s.mean_return - 3.0).abs() < 1e-12);
        assert!((s.rmse - 1.0).abs() < 1e-12 && (s.correlation - 1.0).abs() < 1e-12);
        assert_eq!(s.by_step.len(), 2);
        assert_eq!((s.by_step[1].from_step, s.by_step[1].rows), (10, 2));
        assert!((s.by_step[1].mean_q - 5.0).abs() < 1e-12);
    }
}
