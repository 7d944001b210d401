//! The `[mappo]` section of a preset: MAPPO's rollout and PPO update (docs/training.md),
//! validated with errors that name the key and the value.

use crate::error::{Result, RunError};
use crate::limits::{in_range, MAX_ENVS};
use serde::{Deserialize, Serialize};

/// The `[mappo]` section: MAPPO's rollout and PPO update (`--algo mappo`; docs/training.md has
/// the measurements behind each default). The actor's and value function's widths, the
/// discount, the gradient clip and the reward scale are `[train]`'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MappoConfig {
    /// Environments stepped together while collecting a rollout.
    pub envs: usize,
    /// Steps of every environment per rollout (one PPO iteration).
    pub rollout_steps: usize,
    /// Passes over each rollout.
    pub epochs: usize,
    /// Minibatches per pass.
    pub minibatches: usize,
    /// Actor learning rate (Adam), log standard deviation included.
    pub actor_lr: f64,
    /// Value function learning rate (Adam).
    pub value_lr: f64,
    /// PPO's clip range epsilon on the probability ratio.
    pub clip: f64,
    /// GAE's lambda.
    pub gae_lambda: f64,
    /// Weight of the policy's entropy bonus.
    pub entropy: f64,
    /// The action noise's log standard deviation at the start (normalised action units).
    pub log_std_init: f64,
    /// What the value function sees: `global` (every pursuer's observation, its own first:
    /// MAPPO's centralised value) or `own`.
    pub value_input: ValueInput,
    /// Rollouts at the start in which only the value function learns (the actor stays put:
    /// for an actor that starts from a clone).
    pub value_warmup: u64,
    /// Weight of the anchor, a cloning term that keeps the actor near the actor it started
    /// from (the clone of `train.actor_init`): the actor's objective gains `anchor` x the
    /// mean over rows of half the squared distance between its mean action and the starting
    /// actor's. 0 (the default) turns it off.
    pub anchor: f64,
    /// Actor updates over which the anchor's weight falls linearly to 0 (annealed rather
    /// than dropped); 0 keeps it constant.
    pub anchor_updates: u64,
}

/// What MAPPO's value function sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ValueInput {
    /// Every pursuer's observation, its own first, the others in cyclic order.
    #[serde(rename = "global")]
    Global,
    /// Its own observation only.
    #[serde(rename = "own")]
    Own,
}

impl Default for MappoConfig {
    fn default() -> Self {
        MappoConfig {
            envs: 64,
            rollout_steps: 64,
            epochs: 4,
            minibatches: 4,
            actor_lr: 3e-4,
            value_lr: 1e-3,
            clip: 0.2,
            gae_lambda: 0.95,
            entropy: 0.0,
            log_std_init: -0.5,
            value_input: ValueInput::Global,
            value_warmup: 0,
            anchor: 0.0,
            anchor_updates: 0,
        }
    }
}

impl MappoConfig {
    /// Parses a `[mappo]` table and validates it.
    pub fn from_table(table: toml::Table) -> Result<Self> {
        let cfg: MappoConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| RunError::Parse(format!("[mappo]: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value; the first problem is returned with its key and value.
    pub fn validate(&self) -> Result<()> {
        let count = |key: &str, v: usize, hi: usize| {
            if (1..=hi).contains(&v) {
                Ok(())
            } else {
                Err(RunError::config(key, v, &format!("must be in [1, {hi}]")))
            }
        };
        count("mappo.envs", self.envs, MAX_ENVS as usize)?;
        count("mappo.rollout_steps", self.rollout_steps, 10_000)?;
        count("mappo.epochs", self.epochs, 100)?;
        count("mappo.minibatches", self.minibatches, 1024)?;
        if self.minibatches > self.envs * self.rollout_steps {
            return Err(RunError::config(
                "mappo.minibatches",
                self.minibatches,
                &format!(
                    "must not exceed mappo.envs x mappo.rollout_steps = {} (a minibatch would be empty)",
                    self.envs * self.rollout_steps
                ),
            ));
        }
        in_range("mappo.actor_lr", self.actor_lr, 0.0, 1.0, true)?;
        in_range("mappo.value_lr", self.value_lr, 0.0, 1.0, true)?;
        in_range("mappo.clip", self.clip, 0.0, 1.0, true)?;
        in_range("mappo.gae_lambda", self.gae_lambda, 0.0, 1.0, false)?;
        in_range("mappo.entropy", self.entropy, 0.0, 1.0, false)?;
        in_range("mappo.log_std_init", self.log_std_init, -10.0, 2.0, false)?;
        if self.value_warmup > 1_000_000 {
            return Err(RunError::config(
                "mappo.value_warmup",
                self.value_warmup,
                "must be at most 1000000",
            ));
        }
        in_range("mappo.anchor", self.anchor, 0.0, 1000.0, false)?;
        if self.anchor_updates > 1_000_000 {
            return Err(RunError::config(
                "mappo.anchor_updates",
                self.anchor_updates,
                "must be at most 1000000",
            ));
        }
        Ok(())
    }
}
