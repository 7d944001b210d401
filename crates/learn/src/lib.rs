//! `pursuit-learn`: MADDPG, M3DDPG, PSO-M3DDPG (docs/model.md §7) and MAPPO for the pursuers of
//! `pursuit-sim`, on candle and a hand-written CPU MLP. Data flows config -> environment -> learner -> run folder: the trainer collects
//! transitions from a `VecEnv` into a replay buffer, updates the learner, and writes logs and
//! checkpoints; evaluation loads the actors back.

#![deny(missing_docs)]

pub mod adam;
pub mod backend;
pub mod behaviour_clone;
pub mod bench;
pub mod candle_update;
pub mod checkpoint;
pub mod cpu_mlp;
pub mod crossplay;
pub mod device;
pub mod error;
pub mod m3ddpg;
pub mod maddpg;
pub mod mappo;
pub mod mappo_trainer;
pub mod native_update;
pub mod network;
pub mod noise;
pub mod nstep;
pub mod policy;
pub mod pso_m3ddpg;
pub mod replay;
pub mod reproduce;
pub mod run_policy;
pub mod run_report;
pub mod swarm;
mod train_loop;
pub mod trainer;
pub mod training;
pub mod value_check;

// The run folder's formats live in `pursuit-runs` (no ML dependency, shared with the figures);
// re-exported here under their old paths.
pub use config::{Algorithm, MappoConfig, PsoConfig, TrainConfig};
pub use error::{LearnError, Result};
pub use m3ddpg::{M3ddpg, UpdateStats};
pub use policy::ActorPolicy;
pub use pursuit_runs::{config, eval_file, identity, logging, run_config};
pub use run_config::RunConfig;
pub use run_policy::{Member, RunPolicy};
pub use trainer::{TrainSummary, Trainer};
pub use training::Training;
