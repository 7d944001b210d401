//! The state of a run folder that every learner shares ([`RunCore`]): the seed and the random
//! stream, the episode and env-step counters, the wall time over resumes, `episodes.jsonl` /
//! `.csv` and `evals.jsonl`, the best periodic evaluation so far and where the checkpoint and
//! evaluation schedules stand. A learner reads and advances it (`learner.rs`); the run loop
//! (`training.rs`) takes what is due.
//!
//! Seeding: one stream for the networks (`derive_seed(seed, 0)`, used once when a learner is
//! built), one for everything drawn while training (`derive_seed(seed, 1)`: noise, sampling,
//! PSO draws and member episode seeds; checkpointed), and the VecEnv's episode seeds
//! (`derive_seed(seed, 2 + episodes)`, so a resumed run flies the episodes a fresh one would
//! have flown there).

use super::checkpoint::{self, CheckpointMeta, RngState};
use super::folder;
use crate::error::Result;
use pursuit_runs::config::Algorithm;
use pursuit_runs::logging::{EpisodeLog, EpisodeRow, EvalLog};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::derive_seed;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Critic (or value) loss, actor loss and mean Q since the last episode row.
pub(crate) type Losses = [Option<f64>; 3];

/// A finished episode as a learner reports it; the run completes the row (episode number,
/// env steps, wall time) and logs it.
pub(crate) struct EpisodeEnd<'a> {
    /// Every agent's return: the pursuers', then in the two-sided game the evaders'.
    pub returns: &'a [f64],
    /// Evaders the pursuers captured.
    pub captures: u32,
    /// Evaders the wall caught (the two-sided game).
    pub exits: u32,
    /// How it ended.
    pub outcome: pursuit_sim::Outcome,
    /// Who flew it: `learner`, or `member-K` in PSO-M3DDPG.
    pub source: &'a str,
    /// The logged actor's weight mean and variance.
    pub weight_stats: (f64, f64),
    /// Critic (or value) loss, actor loss and mean Q since the last row.
    pub losses: Losses,
}

/// The learner's part of a checkpoint's `meta.json`.
pub(crate) struct LearnerMeta {
    /// Agents.
    pub agents: usize,
    /// Network sets.
    pub nets: usize,
    /// Updates taken.
    pub updates: u64,
    /// Actor layer widths.
    pub actor_widths: Vec<usize>,
    /// Critic (or value) layer widths.
    pub critic_widths: Vec<usize>,
    /// Adam step counts per network set.
    pub adam_steps: Vec<(u64, u64)>,
    /// What else the learner keeps (the PSO swarm's scalars, an exploit run's frozen side).
    pub extra: serde_json::Value,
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
    /// Episode counts of the last checkpoint and the last periodic evaluation.
    pub(crate) checkpointed_at: u64,
    pub(crate) evaluated_at: u64,
    /// The best periodic evaluation so far: (capture rate, mean global return).
    pub(crate) best_eval: Option<[f64; 2]>,
    pub(crate) log: EpisodeLog,
    pub(crate) eval_log: EvalLog,
    /// When this `run` call began.
    pub(crate) call_start: Instant,
    /// The episode count this call trains to.
    pub(crate) target: u64,
}

impl RunCore {
    /// A fresh run's state, its folder created (an existing run there is refused).
    pub(crate) fn fresh(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        let (log, eval_log) = folder::create(&run, algorithm, seed, dir)?;
        Ok(RunCore {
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
        })
    }

    /// The state of the run in `dir` at its checkpoint `meta` (read from `path`): the random
    /// state, the logs cut back to it and the best evaluation so far.
    pub(crate) fn resumed(
        run: RunConfig,
        algorithm: Algorithm,
        dir: &Path,
        meta: &CheckpointMeta,
        path: &Path,
    ) -> Result<Self> {
        let (rng, log, eval_log, best_eval) = folder::resumed_state(dir, meta, path)?;
        Ok(RunCore {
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
        })
    }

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

    /// The checkpoint metadata of the current state with the learner's part.
    pub(crate) fn checkpoint_meta(&self, parts: LearnerMeta) -> CheckpointMeta {
        CheckpointMeta {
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
        }
    }
}
