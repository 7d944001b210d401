//! The scripted interceptors. They read the true state (they are baselines, not observers):
//! each pursuer flies at full speed toward the predicted interception point of its evader
//! (lead pursuit), clamped inside the field; near an edge it turns back in before it leaves.
//! `ScriptedInterceptor` chases its allocated evader and, once that one is captured, the
//! nearest evader still in the game. `ExitAwareInterceptor` chases, among the evaders it can
//! still intercept inside the field, the one that would leave the field first: one exit ends
//! the episode, so the evader about to leave is the one worth catching.

use crate::policy::Policy;
use crate::state::StateView;
use crate::steering::lead_pursuit;
use crate::targets::{allocated_target, exit_aware_target};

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
