//! The training loop of MADDPG and M3DDPG over a `VecEnv` (SPEC 7): warm-up with random
//! actions, Gaussian exploration noise with a linear decay, an update round every k env
//! steps, per-episode logs and checkpoints in the run folder, stop and resume.
//!
//! Run folder: `config.toml` (the resolved preset), `episodes.jsonl`, `episodes.csv`,
//! `checkpoint/` (see `checkpoint.rs`).

use crate::checkpoint::{self, CheckpointMeta, RngState, TensorMap};
use crate::config::Algorithm;
use crate::error::{LearnError, Result};
use crate::logging::{EpisodeLog, EpisodeRow};
use crate::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::replay::{Batch, ReplayBuffer, TransitionLayout};
use crate::run_config::RunConfig;
use pursuit_sim::{derive_seed, VecEnv};
use rand::{Rng, SeedableRng};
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

/// A learner being trained in a run folder.
pub struct Trainer {
    run: RunConfig,
    algorithm: Algorithm,
    seed: u64,
    dir: PathBuf,
    learner: M3ddpg,
    buffer: ReplayBuffer,
    vec_env: VecEnv,
    rng: ChaCha8Rng,
    episodes_done: u64,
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
        // Seeding: one stream for the networks, one for noise and sampling, and the VecEnv's
        // episode seeds, all derived from the run's seed.
        let mut init_rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 0));
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 1));
        let learner = build_learner(&run, algorithm, &mut init_rng)?;
        Ok(Self::assemble(
            run, algorithm, seed, dir, learner, rng, 0, 0, 0.0, log,
        ))
    }

    /// Continues the run in `dir` from its last checkpoint. The replay buffer starts empty
    /// and the interrupted episodes are flown anew from fresh seeds.
    pub fn resume(dir: &Path) -> Result<Self> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let algorithm = checkpoint::learner_algorithm(&meta).ok_or_else(|| {
            LearnError::checkpoint(
                &path,
                format!("algorithm `{}` is not maddpg or m3ddpg", meta.algorithm),
            )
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
        Ok(Self::assemble(
            run,
            algorithm,
            meta.seed,
            dir,
            learner,
            rng,
            meta.episode,
            meta.env_steps,
            meta.wall_s,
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
        rng: ChaCha8Rng,
        episodes_done: u64,
        env_steps: u64,
        wall_before: f64,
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
            rng,
            episodes_done,
            env_steps,
            wall_before,
            log,
        }
    }

    /// The learner.
    pub fn learner(&self) -> &M3ddpg {
        &self.learner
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
        let train = self.run.train.clone();
        let n = self.learner.n();
        let per_obs = n * self.learner.obs_dim();
        let envs = self.vec_env.batch();
        while self.episodes_done < target && !stop.load(Ordering::Relaxed) {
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
                let next = if terminated || truncated {
                    &self.vec_env.final_observations
                } else {
                    &self.vec_env.observations
                };
                self.buffer.push(
                    &self.state[b * per_obs..(b + 1) * per_obs],
                    &self.actions[b * n * ACTION_DIM..(b + 1) * n * ACTION_DIM],
                    &self.vec_env.rewards[b * n..(b + 1) * n],
                    &next[b * per_obs..(b + 1) * per_obs],
                    terminated,
                    truncated,
                );
                for i in 0..n {
                    self.returns[b * n + i] += self.vec_env.rewards[b * n + i] as f64;
                }
                self.episode_captures[b] += self.vec_env.captures[b];
                if (terminated || truncated) && self.episodes_done < target {
                    let row = self.finish_episode(b, start)?;
                    on_episode(&row);
                    if train.checkpoint_every > 0
                        && self.episodes_done % train.checkpoint_every == 0
                        && self.episodes_done < target
                    {
                        self.save_checkpoint(start)?;
                    }
                } else if terminated || truncated {
                    self.reset_episode_stats(b);
                }
            }
            if self.env_steps >= train.warmup_steps && self.buffer.len() >= train.batch_size {
                self.update_credit += envs as u64;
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

    fn reset_episode_stats(&mut self, b: usize) {
        let n = self.learner.n();
        self.returns[b * n..(b + 1) * n].fill(0.0);
        self.episode_captures[b] = 0;
    }

    fn finish_episode(&mut self, b: usize, start: Instant) -> Result<EpisodeRow> {
        let n = self.learner.n();
        let returns = &self.returns[b * n..(b + 1) * n];
        let global: f64 = returns.iter().sum();
        let (weight_mean, weight_var) = self.learner.agents()[0].actor.weight_stats()?;
        let (c, a, k) = self.loss_sum;
        let row = EpisodeRow {
            episode: self.episodes_done,
            env_steps: self.env_steps,
            mean_reward: global / n as f64,
            global_reward: global,
            captures: self.episode_captures[b],
            outcome: self.vec_env.outcomes[b].name().to_string(),
            weight_mean,
            weight_var,
            critic_loss: (k > 0).then(|| c / k as f64),
            actor_loss: (k > 0).then(|| a / k as f64),
            wall_s: self.wall_before + start.elapsed().as_secs_f64(),
            source: "learner".to_string(),
        };
        self.loss_sum = (0.0, 0.0, 0);
        self.log.append(&row)?;
        self.episodes_done += 1;
        self.reset_episode_stats(b);
        Ok(row)
    }

    fn save_checkpoint(&self, start: Instant) -> Result<()> {
        let mut tensors = TensorMap::new();
        let adam_steps = checkpoint::put_learner(&mut tensors, &self.learner)?;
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
            extra: serde_json::Value::Null,
        };
        checkpoint::save(&self.dir, &tensors, &meta)
    }
}

/// A learner for the run's pursuers (all on one side) with the run's network sizes.
pub fn build_learner(run: &RunConfig, algorithm: Algorithm, rng: &mut ChaCha8Rng) -> Result<M3ddpg> {
    let n = run.scenario.n_pursuers();
    let obs_dim = pursuit_sim::observation::observation_dim(run.scenario.n_evaders());
    M3ddpg::new(algorithm, &vec![0; n], obs_dim, &run.train, rng)
}
