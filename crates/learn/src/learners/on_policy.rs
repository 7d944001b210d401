//! MAPPO (`--algo mappo`; docs/model.md §7b, eqs. M5-M8; the arithmetic is
//! `algorithms/mappo.rs`) as the run trains it: rollouts of `mappo.rollout_steps` steps from a
//! `VecEnv` of `mappo.envs` environments, a PPO update after each (the unit of work: a due
//! checkpoint and evaluation follow it), and its own `updates.jsonl` (one row per PPO update:
//! losses, approximate KL, clipped fraction, entropy). Episode rows carry the last update's
//! losses. Its periodic evaluation flies the deterministic mean actor.
//!
//! Checkpoint layout: the mean network under `learner.net0.actor` (where every other learner
//! keeps its actor, so `pursuit eval`, `report` and `crossplay` read it unchanged), the log
//! standard deviations under `mappo.log_std`, the value function under `mappo.value`, the
//! frozen starting actor under `mappo.anchor` when `mappo.anchor` > 0, and both optimisers. A resumed run flies the episodes after its checkpoint anew, on the
//! environment seeds a fresh run would have used there, as the other learners do.

use super::two_sided::refuse_two_sided;
use crate::algorithms::mappo::{Mappo, PpoStats, Rollout};
use crate::error::{LearnError, Result};
use crate::nets::network::{Mlp, OutputActivation};
use crate::parts::behaviour_clone::initial_actor;
use crate::run::checkpoint::{self, CheckpointMeta, TensorMap};
use crate::run::core::RunCore;
use crate::run::core::{EpisodeEnd, LearnerMeta};
use crate::run::evaluation::periodic_eval;
use crate::run::learner::{Evaluation, Learner, Pause};
use candle_core::{Device, Tensor};
use pursuit_runs::logging::{EpisodeRow, UpdateLog, UpdateRow};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::VecEnv;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::Path;

/// A MAPPO learner with its environments and rollout.
pub struct MappoLearner {
    learner: Mappo,
    rollout: Rollout,
    vec_env: VecEnv,
    update_log: UpdateLog,
    /// Every pursuer's return and the captures so far in each environment's episode.
    returns: Vec<f64>,
    captures: Vec<u32>,
    actions: Vec<f32>,
    last: Option<PpoStats>,
}

impl MappoLearner {
    fn assemble(core: &RunCore, learner: Mappo, update_log: UpdateLog) -> Result<Self> {
        let envs = core.run.mappo.envs;
        let n = core.run.scenario.n_pursuers();
        Ok(MappoLearner {
            learner,
            rollout: Rollout::default(),
            vec_env: VecEnv::new(&core.run.scenario, envs, core.vec_env_seed())?,
            update_log,
            returns: vec![0.0; envs * n],
            captures: vec![0; envs],
            actions: Vec::with_capacity(envs * n * crate::algorithms::m3ddpg::ACTION_DIM),
            last: None,
        })
    }

    /// The learner.
    pub fn learner(&self) -> &Mappo {
        &self.learner
    }

    /// One rollout: `rollout_steps` steps of every environment, logging the episodes that
    /// finish while the run wants them.
    fn collect(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<()> {
        self.rollout.clear();
        let n = self.learner.n();
        let envs = self.vec_env.batch();
        for _ in 0..core.run.mappo.rollout_steps {
            self.learner.act(
                self.vec_env.observations(),
                &mut self.rollout,
                &mut self.actions,
                &mut core.rng,
            );
            self.vec_env.step(&self.actions)?;
            core.env_steps += envs as u64;
            let v = &self.vec_env;
            self.learner.observe(
                &mut self.rollout,
                v.rewards(),
                v.terminated(),
                v.truncated(),
                v.final_observations(),
            );
            for b in 0..envs {
                for i in 0..n {
                    self.returns[b * n + i] += self.vec_env.rewards()[b * n + i] as f64;
                }
                self.captures[b] += self.vec_env.captures()[b];
                if !(self.vec_env.terminated()[b] || self.vec_env.truncated()[b]) {
                    continue;
                }
                if core.wants_episodes() {
                    let last = self.last;
                    let row = core.log_episode(EpisodeEnd {
                        returns: &self.returns[b * n..(b + 1) * n],
                        captures: self.captures[b],
                        exits: 0,
                        outcome: self.vec_env.outcomes()[b],
                        source: "learner",
                        weight_stats: self.learner.actor_weight_stats(),
                        losses: [
                            last.map(|s| s.value_loss),
                            last.filter(|s| s.actor_moved).map(|s| s.policy_loss),
                            last.map(|s| s.value_mean),
                        ],
                    })?;
                    on_episode(&row);
                }
                self.returns[b * n..(b + 1) * n].fill(0.0);
                self.captures[b] = 0;
            }
        }
        Ok(())
    }
}

impl Learner for MappoLearner {
    fn check(run: &RunConfig) -> Result<()> {
        refuse_two_sided(run, "mappo")
    }

    fn fresh(core: &RunCore, init: &mut ChaCha8Rng) -> Result<Self> {
        let update_log = UpdateLog::create(&core.dir)?;
        let clone = initial_actor(&core.run, core.seed)?;
        let scenario = &core.run.scenario;
        let learner = Mappo::new(
            &core.run.train,
            &core.run.mappo,
            scenario.n_pursuers(),
            scenario.observation_dim(),
            clone.as_ref(),
            init,
        )?;
        Self::assemble(core, learner, update_log)
    }

    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self> {
        let learner = learner_from(tensors, meta, &core.run, path)?;
        Self::assemble(core, learner, UpdateLog::resume(&core.dir, meta.updates)?)
    }

    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        self.collect(core, on_episode)?;
        self.learner
            .finish(&mut self.rollout, self.vec_env.observations());
        let stats = self.learner.update(&self.rollout, &mut core.rng);
        self.update_log.append(&UpdateRow {
            update: self.learner.updates() - 1,
            episode: core.episodes_done,
            env_steps: core.env_steps,
            policy_loss: stats.actor_moved.then_some(stats.policy_loss),
            anchor_loss: (stats.actor_moved && self.learner.has_anchor()).then_some(stats.anchor_loss),
            value_loss: stats.value_loss,
            value_mean: stats.value_mean,
            approx_kl: stats.approx_kl,
            clip_fraction: stats.clip_fraction,
            entropy: stats.entropy,
            wall_s: core.wall_s(),
        })?;
        self.last = Some(stats);
        Ok(Pause::UNIT_DONE)
    }

    fn evaluate(&self, core: &RunCore) -> Result<Evaluation> {
        Ok(Evaluation::of(&periodic_eval(
            &core.run,
            vec![self.learner.actor_network()?],
        )?))
    }

    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta> {
        let learner = &self.learner;
        checkpoint::put_network(tensors, ACTOR, &learner.actor_network()?)?;
        checkpoint::put_network(tensors, VALUE, &learner.value_network()?)?;
        if let Some(anchor) = learner.anchor_network()? {
            checkpoint::put_network(tensors, ANCHOR, &anchor)?;
        }
        let log_std = learner.log_std();
        tensors.insert(
            LOG_STD.into(),
            Tensor::from_slice(log_std, log_std.len(), &Device::Cpu)?,
        );
        let (actor_opt, value_opt) = learner.optimisers();
        checkpoint::put_adam(tensors, ACTOR_OPT, actor_opt)?;
        checkpoint::put_adam(tensors, VALUE_OPT, value_opt)?;
        Ok(LearnerMeta {
            agents: learner.n(),
            nets: 1,
            updates: learner.updates(),
            actor_widths: learner.actor_widths(),
            critic_widths: learner.value_widths(),
            adam_steps: vec![(actor_opt.t, value_opt.t)],
            extra: serde_json::Value::Null,
        })
    }

    fn sync_logs(&self) -> Result<()> {
        Ok(self.update_log.sync()?)
    }

    fn to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        match device.is_cpu() {
            true => Ok(()),
            false => Err(LearnError::config(
                "--device",
                format!("{device:?}"),
                "mappo runs on the CPU (its networks are the hand-written CPU MLP)",
            )),
        }
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// Where the checkpoint keeps each part.
const ACTOR: &str = "learner.net0.actor";
const VALUE: &str = "mappo.value";
const ANCHOR: &str = "mappo.anchor";
const LOG_STD: &str = "mappo.log_std";
const ACTOR_OPT: &str = "mappo.actor_opt";
const VALUE_OPT: &str = "mappo.value_opt";

/// A learner of the run's config with the checkpoint's networks and optimisers.
fn learner_from(tensors: &TensorMap, meta: &CheckpointMeta, run: &RunConfig, path: &Path) -> Result<Mappo> {
    let scenario = &run.scenario;
    let mut learner = Mappo::new(
        &run.train,
        &run.mappo,
        scenario.n_pursuers(),
        scenario.observation_dim(),
        None,
        &mut ChaCha8Rng::seed_from_u64(0),
    )?;
    let actor = Mlp::new(
        &learner.actor_widths(),
        OutputActivation::Tanh,
        &mut ChaCha8Rng::seed_from_u64(0),
        &Device::Cpu,
    )?;
    checkpoint::take_network(tensors, ACTOR, &actor, path)?;
    let value = learner.value_network()?;
    checkpoint::take_network(tensors, VALUE, &value, path)?;
    let log_std = tensors
        .get(LOG_STD)
        .ok_or_else(|| LearnError::checkpoint(path, format!("tensor `{LOG_STD}` is missing")))?
        .flatten_all()?
        .to_vec1::<f32>()?;
    if log_std.len() != learner.log_std().len() || log_std.iter().any(|s| !s.is_finite()) {
        return Err(LearnError::checkpoint(
            path,
            format!("tensor `{LOG_STD}` holds {log_std:?}, expected 2 finite numbers"),
        ));
    }
    let (mut actor_opt, mut value_opt) = learner.fresh_optimisers();
    let &[(actor_steps, value_steps)] = meta.adam_steps.as_slice() else {
        return Err(LearnError::checkpoint(
            path,
            format!(
                "{} optimiser step counts, a MAPPO checkpoint has 1",
                meta.adam_steps.len()
            ),
        ));
    };
    checkpoint::take_adam(tensors, ACTOR_OPT, &mut actor_opt, actor_steps, path)?;
    checkpoint::take_adam(tensors, VALUE_OPT, &mut value_opt, value_steps, path)?;
    learner.restore(&actor, &log_std, &value, (actor_opt, value_opt))?;
    if let Some(anchor) = learner.anchor_network()? {
        checkpoint::take_network(tensors, ANCHOR, &anchor, path)?;
        learner.set_anchor(&anchor)?;
    }
    learner.set_updates(meta.updates);
    Ok(learner)
}
