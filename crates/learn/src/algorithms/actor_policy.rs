//! Trained actors as a `pursuit-sim` policy: deterministic mu_i(o_i), no noise, each agent
//! flown by its network set's actor (one shared by all, or one each). `run/policy.rs` loads
//! them from a run folder's checkpoint.

use crate::algorithms::m3ddpg::act_with;
use crate::nets::network::Mlp;
use candle_core::Device;
use pursuit_sim::{JointPolicy, Policy, StateView};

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
