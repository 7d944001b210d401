//! The periodic evaluation every run takes (`train.eval_every`): the deterministic actors on
//! the same fixed episodes every time and in every run, and which score is the better one.

use crate::error::Result;
use crate::nets::network::Mlp;
use crate::run::policy::ActorPolicy;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{evaluate_parallel, EvalPlan, EvalStats};

/// Base of the episode seeds of the periodic evaluations: the same episodes every time and
/// in every run, apart from training seeds (derived from the run's seed) and from the seeds
/// `pursuit eval` uses.
pub const PERIODIC_EVAL_SEED: u64 = 0x5EED_E7A1_0000_0001;

/// The plan of the run's periodic evaluations.
pub(crate) fn periodic_plan(run: &RunConfig) -> EvalPlan {
    EvalPlan::new(run.train.eval_episodes, PERIODIC_EVAL_SEED).with_gamma(run.train.gamma)
}

/// The deterministic `actors` (one shared, or one per pursuer) on the run's fixed periodic
/// evaluation episodes against the run's evader manoeuvre.
pub(crate) fn periodic_eval(run: &RunConfig, actors: Vec<Mlp>) -> Result<EvalStats> {
    let scenario = &run.scenario;
    let (n, obs_dim) = (scenario.n_pursuers(), scenario.observation_dim());
    Ok(evaluate_parallel(
        scenario,
        scenario.evader_strategy.kind,
        || ActorPolicy::new(actors.clone(), n, obs_dim),
        periodic_plan(run),
    )?)
}

/// The better of two periodic-evaluation scores (capture rate, then mean return); `a` on a tie.
pub(crate) fn better_eval(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> Option<[f64; 2]> {
    match (a, b) {
        (Some(x), Some(y)) if y[0] > x[0] || (y[0] == x[0] && y[1] > x[1]) => Some(y),
        (None, y) => y,
        (x, _) => x,
    }
}

/// Whether a multiple of `every` episodes (0: none) lies after `at` and at or before `done`:
/// an event due every `every` episodes, last taken after `at`, is due again.
pub(crate) fn crossed(every: u64, done: u64, at: u64) -> bool {
    every > 0 && done / every > at / every
}

#[cfg(test)]
mod tests {
    use super::{better_eval, crossed};

    #[test]
    fn better_eval_compares_capture_then_return_and_keeps_the_first_on_ties() {
        let (a, b) = (Some([0.4, 10.0]), Some([0.4, 12.0]));
        assert_eq!(better_eval(a, b), b);
        assert_eq!(better_eval(b, a), b);
        assert_eq!(better_eval(Some([0.5, -99.0]), b), Some([0.5, -99.0]));
        assert_eq!(better_eval(a, a), a);
        assert_eq!(better_eval(None, a), a);
        assert_eq!(better_eval(a, None), a);
        assert_eq!(better_eval(None, None), None);
    }

    #[test]
    fn an_event_is_due_once_per_multiple_crossed() {
        assert!(crossed(10, 10, 9));
        assert!(crossed(10, 23, 8));
        assert!(!crossed(10, 19, 10));
        assert!(!crossed(0, 100, 0));
    }
}
