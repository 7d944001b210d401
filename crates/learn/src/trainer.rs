//! The training loop of all three algorithms (SPEC 7). MADDPG and M3DDPG collect from a
//! `VecEnv` with Gaussian exploration noise (linear decay) after a warm-up of random steps;
//! PSO-M3DDPG collects from its swarm, one episode per member per generation
//! (`pso_m3ddpg.rs`). Either way every episode is a training round, transitions go into the
//! replay buffer, the learner takes an update round every `update_every` env steps, and the
//! run folder gets per-episode logs and checkpoints.
//!
//! Run folder: `config.toml` (the resolved preset), `episodes.jsonl`, `episodes.csv`,
//! `generations.jsonl` (PSO-M3DDPG), `checkpoint/` (see `checkpoint.rs`).

use crate::checkpoint::{self, CheckpointMeta, RngState, TensorMap};
use crate::config::Algorithm;
use crate::error::{LearnError, Result};
use crate::logging::{EpisodeLog, EpisodeRow, GenerationLog, GenerationRow};
use crate::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::pso_m3ddpg::{self as pso, Swarm};
use crate::replay::{Batch, ReplayBuffer, TransitionLayout};
use crate::run_config::RunConfig;
use pursuit_sim::{derive_seed, VecEnv};
use rand::{Rng, RngCore, SeedableRng};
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

/// A standard normal draw (Box-Muller).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The swarm of a PSO-M3DDPG run and its bookkeeping.
struct SwarmRun {
    swarm: Swarm,
    actor_widths: Vec<usize>,
    generation: u64,
    log: GenerationLog,
}

/// A learner being trained in a run folder.
pub struct Trainer {
    run: RunConfig,
    algorithm: Algorithm,
    seed: u64,
    dir: PathBuf,
    learner: M3ddpg,
    swarm: Option<SwarmRun>,
    buffer: ReplayBuffer,
    vec_env: VecEnv,
    rng: ChaCha8Rng,
    episodes_done: u64,
    checkpointed_at: u64,
    env_steps: u64,
    wall_before: f64,
    log: EpisodeLog,
    returns: Vec<f64>,
    episode_captures: Vec<u32>,
    loss_sum: (f64, f64, u64),
    update_credit: u64,
    actions: Vec<f32>,
    state: Vec<f32>,
    batch: Batch,
}

impl Trainer {
    /// Starts a fresh run in `dir` (created; an existing run there is refused).
    pub fn new(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        if dir.join("checkpoint").exists() || dir.join("episodes.jsonl").exists() {
            return Err(LearnError::checkpoint(
                dir,
                "it already holds a run; use --resume to continue it or choose another --out",
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
        let config_path = dir.join("config.toml");
        std::fs::write(&config_path, run.to_toml_string()).map_err(|e| LearnError::io(&config_path, e))?;
        let log = EpisodeLog::create(dir)?;
        // Seeding: one stream for the networks (learner, then swarm), one for noise, PSO
        // draws, sampling and member episode seeds, and the VecEnv's episode seeds, all
        // derived from the run's seed.
        let mut init_rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 0));
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 1));
        let learner = build_learner(&run, algorithm, &mut init_rng)?;
        let swarm = match algorithm {
            Algorithm::PsoM3ddpg => {
                let widths = learner.agents()[0].actor.widths();
                Some(SwarmRun {
                    swarm: Swarm::new(run.pso.population, &widths, learner.n(), &mut init_rng)?,
                    actor_widths: widths,
                    generation: 0,
                    log: GenerationLog::create(dir)?,
                })
            }
            _ => None,
        };
        Ok(Self::assemble(
            run,
            algorithm,
            seed,
            dir,
            learner,
            swarm,
            rng,
            (0, 0, 0.0),
            log,
        ))
    }

    /// Continues the run in `dir` from its last checkpoint: networks, optimisers, random
    /// state and (PSO-M3DDPG) the whole swarm. The replay buffer starts empty and the
    /// episodes after the checkpoint are flown anew.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let algorithm = Algorithm::parse(&meta.algorithm).ok_or_else(|| {
            LearnError::checkpoint(&path, format!("unknown algorithm `{}`", meta.algorithm))
        })?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        let mut init_rng = ChaCha8Rng::seed_from_u64(0);
        let mut learner = build_learner(&run, algorithm, &mut init_rng)?;
        checkpoint::take_learner(&tensors, &meta, &mut learner, &path)?;
        let rng = meta
            .rng
            .restore()
            .ok_or_else(|| LearnError::checkpoint(&path, "unreadable random state"))?;
        let log = EpisodeLog::resume(dir, meta.episode)?;
        let swarm = match algorithm {
            Algorithm::PsoM3ddpg => {
                let widths = learner.agents()[0].actor.widths();
                let swarm = checkpoint::take_swarm(&tensors, &meta, &path)?;
                let generation = meta.extra["generation"].as_u64().unwrap_or(0);
                Some(SwarmRun {
                    swarm,
                    actor_widths: widths,
                    generation,
                    log: GenerationLog::resume(dir, generation)?,
                })
            }
            _ => None,
        };
        Ok(Self::assemble(
            run,
            algorithm,
            meta.seed,
            dir,
            learner,
            swarm,
            rng,
            (meta.episode, meta.env_steps, meta.wall_s),
            log,
        ))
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
        (episodes_done, env_steps, wall_before): (u64, u64, f64),
        log: EpisodeLog,
    ) -> Self {
        let n = run.scenario.n_pursuers();
        let obs_dim = learner.obs_dim();
        let layout = TransitionLayout {
            state: n * obs_dim,
            action: n * ACTION_DIM,
            agents: n,
        };
        let envs = run.train.envs;
        let vec_env = VecEnv::new(&run.scenario, envs, derive_seed(seed, 2 + episodes_done));
        Trainer {
            buffer: ReplayBuffer::new(layout, run.train.buffer_capacity),
            returns: vec![0.0; envs * n],
            episode_captures: vec![0; envs],
            actions: vec![0.0; envs * n * ACTION_DIM],
            state: vec![0.0; envs * n * obs_dim],
            batch: Batch::default(),
            loss_sum: (0.0, 0.0, 0),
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
        }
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

    /// Trains until `target` episodes are finished or `stop` is raised, calling
    /// `on_episode` after each logged episode; writes a checkpoint at the end either way.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        let start = Instant::now();
        let steps_before = self.env_steps;
        while self.episodes_done < target && !stop.load(Ordering::Relaxed) {
            if self.swarm.is_some() {
                self.generation(target, start, on_episode)?;
            } else {
                self.vector_step(target, start, on_episode)?;
            }
        }
        self.save_checkpoint(start)?;
        let elapsed = start.elapsed().as_secs_f64();
        Ok(TrainSummary {
            episodes: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_before + elapsed,
            env_steps_per_s: (self.env_steps - steps_before) as f64 / elapsed.max(1e-9),
            interrupted: self.episodes_done < target,
        })
    }

    /// MADDPG / M3DDPG: one step of every environment with noisy actor actions.
    fn vector_step(
        &mut self,
        target: u64,
        start: Instant,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<()> {
        let train = &self.run.train;
        let n = self.learner.n();
        let envs = self.vec_env.batch();
        if self.env_steps < train.warmup_steps {
            for a in self.actions.iter_mut() {
                *a = self.rng.random_range(-1.0..=1.0);
            }
        } else {
            self.learner
                .act(&self.vec_env.observations, envs, &mut self.actions)?;
            let std = train.noise_std(self.episodes_done);
            for a in self.actions.iter_mut() {
                *a = (*a as f64 + std * standard_normal(&mut self.rng)).clamp(-1.0, 1.0) as f32;
            }
        }
        self.state.copy_from_slice(&self.vec_env.observations);
        self.vec_env.step(&self.actions)?;
        self.env_steps += envs as u64;
        for b in 0..envs {
            let terminated = self.vec_env.terminated[b];
            let truncated = self.vec_env.truncated[b];
            self.buffer
                .push_vec_env_slot(&self.vec_env, &self.state, &self.actions, b);
            for i in 0..n {
                self.returns[b * n + i] += self.vec_env.rewards[b * n + i] as f64;
            }
            self.episode_captures[b] += self.vec_env.captures[b];
            if !(terminated || truncated) {
                continue;
            }
            if self.episodes_done < target {
                let returns = self.returns[b * n..(b + 1) * n].to_vec();
                let outcome = self.vec_env.outcomes[b].name();
                let row = self.log_episode(&returns, self.episode_captures[b], outcome, "learner", start)?;
                on_episode(&row);
                self.checkpoint_if_due(target, start)?;
            }
            self.returns[b * n..(b + 1) * n].fill(0.0);
            self.episode_captures[b] = 0;
        }
        self.train_for(envs as u64)
    }

    /// PSO-M3DDPG: one generation of the swarm (see `pso_m3ddpg.rs`).
    fn generation(
        &mut self,
        target: u64,
        start: Instant,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<()> {
        let s = self.swarm.as_mut().expect("generation needs a swarm");
        let k = s.swarm.members.len();
        let flying = k.min((target - self.episodes_done) as usize);
        let seeds: Vec<u64> = (0..k).map(|_| self.rng.next_u64()).collect();
        let learner_seed = self.rng.next_u64();
        let n = self.learner.n();
        // Step 2: every member flies an episode, in parallel; only a final partial
        // generation flies fewer.
        let flown = pso::fly_members(
            &self.run.scenario,
            &s.swarm.members[..flying],
            &s.actor_widths,
            n,
            &seeds[..flying],
        )?;
        let mut fitness = Vec::with_capacity(flying);
        let mut steps = 0u64;
        let per_obs = n * self.learner.obs_dim();
        for (m, episode) in flown.iter().enumerate() {
            for t in 0..episode.steps {
                let last = t + 1 == episode.steps;
                self.buffer.push(
                    &episode.states[t * per_obs..(t + 1) * per_obs],
                    &episode.actions[t * n * ACTION_DIM..(t + 1) * n * ACTION_DIM],
                    &episode.rewards[t * n..(t + 1) * n],
                    &episode.next_states[t * per_obs..(t + 1) * per_obs],
                    last && episode.terminated,
                    last && !episode.terminated,
                );
            }
            self.env_steps += episode.steps as u64;
            steps += episode.steps as u64;
            fitness.push(episode.returns.iter().sum::<f64>());
            let row = self.log_episode(
                &episode.returns,
                episode.captures,
                episode.outcome,
                &format!("member-{m}"),
                start,
            )?;
            on_episode(&row);
        }
        let s = self.swarm.as_mut().expect("swarm present");
        let mut all_fitness: Vec<f64> = s.swarm.members.iter().map(|m| m.fitness).collect();
        all_fitness[..flying].copy_from_slice(&fitness);
        s.swarm.record_fitness(&all_fitness);
        if flying < k {
            // The run ends inside this generation: no PSO step for members that did not fly.
            return self.train_for(steps);
        }
        // Steps 3-4: elites kept, the others move.
        let (elites, velocity_norm) = s.swarm.advance(&self.run.pso, &mut self.rng);
        // Step 5: the learner trains in proportion to the env steps collected.
        self.train_for(steps)?;
        // Step 6: the learner's actors replace the worst non-elite member.
        let theta = pso::learner_theta(&self.learner)?;
        let s = self.swarm.as_mut().expect("swarm present");
        let replaced = s.swarm.copy_in(theta, &elites);
        // The learner's own return, on an episode that neither trains nor counts as a round.
        let actors: Vec<_> = self.learner.agents().iter().map(|a| a.actor.clone()).collect();
        let learner_episode = pso::fly_episode(&self.run.scenario, actors, learner_seed)?;
        let finite = |v: f64| v.is_finite().then_some(v);
        let row = GenerationRow {
            generation: s.generation,
            episodes: self.episodes_done,
            env_steps: self.env_steps,
            fitness_best: fitness.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            fitness_mean: fitness.iter().sum::<f64>() / fitness.len() as f64,
            fitness_worst: fitness.iter().cloned().fold(f64::INFINITY, f64::min),
            learner_return: learner_episode.returns.iter().sum(),
            global_best_member: s.swarm.best_member,
            global_best_fitness: finite(s.swarm.best_fitness),
            velocity_norm,
            elites,
            replaced_member: replaced,
        };
        s.log.append(&row)?;
        s.generation += 1;
        self.checkpoint_if_due(target, start)
    }

    /// Adds `steps` env steps of update credit and takes the update rounds it buys.
    fn train_for(&mut self, steps: u64) -> Result<()> {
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
                let stats = self.learner.update(&self.batch)?;
                self.loss_sum.0 += stats.critic_loss;
                self.loss_sum.1 += stats.actor_loss;
                self.loss_sum.2 += 1;
            }
        }
        Ok(())
    }

    fn log_episode(
        &mut self,
        returns: &[f64],
        captures: u32,
        outcome: &str,
        source: &str,
        start: Instant,
    ) -> Result<EpisodeRow> {
        let n = returns.len();
        let global: f64 = returns.iter().sum();
        let (weight_mean, weight_var) = self.learner.agents()[0].actor.weight_stats()?;
        let (c, a, k) = self.loss_sum;
        let row = EpisodeRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            mean_reward: global / n as f64,
            global_reward: global,
            captures,
            outcome: outcome.to_string(),
            weight_mean,
            weight_var,
            critic_loss: (k > 0).then(|| c / k as f64),
            actor_loss: (k > 0).then(|| a / k as f64),
            wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            source: source.to_string(),
        };
        self.loss_sum = (0.0, 0.0, 0);
        self.log.append(&row)?;
        self.episodes_done += 1;
        Ok(row)
    }

    /// Saves when the episode count has crossed a multiple of `checkpoint_every` since the
    /// last save (a PSO generation can cross one in the middle).
    fn checkpoint_if_due(&mut self, target: u64, start: Instant) -> Result<()> {
        let every = self.run.train.checkpoint_every;
        if every > 0
            && self.episodes_done < target
            && self.episodes_done / every > self.checkpointed_at / every
        {
            self.save_checkpoint(start)?;
        }
        Ok(())
    }

    fn save_checkpoint(&mut self, start: Instant) -> Result<()> {
        self.checkpointed_at = self.episodes_done;
        let mut tensors = TensorMap::new();
        let adam_steps = checkpoint::put_learner(&mut tensors, &self.learner)?;
        let extra = match &self.swarm {
            Some(s) => checkpoint::put_swarm(
                &mut tensors,
                &s.swarm,
                &s.actor_widths,
                self.learner.n(),
                s.generation,
            )?,
            None => serde_json::Value::Null,
        };
        let agent = &self.learner.agents()[0];
        let meta = CheckpointMeta {
            format_version: checkpoint::FORMAT_VERSION,
            algorithm: self.algorithm.name().to_string(),
            episode: self.episodes_done,
            env_steps: self.env_steps,
            wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            seed: self.seed,
            config: self.run.to_toml_string(),
            agents: self.learner.n(),
            actor_widths: agent.actor.widths(),
            critic_widths: agent.critic.widths(),
            adam_steps,
            rng: RngState::of(&self.rng),
            extra,
        };
        checkpoint::save(&self.dir, &tensors, &meta)
    }
}

/// A learner for the run's pursuers (all on one side) with the run's network sizes.
pub fn build_learner(run: &RunConfig, algorithm: Algorithm, rng: &mut ChaCha8Rng) -> Result<M3ddpg> {
    let n = run.scenario.n_pursuers();
    let obs_dim = pursuit_sim::observation::observation_dim(
        run.scenario.observation.encoding,
        run.scenario.n_evaders(),
    );
    M3ddpg::new(algorithm, &vec![0; n], obs_dim, &run.train, rng)
}
