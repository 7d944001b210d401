//! Policies without learning: uniform random actions and two scripted interceptors.
//!
//! The scripted interceptors read the true state (they are baselines, not observers): each
//! pursuer flies at full speed toward the predicted interception point of its evader (lead
//! pursuit), clamped inside the field; near an edge it turns back in before it leaves.
//! `ScriptedInterceptor` chases its allocated evader and, once that one is captured, the
//! nearest evader still in the game. `ExitAwareInterceptor` chases, among the evaders it can
//! still intercept inside the field, the one that would leave the field first: one exit ends
//! the episode, so the evader about to leave is the one worth catching.

use crate::dynamics::wrap_angle;
use crate::geometry::{heading_out_soon, interception_point};
use crate::seed::derive_seed;
use crate::state::StateView;
use crate::targets::{allocated_target, exit_aware_target};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
    /// ([`Planner`](crate::planner::Planner)).
    Planner,
}

/// Index of the random policy's own stream among the seeds derived from a command's seed,
/// kept apart from the episode seeds 0, 1, 2, ...
const RANDOM_POLICY_STREAM: u64 = u64::MAX;

impl Baseline {
    /// Every baseline, in the order tables list them.
    pub const ALL: [Baseline; 4] = [
        Baseline::Random,
        Baseline::Scripted,
        Baseline::ScriptedExitAware,
        Baseline::Planner,
    ];

    /// `random`, `scripted`, `scripted-exit-aware` or `planner`.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Random => "random",
            Baseline::Scripted => "scripted",
            Baseline::ScriptedExitAware => "scripted-exit-aware",
            Baseline::Planner => "planner",
        }
    }

    /// The baseline called `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Baseline::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The policy; a random one draws from a stream derived from `seed` (an evaluation's
    /// seed), apart from the episode seeds derived from it.
    pub fn policy(self, seed: u64) -> Box<dyn Policy + Send> {
        match self {
            Baseline::Random => Box::new(RandomPolicy::new(ChaCha8Rng::seed_from_u64(derive_seed(
                seed,
                RANDOM_POLICY_STREAM,
            )))),
            Baseline::Scripted => Box::new(ScriptedInterceptor),
            Baseline::ScriptedExitAware => Box::new(ExitAwareInterceptor),
            Baseline::Planner => Box::new(crate::planner::Planner),
        }
    }
}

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

/// Lead pursuit of the allocated evader, within the limits.
#[derive(Debug, Clone, Default)]
pub struct ScriptedInterceptor;

impl Policy for ScriptedInterceptor {
    fn act(&mut self, state: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        lead_pursuit(state, actions, |i| allocated_target(state, i));
    }
}

/// Lead pursuit of the evader that would leave the field first among those the pursuer can
/// reach inside it before they leave; the allocated evader's rule when it can reach none.
#[derive(Debug, Clone, Default)]
pub struct ExitAwareInterceptor;

impl Policy for ExitAwareInterceptor {
    fn act(&mut self, state: &StateView<'_>, _obs: &[f32], actions: &mut [f32]) {
        lead_pursuit(state, actions, |i| exit_aware_target(state, i));
    }
}

/// Full speed toward the interception point of the evader `target(i)` picks for pursuer i,
/// or the field's centre when it picks none.
fn lead_pursuit(state: &StateView<'_>, actions: &mut [f32], mut target: impl FnMut(usize) -> Option<usize>) {
    let cfg = state.config();
    let (width, height) = (cfg.field.width, cfg.field.height);
    let top_speed = state.pursuer_limits().speed[1];
    let (pursuers, evaders) = (state.pursuers(), state.evaders());
    fly_toward(state, actions, |i| match target(i) {
        Some(j) => interception_point(&pursuers[i], top_speed, &evaders[j]),
        None => [width * 0.5, height * 0.5],
    });
}

/// Full speed toward `aim(i)` for every pursuer i, the scripted pursuers' steering: the aim
/// kept inside the field, and the heading turned back toward the centre near an edge. The
/// interceptors and the planner (`planner.rs`) fly with it.
pub(crate) fn fly_toward(state: &StateView<'_>, actions: &mut [f32], mut aim: impl FnMut(usize) -> [f64; 2]) {
    let cfg = state.config();
    let dt = cfg.episode.dt;
    let (width, height) = (cfg.field.width, cfg.field.height);
    let limits = state.pursuer_limits();
    // Aim inside the field: an interception beyond the edge is a failure anyway. A field
    // narrower than two steps of flight has no such inside; aim at its centre line then
    // (clamp needs margin <= side - margin). The centre itself is never moved by it.
    let margin = (limits.speed[1] * dt).min(0.5 * width.min(height));
    for (i, p) in state.pursuers().iter().enumerate() {
        let point = aim(i);
        let point = [
            point[0].clamp(margin, width - margin),
            point[1].clamp(margin, height - margin),
        ];
        let mut desired = (point[1] - p.y).atan2(point[0] - p.x);
        if heading_out_soon(p, limits.a_alpha[1], dt, width, height) {
            desired = (height * 0.5 - p.y).atan2(width * 0.5 - p.x);
        }
        let a_alpha = wrap_angle(desired - p.heading) / dt;
        actions[2 * i] = 1.0;
        actions[2 * i + 1] = normalise(a_alpha, limits.a_alpha);
    }
}

/// Maps an acceleration inside `range` to the normalised [-1, 1] action.
fn normalise(value: f64, range: [f64; 2]) -> f32 {
    if range[1] <= range[0] {
        return 0.0;
    }
    ((2.0 * (value - range[0]) / (range[1] - range[0]) - 1.0).clamp(-1.0, 1.0)) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_inverts_scale() {
        let range = [-0.5, 0.5];
        assert_eq!(normalise(0.0, range), 0.0);
        assert_eq!(normalise(0.5, range), 1.0);
        assert_eq!(normalise(-3.0, range), -1.0);
    }
}
