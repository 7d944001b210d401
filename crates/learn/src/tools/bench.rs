//! Timing full learner updates on a filled buffer (`pursuit bench train`).

use crate::algorithms::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::data::nstep::NStepAccumulator;
use crate::data::replay::{Batch, ReplayBuffer};
use crate::error::Result;
use pursuit_runs::config::{Algorithm, TrainConfig};
use pursuit_sim::{ScenarioConfig, VecEnv};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Fills `buffer` with at least `transitions` transitions of uniformly random pursuers
/// (as the trainer stores them: `train`'s n-step returns and reward scale).
pub fn fill_with_random_play(
    buffer: &mut ReplayBuffer,
    scenario: &ScenarioConfig,
    train: &TrainConfig,
    transitions: usize,
    seed: u64,
) -> Result<()> {
    let envs = 64.min(transitions.max(1));
    let mut vec_env = VecEnv::new(scenario, envs, seed)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = vec_env.n();
    let per_obs = n * vec_env.observation_dim();
    let mut actions = vec![0.0f32; envs * n * ACTION_DIM];
    let mut state = vec![0.0f32; envs * per_obs];
    let mut nstep = NStepAccumulator::new(envs, train.n_step, train.gamma, train.reward_scale);
    let mut steps = 0;
    while steps < transitions {
        for a in actions.iter_mut() {
            *a = rng.random_range(-1.0..=1.0);
        }
        state.copy_from_slice(vec_env.observations());
        vec_env.step(&actions)?;
        nstep.push_vec_env(buffer, &vec_env, &state, &actions);
        steps += envs;
    }
    Ok(())
}

/// Milliseconds per full update (every agent's critic and actor) at the preset's batch
/// size, over `updates` updates after a few untimed ones, with the networks on `device`;
/// runs on rayon's current pool.
pub fn ms_per_update(
    scenario: &ScenarioConfig,
    train: &TrainConfig,
    algorithm: Algorithm,
    updates: usize,
    device: &candle_core::Device,
) -> Result<f64> {
    let n = scenario.n_pursuers();
    let obs_dim = scenario.observation_dim();
    let layout = crate::learners::transition_layout(scenario);
    let fill = train.buffer_capacity.min(20_000).max(train.batch_size);
    let mut buffer = ReplayBuffer::new(layout, fill);
    fill_with_random_play(&mut buffer, scenario, train, fill, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut learner = M3ddpg::new(algorithm, &vec![0; n], obs_dim, train, &mut rng)?;
    learner.to_device(device)?;
    let mut batch = Batch::default();
    for _ in 0..5 {
        buffer.sample_into(train.batch_size, &mut rng, &mut batch);
        learner.update(&batch, &mut rng)?;
    }
    let start = Instant::now();
    for _ in 0..updates {
        buffer.sample_into(train.batch_size, &mut rng, &mut batch);
        learner.update(&batch, &mut rng)?;
    }
    // A CUDA device works asynchronously: the time counts only once its queue has drained.
    device.synchronize()?;
    Ok(start.elapsed().as_secs_f64() * 1e3 / updates.max(1) as f64)
}
