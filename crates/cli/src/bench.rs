//! `pursuit bench env`: env-steps per second of a `VecEnv` under fixed random actions,
//! observations and rewards included in the measured work.

use crate::scenario_file;
use anyhow::{Context, Result};
use pursuit_learn::Algorithm;
use pursuit_sim::VecEnv;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The printed line.
#[derive(Serialize)]
pub struct EnvBench {
    envs: usize,
    steps: u64,
    threads: usize,
    env_steps_per_s: f64,
    /// UAV moves per second: env-steps times (n + m).
    agent_steps_per_s: f64,
}

/// Steps `envs` environments `steps` times on `threads` threads.
pub fn env(config: &Path, envs: usize, steps: u64, threads: usize) -> Result<EnvBench> {
    let file = scenario_file::load(config)?;
    let agents = file.scenario.n_pursuers() + file.scenario.n_evaders();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the thread pool")?;
    let mut vec_env = VecEnv::new(&file.scenario, envs, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..envs * vec_env.n() * 2)
        .map(|_| rng.random_range(-1.0..=1.0))
        .collect();
    let elapsed = pool.install(|| -> Result<f64> {
        // One untimed step warms caches and the pool's threads.
        vec_env.step(&actions)?;
        let start = Instant::now();
        for _ in 0..steps {
            vec_env.step(&actions)?;
        }
        Ok(start.elapsed().as_secs_f64())
    })?;
    let env_steps = (envs as u64 * steps) as f64 / elapsed.max(1e-12);
    Ok(EnvBench {
        envs,
        steps,
        threads,
        env_steps_per_s: env_steps,
        agent_steps_per_s: env_steps * agents as f64,
    })
}

/// The `bench train` line.
#[derive(Serialize)]
pub struct TrainBench {
    algo: &'static str,
    agents: usize,
    batch: usize,
    threads: usize,
    ms_per_update: f64,
}

/// Times `updates` full updates of `algo` at the preset's batch size on `threads` threads.
pub fn train(config: &Path, algo: &str, updates: usize, threads: usize) -> Result<TrainBench> {
    let file = scenario_file::load(config)?;
    let algorithm = Algorithm::parse(algo)
        .with_context(|| format!("unknown algorithm `{algo}`: expected maddpg, m3ddpg or pso-m3ddpg"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the thread pool")?;
    let ms = pool
        .install(|| pursuit_learn::bench::ms_per_update(&file.scenario, &file.train, algorithm, updates))?;
    Ok(TrainBench {
        algo: algorithm.name(),
        agents: file.scenario.n_pursuers(),
        batch: file.train.batch_size,
        threads,
        ms_per_update: ms,
    })
}
