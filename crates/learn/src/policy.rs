//! Trained actors as a `pursuit-sim` policy: deterministic mu_i(o_i), no noise, loaded from
//! a run folder's checkpoint for evaluation.

use crate::checkpoint::{self, CheckpointMeta};
use crate::error::{LearnError, Result};
use crate::m3ddpg::act_with;
use crate::network::{Mlp, OutputActivation};
use crate::run_config::RunConfig;
use candle_core::Device;
use pursuit_sim::{Policy, PursuitEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// One actor per pursuer.
pub struct ActorPolicy {
    actors: Vec<Mlp>,
    obs_dim: usize,
}

impl ActorPolicy {
    /// Wraps actors (one per pursuer, each taking `obs_dim` numbers).
    pub fn new(actors: Vec<Mlp>, obs_dim: usize) -> Self {
        ActorPolicy { actors, obs_dim }
    }

    /// The learner's actors of the run in `dir`, with the run's resolved config and the
    /// checkpoint's metadata. `prefix` selects whose actors (`learner` or a swarm member).
    pub fn from_run(dir: &Path, prefix: &str) -> Result<(Self, RunConfig, CheckpointMeta)> {
        let (tensors, meta, path) = checkpoint::load(dir)?;
        let run = RunConfig::from_toml_str(&meta.config)?;
        let widths = &meta.actor_widths;
        if widths.is_empty() {
            return Err(LearnError::checkpoint(&path, "no actor widths in meta.json"));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let actors = (0..meta.agents)
            .map(|_| Mlp::new(widths, OutputActivation::Tanh, &mut rng, &Device::Cpu))
            .collect::<candle_core::Result<Vec<_>>>()?;
        checkpoint::take_actors(&tensors, prefix, &actors, &path)?;
        Ok((ActorPolicy::new(actors, widths[0]), run, meta))
    }

    /// Number of pursuers the policy drives.
    pub fn agents(&self) -> usize {
        self.actors.len()
    }

    /// Observation length per pursuer.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
}

impl Policy for ActorPolicy {
    fn act(&mut self, _env: &PursuitEnv, obs: &[f32], actions: &mut [f32]) {
        let actors: Vec<&Mlp> = self.actors.iter().collect();
        act_with(&actors, self.obs_dim, obs, 1, actions, &Device::Cpu)
            .expect("actor shapes were checked against the checkpoint");
    }
}
