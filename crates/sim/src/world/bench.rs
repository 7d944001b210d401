//! The environment benchmark (`pursuit bench env`): env-steps and agent-steps per second of a
//! batched [`VecEnv`] under fixed random actions, observations and rewards included in the
//! measured work; and the same at growing team sizes, to see how the per-agent cost scales.

use crate::config::ScenarioConfig;
use crate::dynamics::ACTION_DIM;
use crate::error::{ConfigError, SimError};
use crate::step_pool::StepPool;
use crate::vec_env::VecEnv;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

/// What steps the batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stepper {
    /// [`VecEnv::step_on`] a [`StepPool`], whose threads spin between steps.
    Pool,
    /// [`VecEnv::step`] on a rayon pool.
    Rayon,
}

impl Stepper {
    /// Both steppers.
    pub const ALL: [Stepper; 2] = [Stepper::Pool, Stepper::Rayon];

    /// `pool` or `rayon`.
    pub fn name(self) -> &'static str {
        match self {
            Stepper::Pool => "pool",
            Stepper::Rayon => "rayon",
        }
    }
}

impl FromStr for Stepper {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Stepper::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| format!("unknown stepper `{s}`: expected pool or rayon"))
    }
}

/// Why a benchmark could not run.
#[derive(Debug)]
pub enum BenchError {
    /// The scenario (or one size of it) is invalid.
    Config(ConfigError),
    /// A step failed.
    Sim(SimError),
    /// A request value is out of range: the value's name and what is wrong.
    Request(String),
}

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BenchError::Config(e) => write!(f, "{e}"),
            BenchError::Sim(e) => write!(f, "{e}"),
            BenchError::Request(what) => f.write_str(what),
        }
    }
}

impl std::error::Error for BenchError {}

impl From<ConfigError> for BenchError {
    fn from(e: ConfigError) -> Self {
        BenchError::Config(e)
    }
}

impl From<SimError> for BenchError {
    fn from(e: SimError) -> Self {
        BenchError::Sim(e)
    }
}

/// Most worker threads a benchmark starts.
pub const MAX_THREADS: usize = 256;

/// Whether `threads` is a thread count a benchmark starts: the message names `--threads`.
pub fn check_threads(threads: usize) -> Result<(), String> {
    if (1..=MAX_THREADS).contains(&threads) {
        Ok(())
    } else {
        Err(format!("--threads must be in 1..={MAX_THREADS}, got {threads}"))
    }
}

/// One measurement.
#[derive(Debug, Clone, Serialize)]
pub struct EnvBench {
    /// Environments in the batch.
    pub envs: usize,
    /// Steps of the whole batch.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// `pool` or `rayon`.
    pub stepper: &'static str,
    /// Environment steps per second.
    pub env_steps_per_s: f64,
    /// UAV moves per second: env-steps times (n + m).
    pub agent_steps_per_s: f64,
}

/// Steps `envs` environments of `scenario` `steps` times on `threads` threads.
pub fn bench_env(
    scenario: &ScenarioConfig,
    envs: usize,
    steps: u64,
    threads: usize,
    stepper: Stepper,
) -> Result<EnvBench, BenchError> {
    check_counts(envs, steps, threads)?;
    let agents = scenario.n_pursuers() + scenario.n_evaders();
    let mut vec_env = VecEnv::new(scenario, envs, 0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..envs * vec_env.n() * ACTION_DIM)
        .map(|_| rng.random_range(-1.0..=1.0))
        .collect();
    let elapsed = match stepper {
        Stepper::Rayon => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| BenchError::Request(format!("cannot start {threads} threads: {e}")))?;
            pool.install(|| time_steps(steps, || vec_env.step(&actions)))?
        }
        Stepper::Pool => {
            let pool = StepPool::new(threads).map_err(BenchError::Request)?;
            time_steps(steps, || vec_env.step_on(&actions, &pool))?
        }
    };
    let env_steps = (envs as u64 * steps) as f64 / elapsed.max(1e-12);
    Ok(EnvBench {
        envs,
        steps,
        threads,
        stepper: stepper.name(),
        env_steps_per_s: env_steps,
        agent_steps_per_s: env_steps * agents as f64,
    })
}

fn check_counts(envs: usize, steps: u64, threads: usize) -> Result<(), BenchError> {
    if envs == 0 {
        return Err(BenchError::Request("--envs must be at least 1, got 0".into()));
    }
    if steps == 0 {
        return Err(BenchError::Request("--steps must be at least 1, got 0".into()));
    }
    check_threads(threads).map_err(BenchError::Request)
}

/// Seconds for `steps` calls of `step`, after one untimed call that warms caches and threads.
fn time_steps(steps: u64, mut step: impl FnMut() -> Result<(), SimError>) -> Result<f64, SimError> {
    step()?;
    let start = Instant::now();
    for _ in 0..steps {
        step()?;
    }
    Ok(start.elapsed().as_secs_f64())
}

/// One line of the scaling benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingLine {
    /// `NvM`.
    pub size: String,
    /// The field's side at this size (m).
    pub field: f64,
    /// The step limit at this size.
    pub max_steps: u32,
    /// The measurement.
    #[serde(flatten)]
    pub bench: EnvBench,
    /// Agent-steps/s of the first size divided by this size's: 1 is a flat per-agent cost.
    pub per_agent_cost_vs_first: f64,
}

/// The team sizes of `sizes`, comma-separated `NvM` (e.g. `4v2,16v8`).
pub fn parse_sizes(sizes: &str) -> Result<Vec<(usize, usize)>, BenchError> {
    sizes
        .split(',')
        .map(str::trim)
        .map(|size| {
            size.split_once('v')
                .and_then(|(n, m)| Some((n.parse::<usize>().ok()?, m.parse::<usize>().ok()?)))
                .ok_or_else(|| BenchError::Request(format!("--sizes: `{size}` is not NvM (e.g. 16v8)")))
        })
        .collect()
}

/// The per-agent rate at each team size on `scenario`'s settings, with about 4096 / n
/// environments and about 2M agent-steps of work each. With `keep_density`, the field's
/// sides and the step limit are scaled by sqrt(n / n0) (n0: `scenario`'s pursuers), so that
/// the density stays the scenario's (the swarm presets' rule, docs/design.md "Swarms");
/// without it every size plays on the scenario's field.
pub fn bench_env_scaling(
    scenario: &ScenarioConfig,
    sizes: &[(usize, usize)],
    threads: usize,
    stepper: Stepper,
    keep_density: bool,
) -> Result<Vec<ScalingLine>, BenchError> {
    let mut lines: Vec<ScalingLine> = Vec::with_capacity(sizes.len());
    for &(n, m) in sizes {
        let mut sized = scenario.clone();
        sized.pursuers.count = n;
        sized.evaders.count = m;
        let grow = if keep_density {
            (n as f64 / scenario.n_pursuers() as f64).sqrt()
        } else {
            1.0
        };
        sized.field.width *= grow;
        sized.field.height *= grow;
        sized.episode.max_steps = ((scenario.episode.max_steps as f64 * grow).round() as u32).max(1);
        sized.validate()?;
        let envs = (4096 / n.max(1)).max(1);
        let steps = (2_000_000 / (envs * (n + m))).clamp(5, 5000) as u64;
        let bench = bench_env(&sized, envs, steps, threads, stepper)?;
        let first = lines
            .first()
            .map_or(bench.agent_steps_per_s, |l| l.bench.agent_steps_per_s);
        lines.push(ScalingLine {
            size: format!("{n}v{m}"),
            field: sized.field.width,
            max_steps: sized.episode.max_steps,
            per_agent_cost_vs_first: first / bench.agent_steps_per_s,
            bench,
        });
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_are_named() {
        assert_eq!(parse_sizes("4v2, 16v8").unwrap(), vec![(4, 2), (16, 8)]);
        let err = parse_sizes("4v2,sixteen").unwrap_err().to_string();
        assert!(err.contains("`sixteen`"), "{err}");
    }

    #[test]
    fn a_measurement_counts_agents_and_refuses_zero_counts() {
        let scenario = ScenarioConfig::default();
        for stepper in Stepper::ALL {
            let line = bench_env(&scenario, 4, 3, 1, stepper).unwrap();
            assert_eq!(line.stepper, stepper.name());
            let ratio = line.agent_steps_per_s / line.env_steps_per_s;
            assert!((ratio - 6.0).abs() < 1e-9, "{ratio}");
            assert_eq!(stepper.name().parse::<Stepper>(), Ok(stepper));
        }
        assert!(bench_env(&scenario, 0, 3, 1, Stepper::Pool)
            .unwrap_err()
            .to_string()
            .contains("--envs"));
        assert!(bench_env(&scenario, 1, 1, 0, Stepper::Pool)
            .unwrap_err()
            .to_string()
            .contains("got 0"));
    }

    #[test]
    fn scaling_names_each_size_and_starts_at_one() {
        let lines = bench_env_scaling(
            &ScenarioConfig::default(),
            &[(4, 2), (8, 4)],
            1,
            Stepper::Pool,
            true,
        )
        .unwrap();
        assert_eq!(lines[0].size, "4v2");
        assert_eq!(lines[1].size, "8v4");
        assert_eq!(lines[0].per_agent_cost_vs_first, 1.0);
        // The density is kept: four times the pursuers on twice the side.
        assert_eq!((lines[0].field, lines[1].field), (500.0, 500.0 * 2f64.sqrt()));
        let lines =
            bench_env_scaling(&ScenarioConfig::default(), &[(16, 8)], 1, Stepper::Pool, true).unwrap();
        assert_eq!((lines[0].field, lines[0].max_steps), (1000.0, 600));
        let same =
            bench_env_scaling(&ScenarioConfig::default(), &[(16, 8)], 1, Stepper::Pool, false).unwrap();
        assert_eq!((same[0].field, same[0].max_steps), (500.0, 300));
        assert!(bench_env_scaling(&ScenarioConfig::default(), &[(0, 2)], 1, Stepper::Pool, true).is_err());
    }
}
