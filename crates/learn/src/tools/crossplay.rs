//! Cross-play in the two-sided game (docs/model.md §9): any pursuer side (a run's trained
//! pursuers, or a baseline such as the scripted interceptor) against any run's trained
//! evaders, as one `pursuit_sim::JointPolicy` for `pursuit_sim::evaluate_duel`.

use crate::run::policy::ActorPolicy;
use pursuit_sim::{JointPolicy, Policy, StateView};

/// Who flies the pursuers in a cross-play pairing.
pub enum PursuerSide {
    /// A run's trained pursuers (they read the joint layout's rows).
    Learned(ActorPolicy),
    /// A baseline (it reads the pursuers' own observations, without the padding).
    Baseline(Box<dyn Policy>),
}

/// A pursuer side and a trained evader side moving one two-sided episode.
pub struct CrossPlay {
    pursuers: PursuerSide,
    evaders: ActorPolicy,
    /// Pursuers n.
    n: usize,
    /// Joint-layout row width.
    width: usize,
    /// The pursuers' own observation length (unpadded).
    pursuer_obs_dim: usize,
    /// Reused: the baseline's unpadded observations.
    own: Vec<f32>,
}

impl CrossPlay {
    /// `pursuers` against `evaders` in a scenario of n pursuers whose joint rows are
    /// `width` wide and whose pursuer observations are `pursuer_obs_dim` long.
    pub fn new(
        pursuers: PursuerSide,
        evaders: ActorPolicy,
        n: usize,
        width: usize,
        pursuer_obs_dim: usize,
    ) -> Self {
        CrossPlay {
            pursuers,
            evaders,
            n,
            width,
            pursuer_obs_dim,
            own: Vec::with_capacity(n * pursuer_obs_dim),
        }
    }
}

impl JointPolicy for CrossPlay {
    fn act(&mut self, view: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        let (n, width) = (self.n, self.width);
        let (pursuer_rows, evader_rows) = obs.split_at(n * width);
        let (pursuer_actions, evader_actions) = actions.split_at_mut(2 * n);
        match &mut self.pursuers {
            PursuerSide::Learned(actors) => Policy::act(actors, view, pursuer_rows, pursuer_actions),
            PursuerSide::Baseline(policy) => {
                self.own.clear();
                for row in pursuer_rows.chunks_exact(width) {
                    self.own.extend_from_slice(&row[..self.pursuer_obs_dim]);
                }
                policy.act(view, &self.own, pursuer_actions);
            }
        }
        Policy::act(&mut self.evaders, view, evader_rows, evader_actions);
    }
}
