//! Trained actors as a `pursuit-sim` policy: deterministic mu_i(o_i), no noise, loaded from
//! a run folder's checkpoint for evaluation.

use crate::algorithms::m3ddpg::act_with;
use crate::error::{LearnError, Result};
use crate::nets::network::{Mlp, OutputActivation};
use crate::run::checkpoint::{self, CheckpointMeta, Which};
use candle_core::Device;
use pursuit_runs::run_config::RunConfig;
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

    /// Copies of the distinct actors.
    pub fn actors_cloned(&self) -> Vec<Mlp> {
        self.actors
            .iter()
            .map(|a| a.deep_clone().expect("a CPU network copies"))
            .collect()
    }

    /// Whether one actor serves every pursuer (then it flies any team size).
    pub fn shared(&self) -> bool {
        self.actors.len() == 1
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

impl Policy for ActorPolicy {
    fn act(&mut self, _state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        let agents = self.net_of.len();
        let given = obs.len() / agents.max(1);
        if given < self.obs_dim {
            // A two-sided run's actor reads zero-padded rows (the joint layout's width); the
            // one-sided game's pursuer rows are shorter.
            let mut padded = vec![0.0; agents * self.obs_dim];
            for (row, o) in padded.chunks_exact_mut(self.obs_dim).zip(obs.chunks_exact(given)) {
                row[..given].copy_from_slice(o);
            }
            return self.act_rows(&padded, actions);
        }
        self.act_rows(obs, actions);
    }
}

impl ActorPolicy {
    /// The actions of every agent's row of `obs` (agents x obs_dim, already the actors' width).
    pub(crate) fn act_rows(&self, obs: &[f32], actions: &mut [f32]) {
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
        self.act_rows(obs, actions);
    }
}
