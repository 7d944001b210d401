//! Timing full learner updates on a filled buffer (`pursuit bench train`): one line per
//! network shape and update backend.

use crate::algorithms::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::data::nstep::NStepAccumulator;
use crate::data::replay::{Batch, ReplayBuffer};
use crate::error::{LearnError, Result};
use crate::nets::device::{device_name, Device};
use pursuit_runs::config::{Algorithm, CriticInput, TrainConfig, UpdateBackend};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::bench::check_threads;
use pursuit_sim::{ScenarioConfig, VecEnv};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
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

/// What `pursuit bench train` times.
pub struct TrainBenchRequest<'a> {
    /// The preset: its scenario, and its `[train]` for the batch size and network widths.
    pub run: &'a RunConfig,
    /// The learner (pso-m3ddpg's learner update is M3DDPG's; MAPPO is refused).
    pub algorithm: Algorithm,
    /// Timed updates per line.
    pub updates: usize,
    /// Worker threads.
    pub threads: usize,
    /// Every combination of shared or separate networks and own or global critic input
    /// (the preset's own first) instead of the preset's alone.
    pub all_shapes: bool,
    /// The update codes, timed back to back per shape.
    pub backends: &'a [UpdateBackend],
    /// Where the networks live.
    pub device: &'a Device,
}

/// One line of `bench train`.
#[derive(Debug, Clone, Serialize)]
pub struct TrainBench {
    /// The learner.
    pub algo: &'static str,
    /// Pursuers.
    pub agents: usize,
    /// Rows per update.
    pub batch: usize,
    /// Worker threads.
    pub threads: usize,
    /// One actor and critic for all pursuers, or one each.
    pub share_networks: bool,
    /// `own` or `global`.
    pub critic_input: &'static str,
    /// `native` or `candle`.
    pub backend: &'static str,
    /// `cpu` or the CUDA device.
    pub device: String,
    /// Milliseconds per full update.
    pub ms_per_update: f64,
}

/// Times the request's updates: one line per shape and backend.
pub fn bench_train(request: &TrainBenchRequest<'_>) -> Result<Vec<TrainBench>> {
    let TrainBenchRequest {
        run,
        algorithm,
        updates,
        threads,
        all_shapes,
        backends,
        device,
    } = *request;
    if algorithm == Algorithm::Mappo {
        return Err(LearnError::Request(
            "--algo mappo: `bench train` times the off-policy update on a replay buffer; time MAPPO with `pursuit train` (it prints env-steps/s)".into(),
        ));
    }
    if updates == 0 {
        return Err(LearnError::Request("--updates must be at least 1, got 0".into()));
    }
    check_threads(threads).map_err(LearnError::Request)?;
    if !device.is_cpu() && backends.contains(&UpdateBackend::Native) {
        return Err(LearnError::Request(
            "--backend native runs only on the CPU; use --backend candle with --device cuda".into(),
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| LearnError::Request(format!("cannot start {threads} threads: {e}")))?;
    let mut shapes = vec![(run.train.share_networks, run.train.critic_input)];
    if all_shapes {
        for share in [true, false] {
            for input in [CriticInput::Own, CriticInput::Global] {
                if !shapes.contains(&(share, input)) {
                    shapes.push((share, input));
                }
            }
        }
    }
    let mut lines = Vec::with_capacity(shapes.len() * backends.len());
    for (share_networks, critic_input) in shapes {
        for &backend in backends {
            let mut train = run.train.clone();
            train.share_networks = share_networks;
            train.critic_input = critic_input;
            train.update_backend = backend;
            let ms = pool.install(|| ms_per_update(&run.scenario, &train, algorithm, updates, device))?;
            lines.push(TrainBench {
                algo: algorithm.name(),
                agents: run.scenario.n_pursuers(),
                batch: train.batch_size,
                threads,
                share_networks,
                critic_input: critic_input.name(),
                backend: backend.name(),
                device: device_name(device),
                ms_per_update: ms,
            });
        }
    }
    Ok(lines)
}
