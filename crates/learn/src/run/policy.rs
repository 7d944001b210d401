//! Trained actors loaded from a run folder's checkpoint for evaluation: a run's pursuers, or
//! one team of a two-sided run, as an [`ActorPolicy`] (`algorithms/actor_policy.rs`).

pub use crate::algorithms::actor_policy::{net_assignment, ActorPolicy};
use crate::error::{LearnError, Result};
use crate::nets::network::{Mlp, OutputActivation};
use crate::run::checkpoint::{self, CheckpointMeta, Which};
use candle_core::Device;
use pursuit_runs::run_config::RunConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

impl ActorPolicy {
    /// The actors of the run in `dir` (its last or best checkpoint), with the run's resolved
    /// config and the checkpoint's metadata. `prefix` selects whose actors (`learner` or
    /// `swarm.best`).
    pub fn from_run(dir: &Path, prefix: &str, which: Which) -> Result<(Self, RunConfig, CheckpointMeta)> {
        let (tensors, meta, path) = checkpoint::load_which(dir, which)?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        let widths = &meta.actor_widths;
        if widths.is_empty() {
            return Err(LearnError::checkpoint(&path, "no actor widths in meta.json"));
        }
        if run.scenario.learned_evaders() {
            // A two-sided run: its pursuers are the first of its two sets.
            let team = team_actor(&tensors, &meta, &path, &run, 0)?;
            return Ok((team, run, meta));
        }
        if meta.nets != 1 && meta.nets != meta.agents {
            return Err(LearnError::checkpoint(
                &path,
                format!("{} network sets for {} agents", meta.nets, meta.agents),
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let actors = (0..meta.nets)
            .map(|_| Mlp::new(widths, OutputActivation::Tanh, &mut rng, &Device::Cpu))
            .collect::<candle_core::Result<Vec<_>>>()?;
        checkpoint::take_actors(&tensors, prefix, &actors, &path)?;
        Ok((ActorPolicy::new(actors, meta.agents, widths[0]), run, meta))
    }

    /// One team of a two-sided run in `dir` (`side` 0: the pursuers, 1: the evaders) as a
    /// policy for that team's agents, with the run's config and the checkpoint's metadata. A
    /// one-sided run is refused for the evaders' side.
    pub fn team_from_run(dir: &Path, side: usize, which: Which) -> Result<(Self, RunConfig, CheckpointMeta)> {
        let (tensors, meta, path) = checkpoint::load_which(dir, which)?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        if !run.scenario.learned_evaders() {
            if side == 0 {
                return Self::from_run(dir, "learner", which);
            }
            return Err(LearnError::checkpoint(
                &path,
                "this run's evaders flew scripted manoeuvres: it has no trained evaders (train one with evaders.policy = \"learned\")",
            ));
        }
        let team = team_actor(&tensors, &meta, &path, &run, side)?;
        Ok((team, run, meta))
    }
}

/// A two-sided run's `side` team (set `side` of its checkpoint) for that team's agents.
fn team_actor(
    tensors: &checkpoint::TensorMap,
    meta: &CheckpointMeta,
    path: &Path,
    run: &RunConfig,
    side: usize,
) -> Result<ActorPolicy> {
    if meta.nets != 2 {
        return Err(LearnError::checkpoint(
            path,
            format!(
                "a two-sided run has one network set per side; this checkpoint has {}",
                meta.nets
            ),
        ));
    }
    let widths = &meta.actor_widths;
    let actor = Mlp::new(
        widths,
        OutputActivation::Tanh,
        &mut ChaCha8Rng::seed_from_u64(0),
        &Device::Cpu,
    )?;
    checkpoint::take_network(tensors, &format!("learner.net{side}.actor"), &actor, path)?;
    let agents = if side == 0 {
        run.scenario.n_pursuers()
    } else {
        run.scenario.n_evaders()
    };
    Ok(ActorPolicy::new(vec![actor], agents, widths[0]))
}
