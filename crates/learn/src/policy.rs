//! Trained actors as a `pursuit-sim` policy: deterministic mu_i(o_i), no noise, loaded from
//! a run folder's checkpoint for evaluation.

use crate::checkpoint::{self, CheckpointMeta, Which};
use crate::error::{LearnError, Result};
use crate::m3ddpg::act_with;
use crate::network::{Mlp, OutputActivation};
use crate::run_config::RunConfig;
use candle_core::Device;
use pursuit_sim::{JointPolicy, Policy, StateView};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// The distinct actors of a policy and which pursuer uses which.
pub struct ActorPolicy {
    actors: Vec<Mlp>,
    net_of: Vec<usize>,
    obs_dim: usize,
}

/// Which actor serves each of `agents` pursuers when a policy has `nets` actors: one shared
/// by all, or one each.
pub fn net_assignment(agents: usize, nets: usize) -> Vec<usize> {
    if nets == 1 {
        vec![0; agents]
    } else {
        (0..agents).collect()
    }
}

impl ActorPolicy {
    /// Wraps actors for `agents` pursuers: one actor shared by all, or one per pursuer.
    pub fn new(actors: Vec<Mlp>, agents: usize, obs_dim: usize) -> Self {
        assert!(
            actors.len() == 1 || actors.len() == agents,
            "one shared actor or one per pursuer"
        );
        let net_of = net_assignment(agents, actors.len());
        ActorPolicy {
            actors,
            net_of,
            obs_dim,
        }
    }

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

    /// Wraps actors with an explicit assignment: agent i uses `actors[net_of[i]]` (the
    /// two-sided game: the pursuers' set, then the evaders').
    pub fn with_assignment(actors: Vec<Mlp>, net_of: Vec<usize>, obs_dim: usize) -> Self {
        assert!(
            net_of.iter().all(|&s| s < actors.len()),
            "every agent has an actor"
        );
        ActorPolicy {
            actors,
            net_of,
            obs_dim,
        }
    }

    /// Number of pursuers the policy drives.
    pub fn agents(&self) -> usize {
        self.net_of.len()
    }

    /// Observation length per pursuer.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
}

impl Policy for ActorPolicy {
    fn act(&mut self, _state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        act_with(
            &self.actors,
            &self.net_of,
            self.obs_dim,
            obs,
            1,
            actions,
            &Device::Cpu,
        )
        .expect("actor shapes were checked against the checkpoint");
    }
}

/// Both teams of the two-sided game from the learner's sets, through the joint layout.
impl JointPolicy for ActorPolicy {
    fn act(&mut self, _state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        act_with(
            &self.actors,
            &self.net_of,
            self.obs_dim,
            obs,
            1,
            actions,
            &Device::Cpu,
        )
        .expect("actor shapes were checked against the checkpoint");
    }
}
