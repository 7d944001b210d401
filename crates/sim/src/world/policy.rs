//! The interface every pursuer policy implements, learned or not: 2n normalised actions for
//! one environment from its observations or its read-only state. The baselines that
//! implement it are in `baselines/`; a run's trained actors in `pursuit-learn`.

use crate::state::StateView;

/// A pursuer policy that fills 2n normalised actions for one environment.
pub trait Policy {
    /// Writes (u_v, u_alpha) in [-1, 1] for every pursuer into `actions`, from the
    /// observations `obs` (n x obs_dim) or, for scripted baselines, the read-only `state` of
    /// the environment they come from (a `PursuitEnv`, or one env of a `VecEnv`).
    fn act(&mut self, state: &StateView<'_>, obs: &[f32], actions: &mut [f32]);
}

/// A boxed policy flies as the policy inside it.
impl<P: Policy + ?Sized> Policy for Box<P> {
    fn act(&mut self, state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        (**self).act(state, obs, actions)
    }
}
