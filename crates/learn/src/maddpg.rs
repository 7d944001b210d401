//! MADDPG (Lowe et al., NeurIPS 2017; docs/model.md §7, eqs. 20-24): decentralised actors, centralised
//! critics, target networks and a replay buffer. In code it is the M3DDPG learner of
//! `m3ddpg.rs` with every MAAL step size alpha = 0, so both share one tested update.

use crate::config::{Algorithm, TrainConfig};
use crate::error::Result;
use crate::m3ddpg::M3ddpg;
use rand_chacha::ChaCha8Rng;

/// A MADDPG learner: critic targets and actor objectives use the unperturbed actions.
pub fn maddpg(sides: &[usize], obs_dim: usize, cfg: &TrainConfig, rng: &mut ChaCha8Rng) -> Result<M3ddpg> {
    M3ddpg::new(Algorithm::Maddpg, sides, obs_dim, cfg, rng)
}
