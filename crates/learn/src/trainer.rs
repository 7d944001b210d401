//! The training loop of all three algorithms (docs/model.md §7). MADDPG and M3DDPG collect from a
//! `VecEnv` with Gaussian exploration noise (linear decay) after a warm-up of random steps;
//! PSO-M3DDPG runs generations (`pso_m3ddpg.rs`): its members' episodes and the learner's own
//! noisy ones. Either way every episode is a training round, transitions go into the replay
//! buffer as n-step returns (`nstep.rs`), the learner takes an update round every
//! `update_every` env steps, and the run folder gets per-episode logs and checkpoints. Every
//! `eval_every` episodes the deterministic actors fly `eval_episodes` fixed episodes and the
//! best so far is kept as `checkpoint/best`.
//!
//! Run folder: `config.toml` (the resolved preset), `episodes.jsonl`, `episodes.csv`,
//! `evals.jsonl`, `generations.jsonl` (PSO-M3DDPG), `checkpoint/` (see `checkpoint.rs`).

use crate::behaviour_clone::{clone_policy, CloneConfig};
use crate::checkpoint::{self, CheckpointMeta, RngState, TensorMap};
use crate::config::{ActorInit, Algorithm};
use crate::error::{LearnError, Result};
use crate::logging::{EpisodeLog, EpisodeRow, EvalLog, EvalRow, GenerationLog};
use crate::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::noise::standard_normal;
use crate::nstep::NStepAccumulator;
use crate::policy::ActorPolicy;
use crate::replay::{Batch, ReplayBuffer, TransitionLayout};
use crate::run_config::RunConfig;
use crate::swarm::{self, FlownEpisode, Swarm, SwarmRun};
use pursuit_runs::identity::{RunIdentity, RUN_IDENTITY};
use pursuit_sim::{
    derive_seed, evaluate_parallel, EvalPlan, ExitAwareInterceptor, Outcome, Policy, ScriptedInterceptor,
    VecEnv,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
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

impl TrainSummary {
    /// The summary of a `run` call that began at `start` with `steps_before` env steps.
    pub(crate) fn of_call(
        (episodes, env_steps, wall_before): (u64, u64, f64),
        steps_before: u64,
        start: Instant,
        target: u64,
    ) -> Self {
        let elapsed = start.elapsed().as_secs_f64();
        TrainSummary {
            episodes,
            env_steps,
            wall_s: wall_before + elapsed,
            env_steps_per_s: (env_steps - steps_before) as f64 / elapsed.max(1e-9),
            interrupted: episodes < target,
        }
    }
}

/// Whether a multiple of `every` episodes (0: none) lies after `at` and at or before `done`:
/// an event due every `every` episodes, last taken after `at`, is due again.
pub(crate) fn crossed(every: u64, done: u64, at: u64) -> bool {
    every > 0 && done / every > at / every
}

/// The `evals.jsonl` row of a periodic evaluation of the pursuers against the manoeuvres.
pub(crate) fn eval_row(
    stats: &pursuit_sim::EvalStats,
    (episode, env_steps): (u64, u64),
    best: bool,
    wall_s: f64,
) -> EvalRow {
    EvalRow {
        episode,
        env_steps,
        episodes: stats.episodes as u64,
        capture_rate: stats.capture_rate,
        success_rate: stats.success_rate,
        mean_return: stats.mean_return,
        best,
        wall_s: Some(wall_s),
    }
}

/// Base of the episode seeds of the periodic evaluations: the same episodes every time and
/// in every run, apart from training seeds (derived from the run's seed) and from the seeds
/// `pursuit eval` uses.
pub const PERIODIC_EVAL_SEED: u64 = 0x5EED_E7A1_0000_0001;

/// Running sums of update statistics between two log rows.
#[derive(Default)]
struct LossSums {
    critic: f64,
    critic_count: u64,
    actor: f64,
    actor_count: u64,
    q: f64,
}

/// A learner being trained in a run folder.
pub struct Trainer {
    pub(crate) run: RunConfig,
    algorithm: Algorithm,
    seed: u64,
    dir: PathBuf,
    pub(crate) learner: M3ddpg,
    pub(crate) swarm: Option<SwarmRun>,
    buffer: ReplayBuffer,
    nstep: NStepAccumulator,
    flown_nstep: NStepAccumulator,
    vec_env: VecEnv,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) episodes_done: u64,
    checkpointed_at: u64,
    evaluated_at: u64,
    best_eval: Option<[f64; 2]>,
    eval_log: EvalLog,
    pub(crate) env_steps: u64,
    pub(crate) wall_before: f64,
    log: EpisodeLog,
    returns: Vec<f64>,
    episode_captures: Vec<u32>,
    /// Evaders the wall caught in each environment's episode so far (the two-sided game).
    episode_exits: Vec<u32>,
    losses: LossSums,
    update_credit: u64,
    actions: Vec<f32>,
    state: Vec<f32>,
    batch: Batch,
    /// `pursuit exploit`: the side (0 pursuers, 1 evaders) whose networks stay fixed and fly
    /// without exploration noise while the other side learns.
    frozen_side: Option<usize>,
}

/// Most memory the replay buffer may take (it is allocated whole at the start).
pub const MAX_BUFFER_BYTES: u64 = 4 << 30;

/// Refuses a replay buffer above `MAX_BUFFER_BYTES`, before anything is written.
fn check_buffer_memory(run: &RunConfig, layout: &TransitionLayout) -> Result<()> {
    let bytes = run.train.buffer_capacity as u64 * layout.row_len() as u64 * 4;
    if bytes > MAX_BUFFER_BYTES {
        return Err(LearnError::config(
            "train.buffer_capacity",
            run.train.buffer_capacity,
            &format!(
                "{} transitions of {} floats need {:.1} GiB, above the limit of {} GiB",
                run.train.buffer_capacity,
                layout.row_len(),
                bytes as f64 / (1u64 << 30) as f64,
                MAX_BUFFER_BYTES >> 30
            ),
        ));
    }
    Ok(())
}

/// The replay row layout of a scenario: global state, joint action, per-agent rewards (in
/// the two-sided game, the joint layout's n + m agents).
pub fn transition_layout(scenario: &pursuit_sim::ScenarioConfig) -> TransitionLayout {
    let n = scenario.joint_agents();
    let obs_dim = scenario.joint_observation_dim();
    TransitionLayout {
        state: n * obs_dim,
        action: n * ACTION_DIM,
        agents: n,
    }
}

impl Trainer {
    /// Starts a fresh run in `dir` (created; an existing run there is refused).
    pub fn new(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        check_buffer_memory(&run, &transition_layout(&run.scenario))?;
        check_two_sided(&run, algorithm)?;
        if algorithm == Algorithm::Mappo {
            return Err(LearnError::config(
                "--algo",
                "mappo",
                "MAPPO trains on-policy: start it with Training::new (MappoTrainer)",
            ));
        }
        let (log, eval_log) = create_run_folder(&run, algorithm, seed, dir)?;
        // Seeding: one stream for the networks (learner, then swarm), one for noise, PSO
        // draws, sampling and member episode seeds, and the VecEnv's episode seeds, all
        // derived from the run's seed.
        let mut init_rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 0));
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 1));
        let mut learner = build_learner(&run, algorithm, &mut init_rng)?;
        // The clone's time counts as training time (the run's wall_s starts with it).
        let cloning = Instant::now();
        if let Some(actor) = cloned_actor(&run, seed)? {
            learner.start_actors_from(&actor)?;
        }
        let clone_s = cloning.elapsed().as_secs_f64();
        let swarm = match algorithm {
            Algorithm::PsoM3ddpg => {
                let widths = learner.actor_of(0).widths();
                let nets = learner.nets().len();
                Some(SwarmRun {
                    swarm: Swarm::new(run.pso.population, &widths, nets, &mut init_rng)?,
                    actor_widths: widths,
                    nets,
                    generation: 0,
                    log: GenerationLog::create(dir)?,
                    learner_member: None,
                    learner_elite_hits: 0,
                    learner_elite_checks: 0,
                })
            }
            _ => None,
        };
        Self::assemble(
            run,
            algorithm,
            seed,
            dir,
            learner,
            swarm,
            rng,
            (0, 0, clone_s, None),
            (log, eval_log),
        )
    }

    /// Starts the run in `dir` again from episode 0 with the config, algorithm and seed it
    /// was created with: for a folder a kill left without any checkpoint. A folder that has a
    /// checkpoint is refused (resume it instead); its logs are discarded.
    pub fn restart(dir: &Path) -> Result<Self> {
        let (run, algorithm, seed) = prepare_restart(dir)?;
        Self::new(run, algorithm, seed, dir)
    }

    /// Continues the run in `dir` from its last checkpoint: networks, optimisers, random
    /// state and (PSO-M3DDPG) the whole swarm. The replay buffer starts empty and the
    /// episodes after the checkpoint are flown anew.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let (run, algorithm, learner) = learner_from_checkpoint(&tensors, &meta, &path)?;
        check_buffer_memory(&run, &transition_layout(&run.scenario))?;
        let (rng, log, eval_log, best_eval) = resumed_state(dir, &meta, &path)?;
        let swarm = match algorithm {
            Algorithm::PsoM3ddpg => {
                let widths = learner.actor_of(0).widths();
                let swarm = swarm::take_swarm(&tensors, &meta, &path)?;
                let extra = &meta.extra;
                let generation = extra["generation"].as_u64().unwrap_or(0);
                Some(SwarmRun {
                    swarm,
                    actor_widths: widths,
                    nets: learner.nets().len(),
                    generation,
                    log: GenerationLog::resume(dir, generation)?,
                    learner_member: extra["learner_member"].as_u64().map(|m| m as usize),
                    learner_elite_hits: extra["learner_elite_hits"].as_u64().unwrap_or(0),
                    learner_elite_checks: extra["learner_elite_checks"].as_u64().unwrap_or(0),
                })
            }
            _ => None,
        };
        let frozen_side = meta
            .extra
            .get("frozen_side")
            .and_then(|v| v.as_u64())
            .map(|s| s as usize);
        let mut trainer = Self::assemble(
            run,
            algorithm,
            meta.seed,
            dir,
            learner,
            swarm,
            rng,
            (meta.episode, meta.env_steps, meta.wall_s, best_eval),
            (log, eval_log),
        )?;
        if let Some(side) = frozen_side {
            trainer.freeze_side(side);
        }
        Ok(trainer)
    }

    /// `pursuit exploit`: a fresh run in `dir` on the two-sided run `source`'s config, in
    /// which `side` (0: the pursuers, 1: the evaders) flies `source`'s trained actor, fixed
    /// and without noise, while a fresh opponent learns against it by DDPG with a centralised
    /// critic (MADDPG's update: no MAAL) with the config's other defaults, for `episodes`
    /// rounds.
    pub fn exploit(source: &Path, side: usize, episodes: u64, seed: u64, dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(source)?;
        let (mut run, _, trained) = learner_from_checkpoint(&tensors, &meta, &path)?;
        if !run.scenario.learned_evaders() || side > 1 {
            return Err(LearnError::checkpoint(
                &path,
                "exploit needs a two-sided run (evaders.policy = \"learned\"), and a side of pursuers or evaders",
            ));
        }
        run.train.episodes = episodes;
        let mut trainer = Trainer::new(run, Algorithm::Maddpg, seed, dir)?;
        let from = &trained.nets()[side];
        let to = &mut trainer.learner.nets_mut()[side];
        to.actor.unflatten(&from.actor.flatten()?)?;
        to.target_actor.unflatten(&from.actor.flatten()?)?;
        trainer.freeze_side(side);
        Ok(trainer)
    }

    fn freeze_side(&mut self, side: usize) {
        self.frozen_side = Some(side);
        self.learner.freeze_set(side);
    }

    /// The side an exploit run keeps fixed (0 pursuers, 1 evaders).
    pub fn frozen_side(&self) -> Option<usize> {
        self.frozen_side
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        run: RunConfig,
        algorithm: Algorithm,
        seed: u64,
        dir: &Path,
        learner: M3ddpg,
        swarm: Option<SwarmRun>,
        rng: ChaCha8Rng,
        (episodes_done, env_steps, wall_before, best_eval): (u64, u64, f64, Option<[f64; 2]>),
        (log, eval_log): (EpisodeLog, EvalLog),
    ) -> Result<Self> {
        let n = run.scenario.joint_agents();
        let obs_dim = learner.obs_dim();
        let layout = transition_layout(&run.scenario);
        let envs = run.train.envs;
        let vec_env = VecEnv::new(&run.scenario, envs, derive_seed(seed, 2 + episodes_done))?;
        let train = &run.train;
        Ok(Trainer {
            buffer: ReplayBuffer::new(layout, run.train.buffer_capacity),
            nstep: NStepAccumulator::new(envs, train.n_step, train.gamma, train.reward_scale),
            flown_nstep: NStepAccumulator::new(1, train.n_step, train.gamma, train.reward_scale),
            evaluated_at: episodes_done,
            best_eval,
            eval_log,
            returns: vec![0.0; envs * n],
            episode_captures: vec![0; envs],
            episode_exits: vec![0; envs],
            actions: vec![0.0; envs * n * ACTION_DIM],
            state: vec![0.0; envs * n * obs_dim],
            batch: Batch::default(),
            frozen_side: None,
            losses: LossSums::default(),
            update_credit: 0,
            vec_env,
            run,
            algorithm,
            seed,
            dir: dir.to_path_buf(),
            learner,
            swarm,
            rng,
            episodes_done,
            checkpointed_at: episodes_done,
            env_steps,
            wall_before,
            log,
        })
    }

    /// Moves the learner's networks to `device` (`device::parse_device`); call it before
    /// `run`. Checkpoints are written from any device and always load on the CPU first.
    pub fn learner_to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.learner.to_device(device)
    }

    /// The learner.
    pub fn learner(&self) -> &M3ddpg {
        &self.learner
    }

    /// The swarm of a PSO-M3DDPG run.
    pub fn swarm(&self) -> Option<&Swarm> {
        self.swarm.as_ref().map(|s| &s.swarm)
    }

    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        &self.run
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.episodes_done
    }

    /// One step of every environment with the learner's actors plus exploration noise (MADDPG
    /// and M3DDPG, and the learner's own episodes in PSO-M3DDPG). Global returns of finished
    /// episodes are pushed onto `finished`; with `checkpoints` a due checkpoint is written.
    pub(crate) fn vector_step(
        &mut self,
        target: u64,
        start: Instant,
        on_episode: &mut dyn FnMut(&EpisodeRow),
        checkpoints: bool,
        finished: &mut Vec<f64>,
    ) -> Result<()> {
        let train = &self.run.train;
        let n = self.learner.n();
        let envs = self.vec_env.batch();
        let warmup = self.env_steps < train.warmup_steps;
        if !warmup || self.frozen_side.is_some() {
            self.learner
                .act(self.vec_env.observations(), envs, &mut self.actions)?;
        }
        // A frozen side flies its deterministic actions; the rest explore (the same draws,
        // in the same order, as without a frozen side).
        let pursuers = self.run.scenario.n_pursuers();
        let frozen = |i: usize| match self.frozen_side {
            Some(0) => i < pursuers,
            Some(_) => i >= pursuers,
            None => false,
        };
        let std = train.noise_std(self.episodes_done);
        for (k, a) in self.actions.iter_mut().enumerate() {
            if frozen((k / ACTION_DIM) % n) {
                continue;
            }
            *a = if warmup {
                self.rng.random_range(-1.0..=1.0)
            } else {
                (*a as f64 + std * standard_normal(&mut self.rng)).clamp(-1.0, 1.0) as f32
            };
        }
        self.state.copy_from_slice(self.vec_env.observations());
        self.vec_env.step(&self.actions)?;
        self.env_steps += envs as u64;
        self.nstep
            .push_vec_env(&mut self.buffer, &self.vec_env, &self.state, &self.actions);
        for b in 0..envs {
            let terminated = self.vec_env.terminated()[b];
            let truncated = self.vec_env.truncated()[b];
            for i in 0..n {
                self.returns[b * n + i] += self.vec_env.rewards()[b * n + i] as f64;
            }
            self.episode_captures[b] += self.vec_env.captures()[b];
            self.episode_exits[b] += self.vec_env.exits()[b];
            if !(terminated || truncated) {
                continue;
            }
            if self.episodes_done < target {
                let returns = self.returns[b * n..(b + 1) * n].to_vec();
                let pursuers = self.run.scenario.n_pursuers();
                finished.push(returns[..pursuers].iter().sum());
                let outcome = self.vec_env.outcomes()[b];
                let (captures, exits) = (self.episode_captures[b], self.episode_exits[b]);
                let row = self.log_episode(&returns, captures, exits, outcome, "learner", start)?;
                on_episode(&row);
                if checkpoints {
                    self.after_episodes(target, start)?;
                } else {
                    self.evaluate_if_due(target, start)?;
                }
            }
            self.returns[b * n..(b + 1) * n].fill(0.0);
            self.episode_captures[b] = 0;
            self.episode_exits[b] = 0;
        }
        self.train_for(envs as u64)
    }

    /// PSO-M3DDPG's step 5: steps the learner's environments until `count` more episodes have
    /// finished; returns their global returns. No checkpoint is written mid-generation.
    pub(crate) fn collect_learner_episodes(
        &mut self,
        count: u64,
        target: u64,
        start: Instant,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<Vec<f64>> {
        let mut finished = Vec::new();
        while (finished.len() as u64) < count && self.episodes_done < target {
            self.vector_step(target, start, on_episode, false, &mut finished)?;
        }
        Ok(finished)
    }

    /// Stores a flown episode's transitions (as n-step returns) and counts its env steps.
    pub(crate) fn store_flown(&mut self, episode: &FlownEpisode) {
        let n = self.learner.n();
        let per_obs = n * self.learner.obs_dim();
        let steps = episode.summary.steps as usize;
        let terminated = episode.summary.outcome.terminated();
        for t in 0..steps {
            let last = t + 1 == steps;
            self.flown_nstep.push(
                &mut self.buffer,
                0,
                &episode.states[t * per_obs..(t + 1) * per_obs],
                &episode.actions[t * n * ACTION_DIM..(t + 1) * n * ACTION_DIM],
                &episode.rewards[t * n..(t + 1) * n],
                &episode.next_states[t * per_obs..(t + 1) * per_obs],
                last && terminated,
                last && !terminated,
            );
        }
        self.env_steps += steps as u64;
    }

    /// After logging episodes: a due checkpoint, then a due periodic evaluation.
    pub(crate) fn after_episodes(&mut self, target: u64, start: Instant) -> Result<()> {
        self.checkpoint_if_due(target, start)?;
        self.evaluate_if_due(target, start)
    }

    /// Every `eval_every` episodes: the deterministic actors fly the fixed evaluation
    /// episodes; a better capture rate (ties: a higher mean global return) than any before
    /// becomes `checkpoint/best`.
    fn evaluate_if_due(&mut self, target: u64, start: Instant) -> Result<()> {
        let every = self.run.train.eval_every;
        if self.episodes_done > target || !crossed(every, self.episodes_done, self.evaluated_at) {
            return Ok(());
        }
        self.evaluated_at = self.episodes_done;
        if self.run.scenario.learned_evaders() {
            return self.evaluate_two_sided(start);
        }
        let stats = periodic_eval(&self.run, self.learner.actors())?;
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

    /// The two-sided game's periodic evaluation: both learned teams against each other on the
    /// fixed episodes, logged with the pursuers' caught rate (captured or by the wall) as
    /// `capture_rate` and their global return as `mean_return`. No `checkpoint/best`: a
    /// score that one team gains the other loses picks no best of both.
    fn evaluate_two_sided(&mut self, start: Instant) -> Result<()> {
        let train = &self.run.train;
        let scenario = &self.run.scenario;
        let mut policy = ActorPolicy::with_assignment(
            self.learner.actors(),
            self.learner.net_of().to_vec(),
            self.learner.obs_dim(),
        );
        let plan = EvalPlan::new(train.eval_episodes, PERIODIC_EVAL_SEED).with_gamma(train.gamma);
        let stats = pursuit_sim::evaluate_duel(scenario, &mut policy, plan)?;
        self.eval_log.append(&EvalRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            episodes: stats.episodes as u64,
            capture_rate: stats.caught_rate,
            success_rate: stats.success_rate,
            mean_return: stats.pursuer_mean_return * scenario.n_pursuers() as f64,
            best: false,
            wall_s: Some(self.wall_before + start.elapsed().as_secs_f64()),
        })?;
        Ok(())
    }

    /// Adds `steps` env steps of update credit and takes the update rounds it buys.
    pub(crate) fn train_for(&mut self, steps: u64) -> Result<()> {
        let train = &self.run.train;
        if self.env_steps < train.warmup_steps || self.buffer.len() < train.batch_size {
            return Ok(());
        }
        self.update_credit += steps;
        while self.update_credit >= train.update_every {
            self.update_credit -= train.update_every;
            for _ in 0..train.gradient_steps {
                self.buffer
                    .sample_into(train.batch_size, &mut self.rng, &mut self.batch);
                let stats = self.learner.update(&self.batch, &mut self.rng)?;
                let l = &mut self.losses;
                l.critic += stats.critic_loss;
                l.q += stats.q_mean;
                l.critic_count += 1;
                if let Some(a) = stats.actor_loss {
                    l.actor += a;
                    l.actor_count += 1;
                }
            }
        }
        Ok(())
    }

    /// Logs one finished episode: every agent's return (the pursuers', then in the two-sided
    /// game the evaders'), the pursuers' captures and the evaders the wall caught.
    pub(crate) fn log_episode(
        &mut self,
        returns: &[f64],
        captures: u32,
        exits: u32,
        outcome: Outcome,
        source: &str,
        start: Instant,
    ) -> Result<EpisodeRow> {
        let n = self.run.scenario.n_pursuers().min(returns.len());
        let (pursuers, evaders) = returns.split_at(n);
        let global: f64 = pursuers.iter().sum();
        let two_sided = self.run.scenario.learned_evaders();
        let (weight_mean, weight_var) = self.learner.actor_of(0).weight_stats()?;
        let l = std::mem::take(&mut self.losses);
        let mean = |sum: f64, count: u64| (count > 0).then(|| sum / count as f64);
        let row = EpisodeRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            mean_reward: global / n as f64,
            global_reward: global,
            captures,
            outcome,
            weight_mean,
            weight_var,
            critic_loss: mean(l.critic, l.critic_count),
            actor_loss: mean(l.actor, l.actor_count),
            q_mean: mean(l.q, l.critic_count),
            wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            source: source.to_string(),
            evader_mean_reward: (two_sided && !evaders.is_empty())
                .then(|| evaders.iter().sum::<f64>() / evaders.len() as f64),
            exits: two_sided.then_some(exits),
        };
        self.log.append(&row)?;
        self.episodes_done += 1;
        Ok(row)
    }

    /// Saves when the episode count has crossed a multiple of `checkpoint_every` since the
    /// last save (a PSO generation can cross one in the middle).
    fn checkpoint_if_due(&mut self, target: u64, start: Instant) -> Result<()> {
        let every = self.run.train.checkpoint_every;
        if self.episodes_done < target && crossed(every, self.episodes_done, self.checkpointed_at) {
            self.save_checkpoint(start)?;
        }
        Ok(())
    }

    pub(crate) fn save_checkpoint(&mut self, start: Instant) -> Result<()> {
        self.checkpointed_at = self.episodes_done;
        // The rows up to this checkpoint reach the disk before it does.
        self.log.sync()?;
        self.eval_log.sync()?;
        if let Some(swarm) = &self.swarm {
            swarm.log.sync()?;
        }
        let (tensors, meta) = self.checkpoint_contents(start.elapsed().as_secs_f64())?;
        checkpoint::save(&self.dir, &tensors, &meta, self.run.train.checkpoint_keep)
    }

    /// Every tensor and the metadata of a checkpoint of the current state.
    fn checkpoint_contents(&self, wall_this_call: f64) -> Result<(TensorMap, CheckpointMeta)> {
        let mut tensors = TensorMap::new();
        let adam_steps = checkpoint::put_learner(&mut tensors, &self.learner)?;
        let extra = match &self.swarm {
            Some(s) => {
                let mut extra =
                    swarm::put_swarm(&mut tensors, &s.swarm, &s.actor_widths, s.nets, s.generation)?;
                extra["learner_member"] = serde_json::json!(s.learner_member);
                extra["learner_elite_hits"] = serde_json::json!(s.learner_elite_hits);
                extra["learner_elite_checks"] = serde_json::json!(s.learner_elite_checks);
                extra
            }
            None => match self.frozen_side {
                Some(side) => serde_json::json!({ "frozen_side": side }),
                None => serde_json::Value::Null,
            },
        };
        let set = &self.learner.nets()[0];
        let meta = CheckpointMeta {
            format_version: checkpoint::FORMAT_VERSION,
            algorithm: self.algorithm.name().to_string(),
            episode: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_before + wall_this_call,
            seed: self.seed,
            config: self.run.to_toml_string(),
            agents: self.learner.n(),
            nets: self.learner.nets().len(),
            updates: self.learner.updates(),
            actor_widths: set.actor.widths(),
            critic_widths: set.critic.widths(),
            adam_steps,
            rng: RngState::of(&self.rng),
            best_eval: self.best_eval,
            extra,
        };
        Ok((tensors, meta))
    }
}

/// What every learner's resume restores besides its networks: the random state, the logs cut
/// back to the checkpoint, and the best periodic evaluation so far.
pub(crate) fn resumed_state(
    dir: &Path,
    meta: &CheckpointMeta,
    path: &Path,
) -> Result<(ChaCha8Rng, EpisodeLog, EvalLog, Option<[f64; 2]>)> {
    let rng = meta
        .rng
        .restore()
        .ok_or_else(|| LearnError::checkpoint(path, "unreadable random state"))?;
    let log = EpisodeLog::resume(dir, meta.episode)?;
    let eval_log = EvalLog::resume(dir, meta.episode)?;
    // `checkpoint/best` may come from an evaluation after the last checkpoint: a resumed run
    // replaces it only with a better one.
    let best_eval = match checkpoint::has_best(dir) {
        true => {
            let (_, best, _) = checkpoint::load_which(dir, checkpoint::Which::Best)?;
            better_eval(meta.best_eval, best.best_eval)
        }
        false => meta.best_eval,
    };
    Ok((rng, log, eval_log, best_eval))
}

/// Creates the run folder `dir` for a fresh run: `config.toml`, `run.json` and empty logs. A
/// folder that already holds a run is refused before anything is written.
pub(crate) fn create_run_folder(
    run: &RunConfig,
    algorithm: Algorithm,
    seed: u64,
    dir: &Path,
) -> Result<(EpisodeLog, EvalLog)> {
    if dir.join("checkpoint").exists() || dir.join("episodes.jsonl").exists() {
        return Err(LearnError::checkpoint(
            dir,
            "it already holds a run; use --resume to continue it or choose another --out",
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
    let config_path = dir.join("config.toml");
    std::fs::write(&config_path, run.to_toml_string()).map_err(|e| LearnError::io(&config_path, e))?;
    let identity = RunIdentity {
        algorithm: algorithm.name().to_string(),
        seed,
    };
    let identity_path = dir.join(RUN_IDENTITY);
    std::fs::write(
        &identity_path,
        serde_json::to_string(&identity).expect("identity serialises"),
    )
    .map_err(|e| LearnError::io(&identity_path, e))?;
    let log = EpisodeLog::create_for(dir, run.scenario.learned_evaders())?;
    let eval_log = EvalLog::create(dir)?;
    Ok((log, eval_log))
}

/// The run's config, algorithm and seed from a folder a kill left without a checkpoint, its
/// logs and partial checkpoints removed (for a restart from episode 0). A folder that has a
/// checkpoint is refused.
pub(crate) fn prepare_restart(dir: &Path) -> Result<(RunConfig, Algorithm, u64)> {
    if checkpoint::load(dir).is_ok() {
        return Err(LearnError::checkpoint(
            dir,
            "it has a checkpoint; resume it with --resume alone (a restart would discard it)",
        ));
    }
    let config_path = dir.join("config.toml");
    let text = std::fs::read_to_string(&config_path).map_err(|e| LearnError::io(&config_path, e))?;
    let run = RunConfig::from_toml_str(&text)?;
    let identity = RunIdentity::read(dir)?;
    let algorithm = Algorithm::parse(&identity.algorithm).ok_or_else(|| {
        LearnError::checkpoint(
            dir,
            format!("unknown algorithm `{}` in {RUN_IDENTITY}", identity.algorithm),
        )
    })?;
    clear_run_outputs(dir)?;
    Ok((run, algorithm, identity.seed))
}

/// Removes a run folder's logs and checkpoints.
fn clear_run_outputs(dir: &Path) -> Result<()> {
    for name in [
        "episodes.jsonl",
        "episodes.csv",
        "evals.jsonl",
        "generations.jsonl",
        "updates.jsonl",
    ] {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| LearnError::io(&path, e))?;
        }
    }
    for leftover in ["checkpoint", "checkpoint.partial", "checkpoint.old"] {
        let path = dir.join(leftover);
        if path.exists() {
            std::fs::remove_dir_all(&path).map_err(|e| LearnError::io(&path, e))?;
        }
    }
    Ok(())
}

/// The actor `train.actor_init` asks for: a DAgger clone of a scripted teacher (on its own
/// seed stream, apart from the VecEnv's), or none for random weights.
pub(crate) fn cloned_actor(run: &RunConfig, seed: u64) -> Result<Option<crate::network::Mlp>> {
    let teacher: Option<Box<dyn Policy>> = match run.train.actor_init {
        ActorInit::Random => None,
        ActorInit::CloneInterceptor => Some(Box::new(ScriptedInterceptor)),
        ActorInit::CloneExitAware => Some(Box::new(ExitAwareInterceptor)),
        ActorInit::ClonePlanner => Some(Box::new(pursuit_sim::Planner)),
    };
    let Some(mut teacher) = teacher else {
        return Ok(None);
    };
    let cfg = CloneConfig {
        rounds: run.train.clone_rounds,
        episodes_per_round: run.train.clone_episodes_per_round,
        ..CloneConfig::standard(derive_seed(seed, u64::MAX))
    };
    let (actor, _) = clone_policy(
        &run.scenario,
        run.train.actor_hidden_widths(),
        teacher.as_mut(),
        &cfg,
    )?;
    Ok(Some(actor))
}

/// The deterministic `actors` (one shared, or one per pursuer) on the run's fixed periodic
/// evaluation episodes.
pub(crate) fn periodic_eval(
    run: &RunConfig,
    actors: Vec<crate::network::Mlp>,
) -> Result<pursuit_sim::EvalStats> {
    let scenario = &run.scenario;
    let (n, obs_dim) = (scenario.n_pursuers(), scenario.observation_dim());
    let plan = EvalPlan::new(run.train.eval_episodes, PERIODIC_EVAL_SEED).with_gamma(run.train.gamma);
    Ok(evaluate_parallel(
        scenario,
        scenario.evader_strategy.kind,
        || ActorPolicy::new(actors.clone(), n, obs_dim),
        plan,
    )?)
}

/// The better of two periodic-evaluation scores (capture rate, then mean return); `a` on a tie.
pub(crate) fn better_eval(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> Option<[f64; 2]> {
    match (a, b) {
        (Some(x), Some(y)) if y[0] > x[0] || (y[0] == x[0] && y[1] > x[1]) => Some(y),
        (None, y) => y,
        (x, _) => x,
    }
}

/// A learner for the run's agents with the run's network sizes: the pursuers, all on one
/// side, or in the two-sided game the pursuers (side 0) and the learned evaders (side 1)
/// of the joint layout.
pub fn build_learner(run: &RunConfig, algorithm: Algorithm, rng: &mut ChaCha8Rng) -> Result<M3ddpg> {
    let sides = run.scenario.agent_sides();
    let obs_dim = run.scenario.joint_observation_dim();
    M3ddpg::new(algorithm, &sides, obs_dim, &run.train, rng)
}

/// Refuses what the two-sided game does not have: PSO-M3DDPG's swarm (of pursuer teams
/// scored against scripted evaders), an actor cloned from a scripted pursuer policy, and
/// separate networks (each side shares one set).
fn check_two_sided(run: &RunConfig, algorithm: Algorithm) -> Result<()> {
    if !run.scenario.learned_evaders() {
        return Ok(());
    }
    if algorithm == Algorithm::PsoM3ddpg {
        return Err(LearnError::config(
            "--algo",
            "pso-m3ddpg",
            "the two-sided game (evaders.policy = \"learned\") trains with maddpg or m3ddpg",
        ));
    }
    if run.train.actor_init != ActorInit::Random {
        return Err(LearnError::config(
            "train.actor_init",
            format!("{:?}", run.train.actor_init),
            "the two-sided game starts both sides from random actors (\"random\")",
        ));
    }
    if !run.train.share_networks {
        return Err(LearnError::config(
            "train.share_networks",
            false,
            "the two-sided game shares one network set per side (true)",
        ));
    }
    Ok(())
}

/// The resolved config, the algorithm and the learner (networks and optimisers) a
/// checkpoint holds; `path` names it in errors.
pub fn learner_from_checkpoint(
    tensors: &TensorMap,
    meta: &CheckpointMeta,
    path: &Path,
) -> Result<(RunConfig, Algorithm, M3ddpg)> {
    let algorithm = Algorithm::parse(&meta.algorithm)
        .ok_or_else(|| LearnError::checkpoint(path, format!("unknown algorithm `{}`", meta.algorithm)))?;
    if algorithm == Algorithm::Mappo {
        return Err(LearnError::checkpoint(
            path,
            "it holds a MAPPO learner (an actor and a value function), not an off-policy learner with critics",
        ));
    }
    let run = RunConfig::from_toml_str(&meta.config)?;
    // The networks are overwritten from the checkpoint; the stream only sizes them.
    let mut learner = build_learner(&run, algorithm, &mut ChaCha8Rng::seed_from_u64(0))?;
    checkpoint::take_learner(tensors, meta, &mut learner, path)?;
    Ok((run, algorithm, learner))
}

#[cfg(test)]
mod tests {
    use super::better_eval;

    #[test]
    fn better_eval_compares_capture_then_return_and_keeps_the_first_on_ties() {
        let (a, b) = (Some([0.4, 10.0]), Some([0.4, 12.0]));
        assert_eq!(better_eval(a, b), b);
        assert_eq!(better_eval(b, a), b);
        assert_eq!(better_eval(Some([0.5, -99.0]), b), Some([0.5, -99.0]));
        assert_eq!(better_eval(a, a), a);
        assert_eq!(better_eval(None, a), a);
        assert_eq!(better_eval(a, None), a);
        assert_eq!(better_eval(None, None), None);
    }
}
