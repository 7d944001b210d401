//! `pursuit bench env`: env-steps per second of a `VecEnv` under fixed random actions,
//! observations and rewards included in the measured work.

use crate::scenario_file;
use anyhow::{Context, Result};
use pursuit_runs::config::Algorithm;
use pursuit_runs::config::{CriticInput, UpdateBackend};
use pursuit_sim::{ScenarioConfig, SimError, StepPool, VecEnv};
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
    /// `pool` or `rayon`.
    stepper: &'static str,
    env_steps_per_s: f64,
    /// UAV moves per second: env-steps times (n + m).
    agent_steps_per_s: f64,
}

/// Steps `envs` environments `steps` times on `threads` threads: on a `StepPool`, or with
/// `rayon` on a rayon pool. `overrides` are `--set KEY=VALUE` on the config.
pub fn env(
    config: &Path,
    overrides: &[String],
    envs: usize,
    steps: u64,
    threads: usize,
    rayon: bool,
) -> Result<EnvBench> {
    let file = scenario_file::load_with(config, overrides)?;
    env_of(&file.scenario, envs, steps, threads, rayon)
}

fn env_of(
    scenario: &ScenarioConfig,
    envs: usize,
    steps: u64,
    threads: usize,
    rayon: bool,
) -> Result<EnvBench> {
    let agents = scenario.n_pursuers() + scenario.n_evaders();
    let mut vec_env = VecEnv::new(scenario, envs, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..envs * vec_env.n() * 2)
        .map(|_| rng.random_range(-1.0..=1.0))
        .collect();
    let elapsed = if rayon {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("cannot start the thread pool")?;
        pool.install(|| time_steps(steps, || vec_env.step(&actions)))?
    } else {
        let pool = StepPool::new(threads).map_err(anyhow::Error::msg)?;
        time_steps(steps, || vec_env.step_on(&actions, &pool))?
    };
    let env_steps = (envs as u64 * steps) as f64 / elapsed.max(1e-12);
    Ok(EnvBench {
        envs,
        steps,
        threads,
        stepper: if rayon { "rayon" } else { "pool" },
        env_steps_per_s: env_steps,
        agent_steps_per_s: env_steps * agents as f64,
    })
}

/// Seconds for `steps` calls of `step`, after one untimed call that warms caches and threads.
fn time_steps(steps: u64, mut step: impl FnMut() -> Result<(), SimError>) -> Result<f64> {
    step()?;
    let start = Instant::now();
    for _ in 0..steps {
        step()?;
    }
    Ok(start.elapsed().as_secs_f64())
}

/// One line of `bench env --scaling`.
#[derive(Serialize)]
pub struct ScalingLine {
    size: String,
    #[serde(flatten)]
    bench: EnvBench,
    /// Agent-steps/s of the first size divided by this size's: 1 is a flat per-agent cost.
    per_agent_cost_vs_first: f64,
}

/// The per-agent rate for each `NvM` of `sizes` on the preset's field and settings, with
/// about 4096 / n environments and about 2M agent-steps of work each.
pub fn env_scaling(
    config: &Path,
    overrides: &[String],
    sizes: &str,
    threads: usize,
    rayon: bool,
) -> Result<Vec<ScalingLine>> {
    let file = scenario_file::load_with(config, overrides)?;
    let mut lines: Vec<ScalingLine> = Vec::new();
    for size in sizes.split(',').map(str::trim) {
        let (n, m) = size
            .split_once('v')
            .and_then(|(n, m)| Some((n.parse::<usize>().ok()?, m.parse::<usize>().ok()?)))
            .with_context(|| format!("--sizes: `{size}` is not NvM (e.g. 16v8)"))?;
        let mut scenario = file.scenario.clone();
        scenario.pursuers.count = n;
        scenario.evaders.count = m;
        scenario.validate().with_context(|| format!("--sizes: {size}"))?;
        let envs = (4096 / n.max(1)).max(1);
        let steps = (2_000_000 / (envs * (n + m))).clamp(5, 5000) as u64;
        let bench = env_of(&scenario, envs, steps, threads, rayon)?;
        let first = lines
            .first()
            .map_or(bench.agent_steps_per_s, |l| l.bench.agent_steps_per_s);
        lines.push(ScalingLine {
            size: size.to_string(),
            per_agent_cost_vs_first: first / bench.agent_steps_per_s,
            bench,
        });
    }
    Ok(lines)
}

/// The `bench train` line.
#[derive(Serialize)]
pub struct TrainBench {
    algo: &'static str,
    agents: usize,
    batch: usize,
    threads: usize,
    /// One actor and critic for all pursuers, or one each.
    share_networks: bool,
    /// `own` or `global`.
    critic_input: &'static str,
    /// `native` or `candle`.
    backend: &'static str,
    /// `cpu` or the CUDA device.
    device: String,
    ms_per_update: f64,
}

/// Times `updates` full updates of `algo` at the preset's batch size on `threads` threads:
/// the preset's learner, or with `all_shapes` every combination of shared or separate
/// networks and own or global critic input, the preset's first; one line per shape and
/// backend, the backends of a shape timed back to back.
pub fn train(
    config: &Path,
    algorithm: Algorithm,
    updates: usize,
    threads: usize,
    all_shapes: bool,
    backends: &[UpdateBackend],
    device: &pursuit_learn::nets::device::Device,
) -> Result<Vec<TrainBench>> {
    if algorithm == Algorithm::Mappo {
        anyhow::bail!(
            "--algo mappo: `bench train` times the off-policy update on a replay buffer; time MAPPO with `pursuit train` (it prints env-steps/s)"
        );
    }
    let file = scenario_file::load(config)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the thread pool")?;
    let mut shapes = vec![(file.train.share_networks, file.train.critic_input)];
    if all_shapes {
        for share in [true, false] {
            for input in [CriticInput::Own, CriticInput::Global] {
                if !shapes.contains(&(share, input)) {
                    shapes.push((share, input));
                }
            }
        }
    }
    let mut lines = Vec::with_capacity(shapes.len());
    for (share_networks, critic_input) in shapes {
        for &backend in backends {
            let mut train = file.train.clone();
            train.share_networks = share_networks;
            train.critic_input = critic_input;
            train.update_backend = backend;
            let ms = pool.install(|| {
                pursuit_learn::tools::bench::ms_per_update(&file.scenario, &train, algorithm, updates, device)
            })?;
            lines.push(TrainBench {
                algo: algorithm.name(),
                agents: file.scenario.n_pursuers(),
                batch: train.batch_size,
                threads,
                share_networks,
                critic_input: critic_input.name(),
                backend: backend.name(),
                device: pursuit_learn::nets::device::device_name(device),
                ms_per_update: ms,
            });
        }
    }
    Ok(lines)
}
