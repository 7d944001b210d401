//! Policies without learning and their registry, what `--policy` and Python's `policy=`
//! choose: uniform random actions (`random.rs`), two scripted interceptors
//! (`interceptor.rs`), the planner (`planner.rs`) and the searching planner (`search.rs`, with
//! its belief over the evaders' manoeuvres in `belief.rs`, and its first candidate alone, the
//! belief planner). They sit above the steering functions
//! (`steering.rs`) and the [`Policy`] interface (`policy.rs`).

mod belief;
mod flee;
mod interceptor;
mod planner;
mod random;
mod search;

pub use flee::{FleeEvaders, WALL_RANGE};
pub use interceptor::{ExitAwareInterceptor, ScriptedInterceptor};
pub use planner::Planner;
pub use random::RandomPolicy;
pub use search::{Search, SearchBudget};

use crate::policy::Policy;
use crate::seed::derive_seed;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The policies without learning, by name: what `--policy` and Python's `policy=` choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Baseline {
    /// Uniform random actions ([`RandomPolicy`]).
    Random,
    /// Lead pursuit of the allocated evader ([`ScriptedInterceptor`]).
    Scripted,
    /// Lead pursuit of the evader about to leave first ([`ExitAwareInterceptor`]).
    ScriptedExitAware,
    /// The earliest reachable interceptions, assigned to catch the most evaders
    /// ([`Planner`]).
    Planner,
    /// The planner's assignment on the paths believed from the evaders' tracks, no
    /// rollouts ([`Search::belief_planner`]).
    BeliefPlanner,
    /// The planner's interceptions chosen by simulating the game forward under a belief
    /// over the evaders' manoeuvres ([`Search`]).
    Search,
    /// The search told every evader's hidden manoeuvre: a reference, not a policy the
    /// pursuers could fly ([`Search::oracle`]).
    SearchOracle,
}

/// The scripted evaders of the two-sided game, by name: what a cross-play column or
/// `eval --evaders` names instead of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EvaderBaseline {
    /// Flee the pursuers, keep off the walls ([`FleeEvaders`]).
    Flee,
}

impl EvaderBaseline {
    /// Every evader baseline, in the order tables list them.
    pub const ALL: [EvaderBaseline; 1] = [EvaderBaseline::Flee];

    /// `flee`.
    pub fn name(self) -> &'static str {
        match self {
            EvaderBaseline::Flee => "flee",
        }
    }

    /// The evader baseline called `name`, if there is one.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// Index of the random policy's own stream among the seeds derived from a command's seed,
/// kept apart from the episode seeds 0, 1, 2, ...
const RANDOM_POLICY_STREAM: u64 = u64::MAX;

/// Index of the search's own stream, apart from the episode seeds and the random policy's.
const SEARCH_STREAM: u64 = u64::MAX - 1;

impl Baseline {
    /// Every baseline, in the order tables list them.
    pub const ALL: [Baseline; 7] = [
        Baseline::Random,
        Baseline::Scripted,
        Baseline::ScriptedExitAware,
        Baseline::Planner,
        Baseline::BeliefPlanner,
        Baseline::Search,
        Baseline::SearchOracle,
    ];

    /// `random`, `scripted`, `scripted-exit-aware`, `planner`, `belief-planner`, `search` or
    /// `search-oracle`.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Random => "random",
            Baseline::Scripted => "scripted",
            Baseline::ScriptedExitAware => "scripted-exit-aware",
            Baseline::Planner => "planner",
            Baseline::BeliefPlanner => "belief-planner",
            Baseline::Search => "search",
            Baseline::SearchOracle => "search-oracle",
        }
    }

    /// The baseline called `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Baseline::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The scripted policies worth cloning or learning from: all but random.
    pub const TEACHERS: [Baseline; 5] = [
        Baseline::Scripted,
        Baseline::ScriptedExitAware,
        Baseline::Planner,
        Baseline::BeliefPlanner,
        Baseline::Search,
    ];

    /// The policy; the random one and the search draw from streams derived from `seed` (an
    /// evaluation's seed), apart from the episode seeds derived from it.
    pub fn policy(self, seed: u64) -> Box<dyn Policy + Send> {
        match self {
            Baseline::Random => Box::new(RandomPolicy::new(ChaCha8Rng::seed_from_u64(derive_seed(
                seed,
                RANDOM_POLICY_STREAM,
            )))),
            Baseline::Scripted => Box::new(ScriptedInterceptor),
            Baseline::ScriptedExitAware => Box::new(ExitAwareInterceptor),
            Baseline::Planner => Box::new(Planner),
            Baseline::BeliefPlanner => Box::new(Search::belief_planner()),
            Baseline::Search => Box::new(Search::new(derive_seed(seed, SEARCH_STREAM))),
            Baseline::SearchOracle => Box::new(Search::oracle(derive_seed(seed, SEARCH_STREAM))),
        }
    }
}

impl std::str::FromStr for Baseline {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Baseline::parse(s).ok_or_else(|| {
            format!("unknown policy `{s}`: expected random, scripted, scripted-exit-aware, planner, belief-planner, search or search-oracle")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Baseline;
    use crate::StrategyChoice;

    #[test]
    fn names_parse_back_and_unknown_ones_are_named() {
        for b in Baseline::ALL {
            assert_eq!(b.name().parse::<Baseline>(), Ok(b));
        }
        assert!(!Baseline::TEACHERS.contains(&Baseline::Random));
        assert!("greedy".parse::<Baseline>().unwrap_err().contains("`greedy`"));
        for s in StrategyChoice::ALL {
            assert_eq!(s.name().parse::<StrategyChoice>(), Ok(s));
        }
        assert!("zigzag"
            .parse::<StrategyChoice>()
            .unwrap_err()
            .contains("`zigzag`"));
    }
}
