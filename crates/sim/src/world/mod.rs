//! The world: the scenario's config, the UAVs' dynamics (eq. 2), the environment and its
//! batched form, what each UAV observes and earns, the task allocation, the spatial index,
//! and the episode loop and benchmark over them.

pub mod allocation;
pub mod bench;
pub mod config;
pub mod dynamics;
pub mod env;
pub mod episode;
pub mod geometry;
pub mod observation;
pub mod policy;
pub mod reward;
pub mod seed;
pub mod side;
pub mod spatial;
pub mod state;
pub mod step_pool;
pub mod vec_env;
