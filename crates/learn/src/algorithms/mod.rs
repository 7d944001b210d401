//! The learners' arithmetic, apart from how a run drives them (`learners/`): the MADDPG and
//! M3DDPG update (MADDPG is M3DDPG with every MAAL step size 0), PPO with GAE for MAPPO, and
//! PSO-M3DDPG's particle swarm, and the Nash equilibrium of a league's meta-game.

pub mod m3ddpg;
pub mod mappo;
pub mod meta_game;
pub mod swarm;
