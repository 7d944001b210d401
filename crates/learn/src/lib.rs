//! `pursuit-learn`: MADDPG, M3DDPG, PSO-M3DDPG (docs/model.md §7), MAPPO (§7b) and the
//! two-sided learner (§9) for the agents of `pursuit-sim`, on candle and a hand-written CPU
//! MLP. Data flows config -> environment -> learner -> run folder: a [`Training`]
//! (`training.rs`) drives one learner (`learners/`) through the run every learner shares
//! (`run/`), which writes the logs and checkpoints that evaluation loads back.
//!
//! The parts, one folder each:
//! - `algorithms/`: the learners' arithmetic (the M3DDPG update, PPO, the particle swarm);
//! - `learners/`: each algorithm's training as the run drives it, one file per learner;
//! - `nets/`: networks, optimisers and the update backends (candle, the native CPU path);
//! - `data/`: the replay buffer, n-step returns, noise;
//! - `run/`: the run folder's state, the learner interface, checkpoints, trained actors as
//!   policies;
//! - `parts/`: what learners and applications share: behaviour cloning of a teacher, teams
//!   flown against each other (cross-play), evaluation;
//! - `apps/`: what drives trainings and trained runs: the critic check, benchmarks, exploit
//!   scoring, the league, the paper's reproduction, the report's evaluations.
//!
//! Each folder uses only those listed above it (`training.rs` sits between `learners/` and
//! `apps/`), so no two folders depend on each other.

#![deny(missing_docs)]

pub mod algorithms;
pub mod apps;
pub mod data;
pub mod error;
pub mod learners;
pub mod nets;
pub mod parts;
pub mod run;
pub mod training;

pub use error::{LearnError, Result};
pub use learners::Side;
pub use run::policy::ActorPolicy;
pub use run::run_policy::{Member, RunPolicy};
pub use training::{TrainSummary, Training};
