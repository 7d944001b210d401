//! MAPPO's training run (`--algo mappo`, `mappo.rs`): rollouts from a `VecEnv` of
//! `mappo.envs` environments, a PPO update after each, and the run folder every learner
//! writes: `config.toml`, `run.json`, `episodes.jsonl` / `.csv` (one row per finished
//! episode; the losses are the last update's), `evals.jsonl` (the deterministic actor on the
//! fixed periodic episodes, the best kept as `checkpoint/best`) and `checkpoint/`, and its
//! own `updates.jsonl` (one row per PPO update: losses, approximate KL, clipped fraction,
//! entropy).
//!
//! The checkpoint holds the mean network under `learner.net0.actor` (where every other
//! learner keeps its actor, so `pursuit eval`, `report` and `crossplay` read it unchanged),
//! the log standard deviations, the value function and both optimisers. Checkpoints fall
//! between rollouts; a resumed run flies the episodes after its checkpoint anew, on the
//! environment seeds a fresh run would have used there, as the other learners do.

use crate::checkpoint::{self, CheckpointMeta, RngState, TensorMap};
use crate::config::Algorithm;
use crate::error::{LearnError, Result};
use crate::logging::{EpisodeLog, EpisodeRow, EvalLog, UpdateLog, UpdateRow};
use crate::mappo::{Mappo, PpoStats, Rollout};
use crate::network::{Mlp, OutputActivation};
use crate::run_config::RunConfig;
use crate::trainer::{
    better_eval, cloned_actor, create_run_folder, crossed, eval_row, periodic_eval, prepare_restart,
    resumed_state, TrainSummary,
};
use candle_core::{Device, Tensor};
use pursuit_sim::{derive_seed, VecEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A MAPPO learner being trained in a run folder.
pub struct MappoTrainer {
    run: RunConfig,
    seed: u64,
    dir: PathBuf,
    learner: Mappo,
    rollout: Rollout,
    vec_env: VecEnv,
    rng: ChaCha8Rng,
    episodes_done: u64,
    env_steps: u64,
    wall_before: f64,
    checkpointed_at: u64,
    evaluated_at: u64,
    best_eval: Option<[f64; 2]>,
    log: EpisodeLog,
    eval_log: EvalLog,
    update_log: UpdateLog,
    returns: Vec<f64>,
    captures: Vec<u32>,
    actions: Vec<f32>,
    last: Option<PpoStats>,
}

impl MappoTrainer {
    /// Starts a fresh run in `dir` (created; an existing run there is refused).
    pub fn new(run: RunConfig, seed: u64, dir: &Path) -> Result<Self> {
        check_scenario(&run)?;
        let (log, eval_log) = create_run_folder(&run, Algorithm::Mappo, seed, dir)?;
        let update_log = UpdateLog::create(dir)?;
        // The same streams as the other learners: networks, then the run's draws, then the
        // VecEnv's episode seeds, all derived from the run's seed.
        let mut init_rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 0));
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 1));
        // The clone's time counts as training time (the run's wall_s starts with it).
        let cloning = Instant::now();
        let clone = cloned_actor(&run, seed)?;
        let clone_s = cloning.elapsed().as_secs_f64();
        let scenario = &run.scenario;
        let learner = Mappo::new(
            &run.train,
            &run.mappo,
            scenario.n_pursuers(),
            scenario.observation_dim(),
            clone.as_ref(),
            &mut init_rng,
        )?;
        Self::assemble(
            run,
            seed,
            dir,
            learner,
            rng,
            (0, 0, clone_s, None),
            (log, eval_log, update_log),
        )
    }

    /// Starts the run in `dir` again from episode 0 (a folder a kill left without a
    /// checkpoint).
    pub fn restart(dir: &Path) -> Result<Self> {
        let (run, _, seed) = prepare_restart(dir)?;
        Self::new(run, seed, dir)
    }

    /// Continues the run in `dir` from its last checkpoint.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        checkpoint::expect_algorithm(&meta, Algorithm::Mappo.name(), &path)?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        check_scenario(&run)?;
        let learner = learner_from(&tensors, &meta, &run, &path)?;
        let (rng, log, eval_log, best_eval) = resumed_state(dir, &meta, &path)?;
        let update_log = UpdateLog::resume(dir, meta.updates)?;
        Self::assemble(
            run,
            meta.seed,
            dir,
            learner,
            rng,
            (meta.episode, meta.env_steps, meta.wall_s, best_eval),
            (log, eval_log, update_log),
        )
    }

    fn assemble(
        run: RunConfig,
        seed: u64,
        dir: &Path,
        learner: Mappo,
        rng: ChaCha8Rng,
        (episodes_done, env_steps, wall_before, best_eval): (u64, u64, f64, Option<[f64; 2]>),
        (log, eval_log, update_log): (EpisodeLog, EvalLog, UpdateLog),
    ) -> Result<Self> {
        let envs = run.mappo.envs;
        let n = run.scenario.n_pursuers();
        let vec_env = VecEnv::new(&run.scenario, envs, derive_seed(seed, 2 + episodes_done))?;
        Ok(MappoTrainer {
            seed,
            dir: dir.to_path_buf(),
            learner,
            rollout: Rollout::default(),
            vec_env,
            rng,
            episodes_done,
            env_steps,
            wall_before,
            checkpointed_at: episodes_done,
            evaluated_at: episodes_done,
            best_eval,
            log,
            eval_log,
            update_log,
            returns: vec![0.0; envs * n],
            captures: vec![0; envs],
            actions: Vec::with_capacity(envs * n * 2),
            last: None,
            run,
        })
    }

    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        &self.run
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.episodes_done
    }

    /// The learner.
    pub fn learner(&self) -> &Mappo {
        &self.learner
    }

    /// Trains until `target` episodes are finished or `stop` is raised (checked between
    /// rollouts), calling `on_episode` after each logged episode; writes a checkpoint at the
    /// end either way.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        let start = Instant::now();
        let steps_before = self.env_steps;
        while self.episodes_done < target && !stop.load(Ordering::Relaxed) {
            self.collect(target, start, on_episode)?;
            self.learner
                .finish(&mut self.rollout, self.vec_env.observations());
            let stats = self.learner.update(&self.rollout, &mut self.rng);
            self.update_log.append(&UpdateRow {
                update: self.learner.updates() - 1,
                episode: self.episodes_done,
                env_steps: self.env_steps,
                policy_loss: stats.actor_moved.then_some(stats.policy_loss),
                value_loss: stats.value_loss,
                value_mean: stats.value_mean,
                approx_kl: stats.approx_kl,
                clip_fraction: stats.clip_fraction,
                entropy: stats.entropy,
                wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            })?;
            self.last = Some(stats);
            self.checkpoint_if_due(target, start)?;
            self.evaluate_if_due(target, start)?;
        }
        self.save_checkpoint(start)?;
        Ok(TrainSummary::of_call(
            (self.episodes_done, self.env_steps, self.wall_before),
            steps_before,
            start,
            target,
        ))
    }

    /// One rollout: `rollout_steps` steps of every environment, logging the episodes that
    /// finish (up to `target`).
    fn collect(
        &mut self,
        target: u64,
        start: Instant,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<()> {
        self.rollout.clear();
        let n = self.learner.n();
        let envs = self.vec_env.batch();
        for _ in 0..self.run.mappo.rollout_steps {
            self.learner.act(
                self.vec_env.observations(),
                &mut self.rollout,
                &mut self.actions,
                &mut self.rng,
            );
            self.vec_env.step(&self.actions)?;
            self.env_steps += envs as u64;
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
                if self.episodes_done < target {
                    let row = self.log_episode(b, start)?;
                    on_episode(&row);
                }
                self.returns[b * n..(b + 1) * n].fill(0.0);
                self.captures[b] = 0;
            }
        }
        Ok(())
    }

    /// Logs environment b's finished episode, with the last update's statistics.
    fn log_episode(&mut self, b: usize, start: Instant) -> Result<EpisodeRow> {
        let n = self.learner.n();
        let global: f64 = self.returns[b * n..(b + 1) * n].iter().sum();
        let (weight_mean, weight_var) = self.learner.actor_weight_stats();
        let row = EpisodeRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            mean_reward: global / n as f64,
            global_reward: global,
            captures: self.captures[b],
            outcome: self.vec_env.outcomes()[b],
            weight_mean,
            weight_var,
            critic_loss: self.last.map(|s| s.value_loss),
            actor_loss: self.last.filter(|s| s.actor_moved).map(|s| s.policy_loss),
            q_mean: self.last.map(|s| s.value_mean),
            wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            source: "learner".to_string(),
            evader_mean_reward: None,
            exits: None,
        };
        self.log.append(&row)?;
        self.episodes_done += 1;
        Ok(row)
    }

    /// Every `eval_every` episodes: the mean actor on the fixed evaluation episodes; a
    /// better score than any before becomes `checkpoint/best`.
    fn evaluate_if_due(&mut self, target: u64, start: Instant) -> Result<()> {
        let every = self.run.train.eval_every;
        if self.episodes_done > target || !crossed(every, self.episodes_done, self.evaluated_at) {
            return Ok(());
        }
        self.evaluated_at = self.episodes_done;
        let stats = periodic_eval(&self.run, vec![self.learner.actor_network()?])?;
        let score = [stats.capture_rate, stats.mean_return];
        let best = better_eval(self.best_eval, Some(score)) != self.best_eval;
        if best {
            self.best_eval = Some(score);
            let (tensors, meta) = self.checkpoint_contents(start.elapsed().as_secs_f64())?;
            checkpoint::save_best(&self.dir, &tensors, &meta)?;
        }
        let wall_s = self.wall_before + start.elapsed().as_secs_f64();
        let row = eval_row(&stats, (self.episodes_done, self.env_steps), best, wall_s);
        self.eval_log.append(&row)?;
        Ok(())
    }

    /// Saves when the episode count has crossed a multiple of `checkpoint_every`.
    fn checkpoint_if_due(&mut self, target: u64, start: Instant) -> Result<()> {
        let every = self.run.train.checkpoint_every;
        if self.episodes_done < target && crossed(every, self.episodes_done, self.checkpointed_at) {
            self.save_checkpoint(start)?;
        }
        Ok(())
    }

    fn save_checkpoint(&mut self, start: Instant) -> Result<()> {
        self.checkpointed_at = self.episodes_done;
        self.log.sync()?;
        self.eval_log.sync()?;
        self.update_log.sync()?;
        let (tensors, meta) = self.checkpoint_contents(start.elapsed().as_secs_f64())?;
        checkpoint::save(&self.dir, &tensors, &meta, self.run.train.checkpoint_keep)
    }

    fn checkpoint_contents(&self, wall_this_call: f64) -> Result<(TensorMap, CheckpointMeta)> {
        let mut tensors = TensorMap::new();
        let learner = &self.learner;
        checkpoint::put_network(&mut tensors, ACTOR, &learner.actor_network()?)?;
        checkpoint::put_network(&mut tensors, VALUE, &learner.value_network()?)?;
        let log_std = learner.log_std();
        tensors.insert(
            LOG_STD.into(),
            Tensor::from_slice(log_std, log_std.len(), &Device::Cpu)?,
        );
        let (actor_opt, value_opt) = learner.optimisers();
        checkpoint::put_adam(&mut tensors, ACTOR_OPT, actor_opt)?;
        checkpoint::put_adam(&mut tensors, VALUE_OPT, value_opt)?;
        let meta = CheckpointMeta {
            format_version: checkpoint::FORMAT_VERSION,
            algorithm: Algorithm::Mappo.name().to_string(),
            episode: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_before + wall_this_call,
            seed: self.seed,
            config: self.run.to_toml_string(),
            agents: learner.n(),
            nets: 1,
            updates: learner.updates(),
            actor_widths: learner.actor_widths(),
            critic_widths: learner.value_widths(),
            adam_steps: vec![(actor_opt.t, value_opt.t)],
            rng: RngState::of(&self.rng),
            best_eval: self.best_eval,
            extra: serde_json::Value::Null,
        };
        Ok((tensors, meta))
    }
}

/// Where the checkpoint keeps each part.
const ACTOR: &str = "learner.net0.actor";
const VALUE: &str = "mappo.value";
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
    learner.set_updates(meta.updates);
    Ok(learner)
}

/// MAPPO trains the pursuers against scripted evaders.
fn check_scenario(run: &RunConfig) -> Result<()> {
    if run.scenario.learned_evaders() {
        return Err(LearnError::config(
            "--algo",
            "mappo",
            "the two-sided game (evaders.policy = \"learned\") trains with maddpg or m3ddpg",
        ));
    }
    Ok(())
}
