//! The learners: each file is one algorithm's training as the run drives it (the
//! [`Learner`] trait of `run/learner.rs`): how it collects, learns, evaluates itself and lays
//! its state out in a checkpoint. The algorithms' arithmetic lives in `algorithms/`.
//!
//! Adding a learner: a file here that implements `Learner`, and its line in [`kind`].

mod exploit;
mod mappo;
mod off_policy;
mod pso_m3ddpg;
mod two_sided;

pub use exploit::{exploit, Side};
pub use mappo::MappoLearner;
pub use off_policy::{learner_from_checkpoint, transition_layout, OffPolicy};
pub use pso_m3ddpg::PsoM3ddpg;
pub use two_sided::TwoSided;

use crate::error::Result;
use crate::run::checkpoint::{CheckpointMeta, TensorMap};
use crate::run::learner::Learner;
use crate::run::training::RunCore;
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Builds the learner a checkpoint holds.
type ResumeFn = fn(&RunCore, &TensorMap, &CheckpointMeta, &Path) -> Result<Box<dyn Learner>>;

/// How to check, build and resume one learner type.
pub(crate) struct LearnerKind {
    /// Refuses a config the learner cannot train, before anything is written.
    pub check: fn(&RunConfig) -> Result<()>,
    /// A fresh learner.
    pub fresh: fn(&RunCore, &mut ChaCha8Rng) -> Result<Box<dyn Learner>>,
    /// The learner a checkpoint holds.
    pub resume: ResumeFn,
}

impl LearnerKind {
    fn of<L: Learner>() -> Self {
        LearnerKind {
            check: L::check,
            fresh: |core, init| Ok(Box::new(L::fresh(core, init)?)),
            resume: |core, tensors, meta, path| Ok(Box::new(L::resume(core, tensors, meta, path)?)),
        }
    }
}

/// The learner that trains `algorithm` on `run` (`exploit`: an exploit run's opponent): the
/// one place learners are named.
pub(crate) fn kind(algorithm: Algorithm, run: &RunConfig, exploit: bool) -> LearnerKind {
    let two_sided = run.scenario.learned_evaders();
    match algorithm {
        Algorithm::Maddpg | Algorithm::M3ddpg if exploit => LearnerKind::of::<exploit::Exploit>(),
        Algorithm::Maddpg | Algorithm::M3ddpg if two_sided => LearnerKind::of::<TwoSided>(),
        Algorithm::Maddpg | Algorithm::M3ddpg => LearnerKind::of::<OffPolicy>(),
        Algorithm::PsoM3ddpg => LearnerKind::of::<PsoM3ddpg>(),
        Algorithm::Mappo => LearnerKind::of::<MappoLearner>(),
    }
}

/// Whether a checkpoint was written by an exploit run (it records the frozen side).
pub(crate) fn is_exploit(meta: &CheckpointMeta) -> bool {
    exploit::frozen_side(meta).is_some()
}
