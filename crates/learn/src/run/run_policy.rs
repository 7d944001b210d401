//! A run folder's trained pursuers as a policy for the toolkit's one evaluation
//! (`pursuit_sim::evaluate`): which actors (the learner's, or a PSO-M3DDPG swarm's best
//! member), from which checkpoint (the best periodic evaluation, or the last), and on which
//! scenario (the run's own, or another with the same team sizes).

use crate::error::{LearnError, Result};
use crate::run::checkpoint::{self, CheckpointMeta, Which};
use crate::run::policy::ActorPolicy;
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::ScenarioConfig;
use std::path::Path;

/// Whose actors a run's policy flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Member {
    /// The learner's (every algorithm).
    Learner,
    /// The swarm's global best member (PSO-M3DDPG runs; kept in the last checkpoint only).
    SwarmBest,
}

impl Member {
    /// Both, in the order the command line lists them.
    pub const ALL: [Member; 2] = [Member::Learner, Member::SwarmBest];

    /// `learner` or `best` (the swarm's best).
    pub fn name(self) -> &'static str {
        match self {
            Member::Learner => "learner",
            Member::SwarmBest => "best",
        }
    }
}

impl std::str::FromStr for Member {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Member::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown member `{s}`: expected learner or best"))
    }
}

/// The trained pursuers of one run folder.
pub struct RunPolicy {
    /// The deterministic actors.
    pub policy: ActorPolicy,
    /// The run's resolved config.
    pub run: RunConfig,
    /// The checkpoint's metadata.
    pub meta: CheckpointMeta,
    /// The checkpoint read.
    pub which: Which,
}

impl RunPolicy {
    /// Loads `member`'s actors from the run in `dir`; `which` picks the checkpoint, `None`
    /// the best when the run has one, else the last. A swarm member needs a PSO-M3DDPG run
    /// and reads its last checkpoint.
    pub fn load(dir: &Path, member: Member, which: Option<Which>) -> Result<Self> {
        let which = match (member, which) {
            (Member::SwarmBest, _) => Which::Last,
            (Member::Learner, Some(which)) => which,
            (Member::Learner, None) => checkpoint::default_which(dir),
        };
        let prefix = match member {
            Member::Learner => "learner",
            Member::SwarmBest => "swarm.best",
        };
        if member == Member::SwarmBest {
            // Say what is wrong before looking for tensors that only a swarm has.
            let (meta, _) = checkpoint::read_meta(dir, which)?;
            if Algorithm::parse(&meta.algorithm) != Some(Algorithm::PsoM3ddpg) {
                return Err(LearnError::checkpoint(
                    dir,
                    format!(
                        "the swarm's best member (--member best) needs a PSO-M3DDPG run; this is a {} run",
                        meta.algorithm
                    ),
                ));
            }
        }
        let (policy, run, meta) = ActorPolicy::from_run(dir, prefix, which)?;
        Ok(RunPolicy {
            policy,
            run,
            meta,
            which,
        })
    }

    /// The scenario to evaluate on: the run's own, or `other` when the actors fit it: the
    /// run's numbers of pursuers and evaders, or, for one actor shared by every pursuer, any
    /// team size whose observation has the actor's input width (the fixed-size observation,
    /// docs/model.md §5), the policy then driving `other`'s pursuers. `name` says what
    /// `other` is in the error.
    pub fn scenario(&mut self, other: Option<(&ScenarioConfig, &str)>) -> Result<ScenarioConfig> {
        let own = &self.run.scenario;
        let Some((scenario, name)) = other else {
            return Ok(own.clone());
        };
        let (n, m) = (scenario.n_pursuers(), scenario.n_evaders());
        if (n, m) == (own.n_pursuers(), own.n_evaders()) {
            return Ok(scenario.clone());
        }
        let shared = self.policy.shared();
        if shared && scenario.observation_dim() == self.policy.obs_dim() && !own.learned_evaders() {
            self.policy = ActorPolicy::new(self.policy.actors_cloned(), n, self.policy.obs_dim());
            return Ok(scenario.clone());
        }
        let why = if own.learned_evaders() {
            // Its actor reads the joint layout's padded rows of its own team sizes.
            "the run trained both teams (evaders.policy = \"learned\"), and a two-sided run's pursuers fly only its own team sizes".to_string()
        } else if shared {
            format!(
                "its observation has {} numbers and the run's actor reads {} (give both the same observation.evader_slots and encoding)",
                scenario.observation_dim(),
                self.policy.obs_dim()
            )
        } else {
            "the run has one actor per pursuer (train with share_networks = true to fly other team sizes)"
                .to_string()
        };
        Err(LearnError::Mismatch(format!(
            "{name} has {n} pursuers and {m} evaders; the run was trained with {} and {}, and {why}",
            own.n_pursuers(),
            own.n_evaders()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::{Member, Which};

    #[test]
    fn checkpoint_and_member_names_parse_back() {
        for which in Which::ALL {
            assert_eq!(which.name().parse::<Which>(), Ok(which));
        }
        for member in Member::ALL {
            assert_eq!(member.name().parse::<Member>(), Ok(member));
        }
        assert!("first".parse::<Which>().unwrap_err().contains("`first`"));
        assert!("worst".parse::<Member>().unwrap_err().contains("`worst`"));
    }
}
