//! The interface every pursuer policy implements, learned or not: 2n normalised actions for
//! one environment from its observations or its read-only state. The baselines that
//! implement it are in `baselines/`; a run's trained actors in `pursuit-learn`.

use crate::config::ScenarioConfig;
use crate::state::StateView;

/// A pursuer policy that fills 2n normalised actions for one environment.
pub trait Policy {
    /// Writes (u_v, u_alpha) in [-1, 1] for every pursuer into `actions`, from the
    /// observations `obs` (n x obs_dim) or, for scripted baselines, the read-only `state` of
    /// the environment they come from (a `PursuitEnv`, or one env of a `VecEnv`).
    fn act(&mut self, state: &StateView<'_>, obs: &[f32], actions: &mut [f32]);

    /// Whether the policy can fly `scenario` in a time worth waiting for: a policy whose
    /// cost grows with the team sizes (the search) refuses, naming its budget, a scenario it
    /// could not finish, so that an evaluation fails at once instead of hanging. Every
    /// evaluation asks before its first episode.
    fn check_budget(&self, scenario: &ScenarioConfig) -> Result<(), String> {
        let _ = scenario;
        Ok(())
    }
}

/// A boxed policy flies as the policy inside it.
impl<P: Policy + ?Sized> Policy for Box<P> {
    fn act(&mut self, state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        (**self).act(state, obs, actions)
    }

    fn check_budget(&self, scenario: &ScenarioConfig) -> Result<(), String> {
        (**self).check_budget(scenario)
    }
}
