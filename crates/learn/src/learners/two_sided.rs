//! The two-sided game's learner (docs/model.md §9, §7b eq. M11): MADDPG or M3DDPG over the joint layout of
//! n pursuers and m learned evaders, one shared network set per side, collected as
//! `off_policy.rs` collects. Its periodic evaluation plays both learned teams against each
//! other and logs the pursuers' caught rate (captured or by the wall) as `capture_rate` and
//! their global return as `mean_return`; it never becomes `checkpoint/best`, since a score
//! that one team gains the other loses picks no best of both. Same checkpoint layout as
//! `off_policy.rs`.

use super::off_policy::{check_buffer_memory, OffPolicy};
use crate::error::{LearnError, Result};
use crate::run::checkpoint::{CheckpointMeta, TensorMap};
use crate::run::core::LearnerMeta;
use crate::run::core::RunCore;
use crate::run::evaluation::periodic_plan;
use crate::run::learner::{Evaluation, Learner, Pause};
use crate::run::policy::ActorPolicy;
use pursuit_runs::config::ActorInit;
use pursuit_runs::logging::EpisodeRow;
use pursuit_runs::run_config::RunConfig;
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::Path;

/// Both teams learning in one run.
pub struct TwoSided {
    pub(crate) inner: OffPolicy,
}

impl TwoSided {
    /// The off-policy learner of both sides.
    pub fn off_policy(&self) -> &OffPolicy {
        &self.inner
    }
}

/// Refuses what the two-sided game does not have: an actor cloned from a scripted pursuer
/// policy, and separate networks (each side shares one set).
pub(crate) fn check_two_sided(run: &RunConfig) -> Result<()> {
    if run.train.actor_init != ActorInit::Random {
        return Err(LearnError::config(
            "train.actor_init",
            format!("{:?}", run.train.actor_init),
            "the two-sided game starts both sides from random actors (\"random\")",
        ));
    }
    if !run.train.share_networks {
        return Err(LearnError::config(
            "train.share_networks",
            false,
            "the two-sided game shares one network set per side (true)",
        ));
    }
    Ok(())
}

/// The refusal of a learner that trains the pursuers against scripted evaders only.
pub(crate) fn refuse_two_sided(run: &RunConfig, algorithm: &str) -> Result<()> {
    if run.scenario.learned_evaders() {
        return Err(LearnError::config(
            "--algo",
            algorithm,
            "the two-sided game (evaders.policy = \"learned\") trains with maddpg or m3ddpg",
        ));
    }
    Ok(())
}

/// Both learned teams against each other on the run's fixed evaluation episodes.
pub(crate) fn duel_evaluation(core: &RunCore, learner: &OffPolicy) -> Result<Evaluation> {
    let scenario = &core.run.scenario;
    let m3ddpg = learner.learner();
    let mut policy =
        ActorPolicy::with_assignment(m3ddpg.actors(), m3ddpg.net_of().to_vec(), m3ddpg.obs_dim());
    let stats = pursuit_sim::evaluate_duel(scenario, &mut policy, periodic_plan(&core.run))?;
    Ok(Evaluation {
        episodes: stats.episodes as u64,
        capture_rate: stats.caught_rate,
        success_rate: stats.success_rate,
        mean_return: stats.pursuer_mean_return * scenario.n_pursuers() as f64,
        may_be_best: false,
    })
}

impl Learner for TwoSided {
    fn check(run: &RunConfig) -> Result<()> {
        check_buffer_memory(run)?;
        check_two_sided(run)
    }

    fn fresh(core: &RunCore, init: &mut ChaCha8Rng) -> Result<Self> {
        Ok(TwoSided {
            inner: OffPolicy::fresh(core, init)?,
        })
    }

    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self> {
        Ok(TwoSided {
            inner: OffPolicy::resume(core, tensors, meta, path)?,
        })
    }

    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        self.inner.advance(core, on_episode)
    }

    fn evaluate(&self, core: &RunCore) -> Result<Evaluation> {
        duel_evaluation(core, &self.inner)
    }

    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta> {
        self.inner.save(tensors)
    }

    fn to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.inner.to_device(device)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
