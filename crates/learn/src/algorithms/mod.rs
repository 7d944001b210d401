//! The learners' arithmetic, apart from how a run drives them (`learners/`): the MADDPG and
//! M3DDPG update (MADDPG is M3DDPG with every MAAL step size 0), PPO with GAE for MAPPO, and
//! PSO-M3DDPG's particle swarm, the Nash equilibrium of a league's meta-game, and trained
//! actors flown as a policy.

pub mod actor_policy;
pub mod m3ddpg;
pub mod mappo;
pub mod meta_game;
pub mod swarm;
