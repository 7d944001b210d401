//! What the env tells about its state between steps: the view scripted policies act on, the
//! UAVs, who is still in the game, the allocation, and what the last step did (rewards,
//! captures, exits, collisions). Read-only; the step and the reset are `step.rs` and `mod.rs`.

use super::{AgentId, Outcome, PursuitEnv};
use crate::allocation::Allocation;
use crate::config::EvaderStrategy;
use crate::dynamics::{Limits, UavState};
use crate::reward::RewardTerms;
use crate::state::StateView;

impl PursuitEnv {
    /// A read-only view of the current state, what scripted policies act on.
    pub fn view(&self) -> StateView<'_> {
        StateView {
            config: &self.config,
            t: self.t,
            pursuers: &self.pursuers,
            evaders: &self.evaders,
            evader_active: &self.evader_active,
            pursuer_active: &self.pursuer_active,
            allocation: &self.allocation,
            pursuer_limits: &self.pursuer_limits,
            evader_limits: &self.evader_limits,
            plans: &self.plans,
        }
    }

    /// Seed of the current episode.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Steps taken in the current episode.
    pub fn t(&self) -> u32 {
        self.t
    }

    /// The episode's state.
    pub fn outcome(&self) -> Outcome {
        self.outcome
    }

    /// Pursuer states.
    pub fn pursuers(&self) -> &[UavState] {
        &self.pursuers
    }

    /// Evader states (captured ones frozen where they were caught).
    pub fn evaders(&self) -> &[UavState] {
        &self.evaders
    }

    /// Whether each evader is still in the game.
    pub fn evader_active(&self) -> &[bool] {
        &self.evader_active
    }

    /// Whether each pursuer is still in the game (all of them, unless swarm rules took some
    /// out: `episode.exit_rule`).
    pub fn pursuer_active(&self) -> &[bool] {
        &self.pursuer_active
    }

    /// Evaders that escaped this episode (swarm rules; always 0 under the paper's).
    pub fn escaped(&self) -> usize {
        self.escaped
    }

    /// Each evader's manoeuvre this episode.
    pub fn evader_strategies(&self) -> impl Iterator<Item = EvaderStrategy> + '_ {
        self.plans.iter().map(|p| p.strategy)
    }

    /// The current allocation: made at reset, and made again after each capture when
    /// `allocation.reallocate_after_capture` is set.
    pub fn allocation(&self) -> &Allocation {
        &self.allocation
    }

    /// Whether the last step ran the allocation again (after a capture).
    pub fn reallocated_now(&self) -> bool {
        self.reallocated_now
    }

    /// Pursuer limits.
    pub fn pursuer_limits(&self) -> &Limits {
        &self.pursuer_limits
    }

    /// Evader limits.
    pub fn evader_limits(&self) -> &Limits {
        &self.evader_limits
    }

    /// Accelerations applied in the last step, pursuers then evaders (after clipping).
    pub fn applied_accelerations(&self) -> &[(f64, f64)] {
        &self.applied
    }

    /// Reward terms of the last step.
    pub fn reward_terms(&self) -> &[RewardTerms] {
        &self.terms
    }

    /// Evaders captured in the last step.
    pub fn captured_now(&self) -> &[usize] {
        &self.captured_now
    }

    /// UAVs that left the field in the last step.
    pub fn out_of_bounds_now(&self) -> &[AgentId] {
        &self.out_now
    }

    /// Pursuer pairs that came within the danger distance in the last step.
    pub fn collisions_now(&self) -> usize {
        self.collisions_now
    }
}
