//! A read-only view of one battlefield's state: what the scripted policies and the targeting
//! rules read. A `PursuitEnv` gives one (`PursuitEnv::view`), and so does every env of a
//! `VecEnv` (`VecEnv::view`), so a scripted policy drives either.

use crate::allocation::Allocation;
use crate::config::ScenarioConfig;
use crate::dynamics::{Limits, UavState};
use crate::evader::EvaderPlan;

/// The state of one environment, borrowed.
#[derive(Debug, Clone, Copy)]
pub struct StateView<'a> {
    pub(crate) config: &'a ScenarioConfig,
    pub(crate) t: u32,
    pub(crate) pursuers: &'a [UavState],
    pub(crate) evaders: &'a [UavState],
    pub(crate) evader_active: &'a [bool],
    pub(crate) pursuer_active: &'a [bool],
    pub(crate) allocation: &'a Allocation,
    pub(crate) pursuer_limits: &'a Limits,
    pub(crate) evader_limits: &'a Limits,
    /// The evaders' plans; only their origins are public (the manoeuvre is hidden).
    pub(crate) plans: &'a [EvaderPlan],
}

impl<'a> StateView<'a> {
    /// The scenario.
    pub fn config(&self) -> &'a ScenarioConfig {
        self.config
    }

    /// Steps taken in this episode.
    pub fn t(&self) -> u32 {
        self.t
    }

    /// Every pursuer's state.
    pub fn pursuers(&self) -> &'a [UavState] {
        self.pursuers
    }

    /// Every evader's state (captured ones frozen where they were caught).
    pub fn evaders(&self) -> &'a [UavState] {
        self.evaders
    }

    /// Which evaders are still in the game.
    pub fn evader_active(&self) -> &'a [bool] {
        self.evader_active
    }

    /// Which pursuers are still in the game (all, unless swarm rules took some out).
    pub fn pursuer_active(&self) -> &'a [bool] {
        self.pursuer_active
    }

    /// The current task allocation (docs/model.md §3).
    pub fn allocation(&self) -> &'a Allocation {
        self.allocation
    }

    /// The pursuers' control and speed limits.
    pub fn pursuer_limits(&self) -> &'a Limits {
        self.pursuer_limits
    }

    /// The evaders' control and speed limits.
    pub fn evader_limits(&self) -> &'a Limits {
        self.evader_limits
    }

    /// Where evader j started its episode and its heading then: what the pursuers saw at the
    /// first step, the start of its observed track. Its manoeuvre stays hidden.
    pub fn evader_origin(&self, j: usize) -> ([f64; 2], f64) {
        let plan = &self.plans[j];
        (plan.start, plan.base_heading)
    }
}
