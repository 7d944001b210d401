//! The non-learning policies by name, as the command line chooses them.

use anyhow::{bail, Result};
use pursuit_sim::{derive_seed, ExitAwareInterceptor, Policy, RandomPolicy, ScriptedInterceptor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Index of the random policy's own stream among the seeds derived from `--seed`, kept
/// apart from the episode seeds 0, 1, 2, ...
const RANDOM_POLICY_STREAM: u64 = u64::MAX;

/// `random`, `scripted` or `scripted-exit-aware`, seeded from the command's seed.
pub fn baseline_policy(name: &str, seed: u64) -> Result<Box<dyn Policy>> {
    match name {
        "random" => Ok(Box::new(RandomPolicy::new(ChaCha8Rng::seed_from_u64(
            derive_seed(seed, RANDOM_POLICY_STREAM),
        )))),
        "scripted" => Ok(Box::new(ScriptedInterceptor)),
        "scripted-exit-aware" => Ok(Box::new(ExitAwareInterceptor)),
        other => bail!("unknown policy `{other}`: expected `random`, `scripted` or `scripted-exit-aware`"),
    }
}
