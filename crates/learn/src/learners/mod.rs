//! The learners: each file is one algorithm's training as the run drives it (the
//! [`Learner`] trait of `run/learner.rs`): how it collects, learns, evaluates itself and lays
//! its state out in a checkpoint. The algorithms' arithmetic lives in `algorithms/`.
//!
//! Adding a learner: a file here that implements `Learner`, and its line in `training.rs`'s
//! `kind`, the one place learners are named.

mod best_response;
mod off_policy;
mod on_policy;
mod pso_m3ddpg;
mod two_sided;

pub(crate) use best_response::exploit_source;
pub use best_response::{Exploit, Frozen};
pub use off_policy::{learner_from_checkpoint, transition_layout, OffPolicy};
pub use on_policy::MappoLearner;
pub use pso_m3ddpg::PsoM3ddpg;
pub use pursuit_sim::Side;
pub use two_sided::TwoSided;

use crate::run::checkpoint::CheckpointMeta;

/// Whether a checkpoint was written by an exploit run (it records the frozen side).
pub(crate) fn is_exploit(meta: &CheckpointMeta) -> bool {
    best_response::frozen_side(meta).is_some()
}
