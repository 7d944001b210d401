//! `pursuit exploit`'s opponent and a league's best response: in a fresh run on a two-sided
//! config, one side is frozen while a fresh opponent learns against it by the run's algorithm
//! (MADDPG or M3DDPG with a centralised critic) with the config's other defaults. The frozen
//! side is either a two-sided run's trained actor, flown by the learner's own frozen set
//! without noise, or a mixture of trained actors (a league's meta-strategy, `run/mixture.rs`),
//! a member drawn per episode and environment. With a mixture, the frozen set's target actor
//! is the most probable member's, so the critic bootstraps the opponent's next action from
//! that member: an approximation for a mixed opponent (docs/design.md, "The league").
//! Periodic evaluations log the frozen side's game (against a mixture: each member's game on
//! the periodic episodes, weighted by its probability) as the opponent learns.
//!
//! Checkpoint layout: the off-policy learner's, plus `extra.frozen_side` (0 pursuers,
//! 1 evaders), by which a resume knows the run, and with a mixture `extra.opponents` (the
//! member run folders) and `extra.weights`.

use super::off_policy::{learner_from_checkpoint, OffPolicy};
use super::two_sided::{duel_evaluation, TwoSided};
use crate::algorithms::m3ddpg::M3ddpg;
use crate::error::{LearnError, Result};
use crate::parts::crossplay::{CrossPlay, EvaderSide, PursuerSide, TeamActors};
use crate::run::checkpoint::{self, CheckpointMeta, TensorMap, Which};
use crate::run::core::LearnerMeta;
use crate::run::core::RunCore;
use crate::run::evaluation::periodic_plan;
use crate::run::learner::{Evaluation, Learner, Pause};
use crate::run::mixture::Mixture;
use crate::run::policy::ActorPolicy;
use pursuit_runs::logging::EpisodeRow;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::derive_seed;
pub use pursuit_sim::Side;
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::{Path, PathBuf};

/// An opponent learning against a frozen side.
pub struct Exploit {
    inner: OffPolicy,
    side: Side,
    /// The members of a mixed frozen side and their probabilities.
    opponents: Option<(Vec<PathBuf>, Vec<f64>)>,
}

/// What the frozen side is.
pub enum Frozen<'a> {
    /// A two-sided run's trained learner: its `side` set.
    Run(&'a M3ddpg),
    /// A mixture of two-sided runs' `side` teams with these probabilities.
    Mixture(&'a [PathBuf], &'a [f64]),
}

/// The side an exploit run's checkpoint keeps frozen.
pub(crate) fn frozen_side(meta: &CheckpointMeta) -> Option<Side> {
    let index = meta.extra.get("frozen_side")?.as_u64()?;
    Side::from_index(index as usize)
}

/// The config (two-sided, trained for `episodes` rounds) and the trained learner of the
/// two-sided run `source`, for an exploit run against one of its sides.
pub(crate) fn exploit_source(source: &Path, episodes: u64) -> Result<(RunConfig, M3ddpg)> {
    let (tensors, meta, path) = checkpoint::load(source)?;
    let (mut run, _, trained) = learner_from_checkpoint(&tensors, &meta, &path)?;
    if !run.scenario.learned_evaders() {
        return Err(LearnError::checkpoint(
            &path,
            "exploit needs a two-sided run (evaders.policy = \"learned\")",
        ));
    }
    run.train.episodes = episodes;
    Ok((run, trained))
}

/// The mixture of `folders`' `side` teams, drawing with a stream of the run's seed at its
/// episode count (a resume draws anew).
fn load_mixture(core: &RunCore, folders: &[PathBuf], weights: &[f64], side: Side) -> Result<Mixture> {
    let mut members = Vec::with_capacity(folders.len());
    for dir in folders {
        members.push(ActorPolicy::team_from_run(dir, side.index(), Which::Last)?.0);
    }
    let seed = derive_seed(core.seed, u64::MAX - 3 - core.episodes_done);
    Ok(Mixture::new(members, weights.to_vec(), seed))
}

/// The most probable member (the newest among ties).
fn most_probable(weights: &[f64]) -> usize {
    let best = weights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    weights.iter().rposition(|&w| w == best).unwrap_or(0)
}

impl Exploit {
    /// The off-policy learner inside (the opponent's networks, with the frozen side's).
    pub fn off_policy(&self) -> &OffPolicy {
        &self.inner
    }

    /// A fresh opponent against `side`, frozen as `frozen` says; with `warm`, the learning
    /// side starts from that learner's networks of its side and their optimisers' state (a
    /// league's previous member) instead of fresh ones.
    pub(crate) fn against(
        core: &RunCore,
        init: &mut ChaCha8Rng,
        frozen: Frozen<'_>,
        side: Side,
        warm: Option<&M3ddpg>,
    ) -> Result<Self> {
        let mut inner = OffPolicy::fresh(core, init)?;
        let (frozen_actor, opponents) = match frozen {
            Frozen::Run(trained) => (trained.nets()[side.index()].actor.flatten()?, None),
            Frozen::Mixture(folders, weights) => {
                let k = most_probable(weights);
                let (team, _, _) = ActorPolicy::team_from_run(&folders[k], side.index(), Which::Last)?;
                let actor = team.actors_cloned().remove(0).flatten()?;
                (actor, Some((folders.to_vec(), weights.to_vec())))
            }
        };
        let nets = inner.learner_mut().nets_mut();
        let set = &mut nets[side.index()];
        set.actor.unflatten(&frozen_actor)?;
        set.target_actor.unflatten(&frozen_actor)?;
        if let Some(warm) = warm {
            let from = &warm.nets()[side.other().index()];
            let to = &mut nets[side.other().index()];
            for (a, b) in [
                (&from.actor, &to.actor),
                (&from.target_actor, &to.target_actor),
                (&from.critic, &to.critic),
                (&from.target_critic, &to.target_critic),
            ] {
                b.unflatten(&a.flatten()?)?;
            }
            if let (Some(a), Some(b)) = (&from.critic2, &to.critic2) {
                b.unflatten(&a.flatten()?)?;
            }
            if let (Some(a), Some(b)) = (&from.target_critic2, &to.target_critic2) {
                b.unflatten(&a.flatten()?)?;
            }
            // The optimisers' moments too: fresh ones would take full learning-rate steps on
            // every weight at once and undo the member's training in its first updates.
            to.actor_opt = from.actor_opt.clone();
            to.critic_opt = from.critic_opt.clone();
            if let (Some(a), Some(b)) = (&from.critic2_opt, &mut to.critic2_opt) {
                *b = a.clone();
            }
        }
        Self::frozen(core, inner, side, opponents)
    }

    /// `inner` with `side` frozen, flown by the mixture of `opponents` when given.
    fn frozen(
        core: &RunCore,
        mut inner: OffPolicy,
        side: Side,
        opponents: Option<(Vec<PathBuf>, Vec<f64>)>,
    ) -> Result<Self> {
        let mixture = match &opponents {
            Some((folders, weights)) => Some(load_mixture(core, folders, weights, side)?),
            None => None,
        };
        inner.freeze(side, mixture);
        Ok(Exploit {
            inner,
            side,
            opponents,
        })
    }
}

/// The opponents recorded in a checkpoint's `extra`.
fn recorded_opponents(meta: &CheckpointMeta, path: &Path) -> Result<Option<(Vec<PathBuf>, Vec<f64>)>> {
    let Some(folders) = meta.extra.get("opponents") else {
        return Ok(None);
    };
    let bad = || LearnError::checkpoint(path, "its extra.opponents and extra.weights do not match");
    let folders: Vec<PathBuf> = serde_json::from_value(folders.clone()).map_err(|_| bad())?;
    let weights: Vec<f64> =
        serde_json::from_value(meta.extra.get("weights").cloned().ok_or_else(bad)?).map_err(|_| bad())?;
    if folders.len() != weights.len() || folders.is_empty() {
        return Err(bad());
    }
    Ok(Some((folders, weights)))
}

impl Learner for Exploit {
    fn check(run: &RunConfig) -> Result<()> {
        <TwoSided as Learner>::check(run)
    }

    fn fresh(_: &RunCore, _: &mut ChaCha8Rng) -> Result<Self> {
        Err(LearnError::config(
            "--algo",
            "exploit",
            "an exploit run starts from a two-sided run: `pursuit exploit --run DIR --side S`",
        ))
    }

    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self> {
        let side =
            frozen_side(meta).ok_or_else(|| LearnError::checkpoint(path, "it records no frozen side"))?;
        let opponents = recorded_opponents(meta, path)?;
        let inner = OffPolicy::resume(core, tensors, meta, path)?;
        Self::frozen(core, inner, side, opponents)
    }

    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        self.inner.advance(core, on_episode)
    }

    fn evaluate(&self, core: &RunCore) -> Result<Evaluation> {
        let Some(mixture) = self.inner.frozen_mixture() else {
            return duel_evaluation(core, &self.inner);
        };
        // Each member's game on the periodic episodes, weighted by its probability.
        let scenario = &core.run.scenario;
        let learner = self.inner.learner();
        let (n, width, od) = (
            scenario.n_pursuers(),
            scenario.joint_observation_dim(),
            scenario.observation_dim(),
        );
        let learning = self.side.other();
        let agents = |side: Side| match side {
            Side::Pursuers => scenario.n_pursuers(),
            Side::Evaders => scenario.n_evaders(),
        };
        let mut total = Evaluation {
            episodes: 0,
            capture_rate: 0.0,
            success_rate: 0.0,
            mean_return: 0.0,
            may_be_best: false,
        };
        // The members already loaded for training, copied, not read from their folders again.
        let members = mixture.members().iter().zip(mixture.weights());
        for (member, &w) in members.filter(|(_, &w)| w > 0.0) {
            let member = ActorPolicy::new(member.actors_cloned(), member.agents(), member.obs_dim());
            let own = ActorPolicy::new(
                vec![learner.nets()[learning.index()].actor.deep_clone()?],
                agents(learning),
                learner.obs_dim(),
            );
            let (pursuers, evaders) = match self.side {
                Side::Pursuers => (member, own),
                Side::Evaders => (own, member),
            };
            let mut play = CrossPlay::new(
                PursuerSide::Learned(TeamActors::Run(pursuers)),
                EvaderSide::Learned(TeamActors::Run(evaders)),
                n,
                width,
                od,
            );
            let stats = pursuit_sim::evaluate_duel(scenario, &mut play, periodic_plan(&core.run))?;
            total.episodes += stats.episodes as u64;
            total.capture_rate += w * stats.caught_rate;
            total.success_rate += w * stats.success_rate;
            total.mean_return += w * stats.pursuer_mean_return * n as f64;
        }
        Ok(total)
    }

    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta> {
        let mut meta = self.inner.save(tensors)?;
        meta.extra = match &self.opponents {
            None => serde_json::json!({ "frozen_side": self.side.index() }),
            Some((folders, weights)) => serde_json::json!({
                "frozen_side": self.side.index(),
                "opponents": folders,
                "weights": weights,
            }),
        };
        Ok(meta)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
