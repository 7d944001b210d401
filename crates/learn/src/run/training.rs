//! One training run of any learner, as `pursuit train`, `reproduce` and `exploit` drive it.
//! [`RunCore`] is the run folder's state that every learner shares: the seed and the random
//! stream, the episode and env-step counters, the wall time over resumes, `episodes.jsonl` /
//! `.csv` and `evals.jsonl`, the periodic evaluation with `checkpoint/best`, and the
//! checkpoint schedule. [`Training`] pairs it with a [`Learner`] (chosen in
//! `learners/mod.rs`, the one place learners are named) and runs the loop: advance the
//! learner, take what is due, stop at a unit's end on the target or the stop flag, and
//! write a checkpoint at the end either way.
//!
//! Seeding: one stream for the networks (`derive_seed(seed, 0)`, used once when a learner is
//! built), one for everything drawn while training (`derive_seed(seed, 1)`: noise, sampling,
//! PSO draws and member episode seeds; checkpointed), and the VecEnv's episode seeds
//! (`derive_seed(seed, 2 + episodes)`, so a resumed run flies the episodes a fresh one would
//! have flown there).

use super::checkpoint::{self, CheckpointMeta, RngState, TensorMap};
use super::evaluation::{better_eval, crossed};
use super::folder;
use super::learner::{EpisodeEnd, Learner, Pause};
use crate::error::{LearnError, Result};
use crate::learners::{self, LearnerKind};
use pursuit_runs::config::Algorithm;
use pursuit_runs::logging::{EpisodeLog, EpisodeRow, EvalLog, EvalRow};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::derive_seed;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How a `run` call ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainSummary {
    /// Episodes finished in total.
    pub episodes: u64,
    /// Env steps collected in total.
    pub env_steps: u64,
    /// Wall seconds in total (over resumes).
    pub wall_s: f64,
    /// Env steps per second of this call.
    pub env_steps_per_s: f64,
    /// Stopped by the stop flag before the target.
    pub interrupted: bool,
}

/// The state of a run folder that every learner shares.
pub struct RunCore {
    /// The resolved config.
    pub(crate) run: RunConfig,
    pub(crate) algorithm: Algorithm,
    pub(crate) seed: u64,
    pub(crate) dir: PathBuf,
    /// Everything drawn while training.
    pub(crate) rng: ChaCha8Rng,
    pub(crate) episodes_done: u64,
    pub(crate) env_steps: u64,
    /// Wall seconds of the calls before this one (a learner's setup included).
    pub(crate) wall_before: f64,
    checkpointed_at: u64,
    evaluated_at: u64,
    best_eval: Option<[f64; 2]>,
    log: EpisodeLog,
    eval_log: EvalLog,
    /// When this `run` call began.
    call_start: Instant,
    /// The episode count this call trains to.
    target: u64,
}

impl RunCore {
    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        &self.run
    }

    /// Whether another finished episode is logged (the target is not reached).
    pub(crate) fn wants_episodes(&self) -> bool {
        self.episodes_done < self.target
    }

    /// Episodes still wanted by this call.
    pub(crate) fn episodes_left(&self) -> u64 {
        self.target.saturating_sub(self.episodes_done)
    }

    /// Wall seconds of training so far, over resumes.
    pub(crate) fn wall_s(&self) -> f64 {
        self.wall_before + self.call_start.elapsed().as_secs_f64()
    }

    /// The VecEnv episode seed base of a learner built now (see the module doc).
    pub(crate) fn vec_env_seed(&self) -> u64 {
        derive_seed(self.seed, 2 + self.episodes_done)
    }

    /// Logs one finished episode and counts it.
    pub(crate) fn log_episode(&mut self, end: EpisodeEnd<'_>) -> Result<EpisodeRow> {
        let n = self.run.scenario.n_pursuers().min(end.returns.len());
        let (pursuers, evaders) = end.returns.split_at(n);
        let global: f64 = pursuers.iter().sum();
        let two_sided = self.run.scenario.learned_evaders();
        let [critic_loss, actor_loss, q_mean] = end.losses;
        let row = EpisodeRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            mean_reward: global / n as f64,
            global_reward: global,
            captures: end.captures,
            outcome: end.outcome,
            weight_mean: end.weight_stats.0,
            weight_var: end.weight_stats.1,
            critic_loss,
            actor_loss,
            q_mean,
            wall_s: self.wall_s(),
            source: end.source.to_string(),
            evader_mean_reward: (two_sided && !evaders.is_empty())
                .then(|| evaders.iter().sum::<f64>() / evaders.len() as f64),
            exits: two_sided.then_some(end.exits),
        };
        self.log.append(&row)?;
        self.episodes_done += 1;
        Ok(row)
    }

    /// What a learner's pause allows: a due checkpoint (never at the target, where the run's
    /// last checkpoint follows), then a due periodic evaluation.
    fn take_due(&mut self, pause: Pause, learner: &dyn Learner) -> Result<()> {
        let train = &self.run.train;
        let done = self.episodes_done;
        if pause.checkpoint
            && done < self.target
            && crossed(train.checkpoint_every, done, self.checkpointed_at)
        {
            self.save_checkpoint(learner)?;
        }
        let train = &self.run.train;
        if pause.evaluate
            && self.episodes_done <= self.target
            && crossed(train.eval_every, self.episodes_done, self.evaluated_at)
        {
            self.evaluate(learner)?;
        }
        Ok(())
    }

    /// The periodic evaluation; a better score than any before becomes `checkpoint/best`.
    fn evaluate(&mut self, learner: &dyn Learner) -> Result<()> {
        self.evaluated_at = self.episodes_done;
        let eval = learner.evaluate(self)?;
        let score = [eval.capture_rate, eval.mean_return];
        let best = eval.may_be_best && better_eval(self.best_eval, Some(score)) != self.best_eval;
        if best {
            self.best_eval = Some(score);
            let (tensors, meta) = self.checkpoint_contents(learner)?;
            checkpoint::save_best(&self.dir, &tensors, &meta)?;
        }
        self.eval_log.append(&EvalRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            episodes: eval.episodes,
            capture_rate: eval.capture_rate,
            success_rate: eval.success_rate,
            mean_return: eval.mean_return,
            best,
            wall_s: Some(self.wall_s()),
        })?;
        Ok(())
    }

    fn save_checkpoint(&mut self, learner: &dyn Learner) -> Result<()> {
        self.checkpointed_at = self.episodes_done;
        // The rows up to this checkpoint reach the disk before it does.
        self.log.sync()?;
        self.eval_log.sync()?;
        learner.sync_logs()?;
        let (tensors, meta) = self.checkpoint_contents(learner)?;
        checkpoint::save(&self.dir, &tensors, &meta, self.run.train.checkpoint_keep)
    }

    /// Every tensor and the metadata of a checkpoint of the current state.
    fn checkpoint_contents(&self, learner: &dyn Learner) -> Result<(TensorMap, CheckpointMeta)> {
        let mut tensors = TensorMap::new();
        let parts = learner.save(&mut tensors)?;
        let meta = CheckpointMeta {
            format_version: checkpoint::FORMAT_VERSION,
            algorithm: self.algorithm.name().to_string(),
            episode: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_s(),
            seed: self.seed,
            config: self.run.to_toml_string(),
            agents: parts.agents,
            nets: parts.nets,
            updates: parts.updates,
            actor_widths: parts.actor_widths,
            critic_widths: parts.critic_widths,
            adam_steps: parts.adam_steps,
            rng: RngState::of(&self.rng),
            best_eval: self.best_eval,
            extra: parts.extra,
        };
        Ok((tensors, meta))
    }
}

/// A learner being trained in a run folder.
pub struct Training {
    core: RunCore,
    learner: Box<dyn Learner>,
}

impl Training {
    /// Starts a fresh run of `algorithm` in `dir` (created; an existing run there is refused).
    pub fn new(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        let kind = learners::kind(algorithm, &run, false);
        Self::create(run, algorithm, seed, dir, kind.check, kind.fresh)
    }

    /// A fresh run whose learner `build` makes, once `check` has accepted the config and the
    /// folder exists. The learner's setup (a clone of a teacher included) counts as training
    /// time: the run's `wall_s` starts with it.
    pub(crate) fn create(
        run: RunConfig,
        algorithm: Algorithm,
        seed: u64,
        dir: &Path,
        check: fn(&RunConfig) -> Result<()>,
        build: impl FnOnce(&RunCore, &mut ChaCha8Rng) -> Result<Box<dyn Learner>>,
    ) -> Result<Self> {
        check(&run)?;
        let (log, eval_log) = folder::create(&run, algorithm, seed, dir)?;
        let core = RunCore {
            rng: ChaCha8Rng::seed_from_u64(derive_seed(seed, 1)),
            checkpointed_at: 0,
            evaluated_at: 0,
            best_eval: None,
            episodes_done: 0,
            env_steps: 0,
            wall_before: 0.0,
            log,
            eval_log,
            call_start: Instant::now(),
            target: 0,
            run,
            algorithm,
            seed,
            dir: dir.to_path_buf(),
        };
        let setup = Instant::now();
        let learner = build(&core, &mut ChaCha8Rng::seed_from_u64(derive_seed(seed, 0)))?;
        let mut core = core;
        core.wall_before = setup.elapsed().as_secs_f64();
        Ok(Training { core, learner })
    }

    /// Starts the run in `dir`, which has no checkpoint, again from episode 0 with the config,
    /// algorithm and seed it was created with; its logs are discarded. A folder that has a
    /// checkpoint is refused (resume it instead).
    pub fn restart(dir: &Path) -> Result<Self> {
        let (run, algorithm, seed) = folder::prepare_restart(dir)?;
        Self::new(run, algorithm, seed, dir)
    }

    /// Continues the run in `dir` from its last checkpoint: networks, optimisers, random state
    /// and the learner's own state. Data the checkpoint does not keep (a replay buffer) starts
    /// empty, and the episodes after the checkpoint are flown anew.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let algorithm = Algorithm::parse(&meta.algorithm).ok_or_else(|| {
            LearnError::checkpoint(&path, format!("unknown algorithm `{}`", meta.algorithm))
        })?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        let kind: LearnerKind = learners::kind(algorithm, &run, learners::is_exploit(&meta));
        (kind.check)(&run)?;
        let (rng, log, eval_log, best_eval) = folder::resumed_state(dir, &meta, &path)?;
        let core = RunCore {
            run,
            algorithm,
            seed: meta.seed,
            dir: dir.to_path_buf(),
            rng,
            episodes_done: meta.episode,
            env_steps: meta.env_steps,
            wall_before: meta.wall_s,
            checkpointed_at: meta.episode,
            evaluated_at: meta.episode,
            best_eval,
            log,
            eval_log,
            call_start: Instant::now(),
            target: 0,
        };
        let learner = (kind.resume)(&core, &tensors, &meta, &path)?;
        Ok(Training { core, learner })
    }

    /// Moves the learner's networks to `device` (`device::parse_device`); call it before
    /// `run`. Checkpoints are written from any device and always load on the CPU first.
    pub fn learner_to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.learner.to_device(device)
    }

    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        &self.core.run
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.core.episodes_done
    }

    /// The learner as its own type (`learners::OffPolicy`, `PsoM3ddpg`, `MappoLearner`, ...),
    /// or None when it is another.
    pub fn learner<L: 'static>(&self) -> Option<&L> {
        self.learner.as_any().downcast_ref::<L>()
    }

    /// The MADDPG / M3DDPG learner of an off-policy run (MADDPG, M3DDPG, PSO-M3DDPG, the
    /// two-sided learner, an exploit run), or None (MAPPO).
    pub fn m3ddpg(&self) -> Option<&crate::algorithms::m3ddpg::M3ddpg> {
        self.learner.m3ddpg()
    }

    /// Trains until `target` episodes are finished or `stop` is raised (checked at the end
    /// of each unit of work: a vector step, a rollout, a generation), calling `on_episode`
    /// after each logged episode; writes a checkpoint at the end either way.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        let core = &mut self.core;
        core.call_start = Instant::now();
        core.target = target;
        let steps_before = core.env_steps;
        while core.episodes_done < target && !stop.load(Ordering::Relaxed) {
            loop {
                let pause = self.learner.advance(core, on_episode)?;
                core.take_due(pause, &*self.learner)?;
                if pause.boundary {
                    break;
                }
            }
        }
        core.save_checkpoint(&*self.learner)?;
        let elapsed = core.call_start.elapsed().as_secs_f64();
        Ok(TrainSummary {
            episodes: core.episodes_done,
            env_steps: core.env_steps,
            wall_s: core.wall_before + elapsed,
            env_steps_per_s: (core.env_steps - steps_before) as f64 / elapsed.max(1e-9),
            interrupted: core.episodes_done < target,
        })
    }
}
