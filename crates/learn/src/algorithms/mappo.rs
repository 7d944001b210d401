//! MAPPO (Yu et al., "The surprising effectiveness of PPO in cooperative multi-agent games",
//! NeurIPS 2022; docs/model.md §7b, eqs. M5-M8) for the pursuers: one stochastic actor shared by every pursuer, one value
//! function that sees every pursuer's observation (its own first), trained on-policy.
//!
//! Each iteration collects `rollout_steps` steps of `envs` environments; every pursuer's
//! action is drawn from a Gaussian around the actor's output, mean = tanh(net(o)), with a
//! learned log standard deviation per action component (the environment gets the draw
//! clipped to [-1, 1]; the log-probability is of the draw itself). Advantages come from GAE
//! (Schulman et al. 2016) on each pursuer's own reward, bootstrapped from the value of the
//! final observation at the step limit and from zero at a terminal step. Then `epochs` passes
//! of `minibatches` minibatches minimise PPO's clipped surrogate (Schulman et al. 2017) for
//! the actor and the squared error to the GAE returns for the value function, each by Adam
//! with the run's gradient-norm clip. With `anchor` > 0 the actor's objective also holds a
//! cloning term toward the actor it started from (the clone of `train.actor_init`, kept
//! frozen): `anchor` x the mean over rows of half the squared distance between the two mean
//! actions, its weight falling linearly to 0 over `anchor_updates` actor updates, so that
//! RL improves on the clone without first forgetting it (kickstarting, Schmitt et al. 2018).
//! The deterministic policy (the mean) is the same
//! tanh network the other learners have, so evaluation, reports and cross-play read it
//! unchanged.
//!
//! Both networks are the hand-written CPU MLP (`cpu_mlp.rs`); the parameters are flat vectors
//! in `Mlp::flatten`'s order, the actor's followed by its two log standard deviations.

use crate::algorithms::m3ddpg::ACTION_DIM;
use crate::data::noise::standard_normal;
use crate::error::Result;
use crate::nets::adam::Adam;
use crate::nets::cpu_mlp::{MlpShape, Tape};
use crate::nets::network::{mean_and_variance, Mlp, OutputActivation};
use candle_core::Device;
use pursuit_runs::config::{MappoConfig, TrainConfig, ValueInput};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// ln(2 pi) / 2, the Gaussian log-density's constant per component.
const HALF_LN_TAU: f64 = 0.918_938_533_204_672_8;
/// Bounds on the log standard deviation: the policy neither collapses nor explodes.
const LOG_STD_RANGE: (f32, f32) = (-5.0, 1.0);
/// The actor's output layer starts this much smaller than `Mlp::new` draws it, so that a
/// fresh policy's means start near zero (the usual PPO initialisation).
const FRESH_OUTPUT_SCALE: f32 = 0.1;

/// What one PPO update measured, averaged over its minibatches.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PpoStats {
    /// The clipped surrogate loss (0 when the actor did not move).
    pub policy_loss: f64,
    /// The anchor term (weight included; 0 when it is off or the actor did not move).
    pub anchor_loss: f64,
    /// Half the squared error of the value function.
    pub value_loss: f64,
    /// Mean value prediction over the rollout.
    pub value_mean: f64,
    /// Mean of (ratio - 1) - ln ratio, an estimate of KL(old || new).
    pub approx_kl: f64,
    /// Fraction of samples whose ratio was outside the clip range.
    pub clip_fraction: f64,
    /// The policy's entropy per agent (nats).
    pub entropy: f64,
    /// Whether the actor moved (false in the value warm-up).
    pub actor_moved: bool,
}

/// One iteration's samples: row r = (t * envs + b) * n + i is pursuer i of environment b at
/// step t.
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    obs: Vec<f32>,
    actions: Vec<f32>,
    log_probs: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    /// Per (t, b): the episode ended at this step.
    done: Vec<bool>,
    /// Per row: the value of the final observation when the episode hit the step limit at this
    /// step (0 at a terminal step or when it goes on).
    bootstrap: Vec<f32>,
    steps: usize,
    advantages: Vec<f32>,
    returns: Vec<f32>,
}

impl Rollout {
    /// Forgets the samples (the buffers are kept).
    pub fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.log_probs.clear();
        self.values.clear();
        self.rewards.clear();
        self.done.clear();
        self.bootstrap.clear();
        self.steps = 0;
    }

    /// Steps stored.
    pub fn steps(&self) -> usize {
        self.steps
    }
}

/// MAPPO's networks, optimisers and scratch.
pub struct Mappo {
    cfg: MappoConfig,
    gamma: f64,
    reward_scale: f64,
    max_grad_norm: Option<f64>,
    n: usize,
    obs_dim: usize,
    actor_shape: MlpShape,
    /// The actor MLP's parameters, then the log standard deviation of each action component.
    actor: Vec<f32>,
    value_shape: MlpShape,
    value: Vec<f32>,
    /// The starting actor's MLP parameters, frozen, when `anchor` > 0.
    anchor: Option<Vec<f32>>,
    actor_opt: Adam,
    value_opt: Adam,
    updates: u64,
    actor_tape: Tape,
    anchor_tape: Tape,
    value_tape: Tape,
    grads: Vec<f32>,
    value_grads: Vec<f32>,
    scratch: Vec<f32>,
}

impl Mappo {
    /// Fresh networks for `n` pursuers with `obs_dim` observations: the actor from `start`
    /// when given (a clone; its widths must be the config's), else drawn from `rng`.
    pub fn new(
        train: &TrainConfig,
        cfg: &MappoConfig,
        n: usize,
        obs_dim: usize,
        start: Option<&Mlp>,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let actor_widths = widths(obs_dim, train.actor_hidden_widths(), ACTION_DIM);
        let value_in = match cfg.value_input {
            ValueInput::Global => n * obs_dim,
            ValueInput::Own => obs_dim,
        };
        let value_widths = widths(value_in, &train.hidden, 1);
        let actor_net = Mlp::new(&actor_widths, OutputActivation::Tanh, rng, &Device::Cpu)?;
        let value_net = Mlp::new(&value_widths, OutputActivation::Linear, rng, &Device::Cpu)?;
        let actor_shape = MlpShape::new(&actor_widths);
        let mut actor = match start {
            Some(clone) => {
                assert_eq!(clone.widths(), actor_widths, "the clone has the actor's widths");
                clone.flatten()?
            }
            None => {
                let mut flat = actor_net.flatten()?;
                let last = actor_shape.parameter_count()
                    - actor_widths[actor_widths.len() - 2] * ACTION_DIM
                    - ACTION_DIM;
                for w in &mut flat[last..] {
                    *w *= FRESH_OUTPUT_SCALE;
                }
                flat
            }
        };
        actor.extend(std::iter::repeat_n(cfg.log_std_init as f32, ACTION_DIM));
        let mut actor_sizes = tensor_sizes(&actor_widths);
        actor_sizes.push(ACTION_DIM);
        let value = value_net.flatten()?;
        let anchor = (cfg.anchor > 0.0).then(|| actor[..actor_shape.parameter_count()].to_vec());
        Ok(Mappo {
            cfg: cfg.clone(),
            gamma: train.gamma,
            reward_scale: train.reward_scale,
            max_grad_norm: (train.max_grad_norm > 0.0).then_some(train.max_grad_norm),
            n,
            obs_dim,
            actor_opt: Adam::with_sizes(&actor_sizes, cfg.actor_lr),
            value_opt: Adam::with_sizes(&tensor_sizes(&value_widths), cfg.value_lr),
            actor_shape,
            actor,
            value_shape: MlpShape::new(&value_widths),
            value,
            anchor,
            updates: 0,
            actor_tape: Tape::default(),
            anchor_tape: Tape::default(),
            value_tape: Tape::default(),
            grads: Vec::new(),
            value_grads: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// Pursuers.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Observation length.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// PPO updates taken (rollouts learned from).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Sets the update count (a resumed run).
    pub fn set_updates(&mut self, updates: u64) {
        self.updates = updates;
    }

    /// The actor's layer widths.
    pub fn actor_widths(&self) -> Vec<usize> {
        self.actor_shape.widths().to_vec()
    }

    /// The value function's layer widths.
    pub fn value_widths(&self) -> Vec<usize> {
        self.value_shape.widths().to_vec()
    }

    /// The deterministic actor (the mean), as the network the evaluation flies.
    pub fn actor_network(&self) -> Result<Mlp> {
        net_from(&self.actor_widths(), OutputActivation::Tanh, self.actor_mlp())
    }

    /// The value function as a network (for the checkpoint).
    pub fn value_network(&self) -> Result<Mlp> {
        net_from(&self.value_widths(), OutputActivation::Linear, &self.value)
    }

    /// Mean and variance over the actor's weights and biases (the paper's Fig. 15, as
    /// `Mlp::weight_stats` gives them for the other learners).
    pub fn actor_weight_stats(&self) -> (f64, f64) {
        mean_and_variance(self.actor_mlp())
    }

    /// The log standard deviation of each action component.
    pub fn log_std(&self) -> &[f32] {
        &self.actor[self.actor_shape.parameter_count()..]
    }

    /// The optimisers (actor with its log standard deviations, value).
    pub fn optimisers(&self) -> (&Adam, &Adam) {
        (&self.actor_opt, &self.value_opt)
    }

    /// Restores networks and optimisers saved from a learner of the same config.
    pub fn restore(&mut self, actor: &Mlp, log_std: &[f32], value: &Mlp, opts: (Adam, Adam)) -> Result<()> {
        let p = self.actor_shape.parameter_count();
        self.actor[..p].copy_from_slice(&actor.flatten()?);
        self.actor[p..].copy_from_slice(log_std);
        self.value.copy_from_slice(&value.flatten()?);
        (self.actor_opt, self.value_opt) = opts;
        Ok(())
    }

    /// Fresh optimisers of this learner's sizes (to be filled from a checkpoint).
    pub fn fresh_optimisers(&self) -> (Adam, Adam) {
        let mut actor_sizes = tensor_sizes(&self.actor_widths());
        actor_sizes.push(ACTION_DIM);
        (
            Adam::with_sizes(&actor_sizes, self.cfg.actor_lr),
            Adam::with_sizes(&tensor_sizes(&self.value_widths()), self.cfg.value_lr),
        )
    }

    /// Whether the actor's objective holds the anchor (`anchor` > 0).
    pub fn has_anchor(&self) -> bool {
        self.anchor.is_some()
    }

    /// The frozen starting actor the anchor pulls toward (None when `anchor` is 0).
    pub fn anchor_network(&self) -> Result<Option<Mlp>> {
        self.anchor
            .as_ref()
            .map(|a| net_from(&self.actor_widths(), OutputActivation::Tanh, a))
            .transpose()
    }

    /// Replaces the anchor's parameters (a resumed run: the checkpoint keeps them); ignored
    /// when `anchor` is 0.
    pub fn set_anchor(&mut self, anchor: &Mlp) -> Result<()> {
        if let Some(a) = self.anchor.as_mut() {
            a.copy_from_slice(&anchor.flatten()?);
        }
        Ok(())
    }

    /// The anchor's weight in the next update: `anchor`, falling linearly to 0 over
    /// `anchor_updates` updates of the actor (those after the value warm-up).
    pub fn anchor_weight(&self) -> f64 {
        if self.anchor.is_none() {
            return 0.0;
        }
        let moved = self.updates.saturating_sub(self.cfg.value_warmup);
        match self.cfg.anchor_updates {
            0 => self.cfg.anchor,
            span => self.cfg.anchor * (1.0 - moved as f64 / span as f64).max(0.0),
        }
    }

    fn actor_mlp(&self) -> &[f32] {
        &self.actor[..self.actor_shape.parameter_count()]
    }

    /// Draws every pursuer's action for the observations `obs` (B x n x obs_dim) into
    /// `actions` (clipped, for the environment) and records the step's samples in `rollout`.
    pub fn act(&mut self, obs: &[f32], rollout: &mut Rollout, actions: &mut Vec<f32>, rng: &mut ChaCha8Rng) {
        let rows = obs.len() / self.obs_dim;
        self.actor_tape.input_mut(rows, self.obs_dim).copy_from_slice(obs);
        let (p, actor) = (self.actor_shape.parameter_count(), &self.actor);
        self.actor_shape.forward(&actor[..p], &mut self.actor_tape);
        let log_std = &actor[p..];
        rollout.obs.extend_from_slice(obs);
        actions.clear();
        for z in self.actor_tape.output().chunks_exact(ACTION_DIM) {
            let mut log_prob = 0.0f64;
            for d in 0..ACTION_DIM {
                let mean = (z[d] as f64).tanh();
                let std = (log_std[d] as f64).exp();
                let eps = standard_normal(rng);
                let a = mean + std * eps;
                log_prob += -0.5 * eps * eps - log_std[d] as f64 - HALF_LN_TAU;
                rollout.actions.push(a as f32);
                actions.push(a.clamp(-1.0, 1.0) as f32);
            }
            rollout.log_probs.push(log_prob as f32);
        }
        let values = self.values_of(obs);
        rollout.values.extend_from_slice(&values);
    }

    /// Records the rewards (B x n) and ends (B) of the step `act` began; `final_obs` holds
    /// the final observations of the episodes that ended (B x n x obs_dim; read where
    /// `truncated`).
    pub fn observe(
        &mut self,
        rollout: &mut Rollout,
        rewards: &[f32],
        terminated: &[bool],
        truncated: &[bool],
        final_obs: &[f32],
    ) {
        let n = self.n;
        rollout
            .rewards
            .extend(rewards.iter().map(|&r| (r as f64 * self.reward_scale) as f32));
        let start = rollout.bootstrap.len();
        rollout.bootstrap.resize(start + rewards.len(), 0.0);
        let per_env = n * self.obs_dim;
        for (b, (&term, &trunc)) in terminated.iter().zip(truncated).enumerate() {
            rollout.done.push(term || trunc);
            if trunc && !term {
                let v = self.values_of(&final_obs[b * per_env..(b + 1) * per_env]);
                rollout.bootstrap[start + b * n..start + (b + 1) * n].copy_from_slice(&v);
            }
        }
        rollout.steps += 1;
    }

    /// The value of every pursuer in the environments whose observations are `obs`.
    fn values_of(&mut self, obs: &[f32]) -> Vec<f32> {
        let rows = obs.len() / self.obs_dim;
        let width = self.value_shape.input();
        let input = self.value_tape.input_mut(rows, width);
        value_inputs(obs, self.n, self.obs_dim, self.cfg.value_input, input);
        self.value_shape.forward(&self.value, &mut self.value_tape);
        self.value_tape.output().to_vec()
    }

    /// GAE(gamma, lambda) advantages and returns of the rollout, bootstrapped from the values
    /// of `last_obs` (the observations after its last step).
    pub fn finish(&mut self, rollout: &mut Rollout, last_obs: &[f32]) {
        let last = self.values_of(last_obs);
        let cols = last.len();
        let envs = cols / self.n;
        let steps = rollout.steps;
        let (gamma, lambda) = (self.gamma as f32, self.cfg.gae_lambda as f32);
        rollout.advantages.resize(steps * cols, 0.0);
        rollout.returns.resize(steps * cols, 0.0);
        for (c, &last_value) in last.iter().enumerate() {
            let b = c / self.n;
            let mut gae = 0.0f32;
            for t in (0..steps).rev() {
                let r = t * cols + c;
                let done = rollout.done[t * envs + b];
                let next_value = if done {
                    rollout.bootstrap[r]
                } else if t + 1 == steps {
                    last_value
                } else {
                    rollout.values[r + cols]
                };
                let delta = rollout.rewards[r] + gamma * next_value - rollout.values[r];
                gae = delta + if done { 0.0 } else { gamma * lambda * gae };
                rollout.advantages[r] = gae;
                rollout.returns[r] = gae + rollout.values[r];
            }
        }
    }

    /// PPO's update on a finished rollout: `epochs` passes of `minibatches` shuffled
    /// minibatches; the actor stays put during the first `value_warmup` updates.
    pub fn update(&mut self, rollout: &Rollout, rng: &mut ChaCha8Rng) -> PpoStats {
        let rows = rollout.log_probs.len();
        // Advantages normalised over the whole rollout (one scale for every minibatch).
        let mean = rollout.advantages.iter().map(|&a| a as f64).sum::<f64>() / rows as f64;
        let var = rollout
            .advantages
            .iter()
            .map(|&a| (a as f64 - mean).powi(2))
            .sum::<f64>()
            / rows as f64;
        let scale = 1.0 / (var.sqrt() + 1e-8);
        let advantages: Vec<f32> = rollout
            .advantages
            .iter()
            .map(|&a| ((a as f64 - mean) * scale) as f32)
            .collect();
        let move_actor = self.updates >= self.cfg.value_warmup;
        let mut order: Vec<usize> = (0..rows).collect();
        let mut stats = PpoStats {
            actor_moved: move_actor,
            value_mean: rollout.values.iter().map(|&v| v as f64).sum::<f64>() / rows as f64,
            ..PpoStats::default()
        };
        let mut batches = 0usize;
        for _ in 0..self.cfg.epochs {
            for k in (1..rows).rev() {
                order.swap(k, rng.random_range(0..=k));
            }
            let per = rows.div_ceil(self.cfg.minibatches);
            for chunk in order.chunks(per) {
                if move_actor {
                    let (loss, anchor, kl, clipped, entropy) = self.actor_step(rollout, &advantages, chunk);
                    stats.policy_loss += loss;
                    stats.anchor_loss += anchor;
                    stats.approx_kl += kl;
                    stats.clip_fraction += clipped;
                    stats.entropy += entropy;
                }
                stats.value_loss += self.value_step(rollout, chunk);
                batches += 1;
            }
        }
        let b = batches.max(1) as f64;
        stats.policy_loss /= b;
        stats.anchor_loss /= b;
        stats.value_loss /= b;
        stats.approx_kl /= b;
        stats.clip_fraction /= b;
        stats.entropy = if move_actor {
            stats.entropy / b
        } else {
            self.entropy()
        };
        self.updates += 1;
        stats
    }

    /// The Gaussian policy's entropy per agent, in nats.
    pub fn entropy(&self) -> f64 {
        self.log_std().iter().map(|&s| s as f64 + 0.5 + HALF_LN_TAU).sum()
    }
}

/// `[input, hidden.., output]`.
fn widths(input: usize, hidden: &[usize], output: usize) -> Vec<usize> {
    let mut w = vec![input];
    w.extend_from_slice(hidden);
    w.push(output);
    w
}

/// The parameter tensors' sizes of an MLP, in `Mlp::flatten`'s order (weight, bias per layer).
fn tensor_sizes(widths: &[usize]) -> Vec<usize> {
    widths.windows(2).flat_map(|w| [w[0] * w[1], w[1]]).collect()
}

/// A candle network holding the flat parameters `flat`.
fn net_from(widths: &[usize], output: OutputActivation, flat: &[f32]) -> Result<Mlp> {
    use rand::SeedableRng;
    let net = Mlp::new(widths, output, &mut ChaCha8Rng::seed_from_u64(0), &Device::Cpu)?;
    net.unflatten(flat)?;
    Ok(net)
}

/// The value function's inputs for every pursuer of the environments in `obs` (rows of
/// n x obs_dim), written row by row into `out`.
fn value_inputs(obs: &[f32], n: usize, obs_dim: usize, input: ValueInput, out: &mut [f32]) {
    let width = out.len() / (obs.len() / obs_dim);
    for (r, dst) in out.chunks_exact_mut(width).enumerate() {
        let (env, i) = (r / n, r % n);
        value_input_of(
            &obs[env * n * obs_dim..(env + 1) * n * obs_dim],
            i,
            n,
            obs_dim,
            input,
            dst,
        );
    }
}

/// Pursuer i's value input from its environment's observations: its own, then (global) the
/// others' in cyclic order i + 1, i + 2, ...
fn value_input_of(env_obs: &[f32], i: usize, n: usize, obs_dim: usize, input: ValueInput, dst: &mut [f32]) {
    let agents = match input {
        ValueInput::Global => n,
        ValueInput::Own => 1,
    };
    for k in 0..agents {
        let j = (i + k) % n;
        dst[k * obs_dim..(k + 1) * obs_dim].copy_from_slice(&env_obs[j * obs_dim..(j + 1) * obs_dim]);
    }
}

// The gradient steps of the PPO update, a part of this module for its private state.
#[path = "mappo_gradients.rs"]
mod gradients;

#[cfg(test)]
#[path = "mappo_tests.rs"]
mod tests;
