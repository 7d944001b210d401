//! The random baseline: uniform actions in [-1, 1], the floor every table starts from.

use crate::policy::Policy;
use crate::state::StateView;
use rand::Rng;

/// Uniform random actions in [-1, 1].
pub struct RandomPolicy<R: Rng> {
    rng: R,
}

impl<R: Rng> RandomPolicy<R> {
    /// A random policy drawing from `rng`.
    pub fn new(rng: R) -> Self {
        RandomPolicy { rng }
    }
}

impl<R: Rng> Policy for RandomPolicy<R> {
    fn act(&mut self, _state: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        for a in actions.iter_mut() {
            *a = self.rng.random_range(-1.0..=1.0);
        }
    }
}
