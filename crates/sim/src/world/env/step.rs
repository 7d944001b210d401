//! One step of the world (docs/model.md §1-6): actions checked first, so a refused call
//! changes nothing; evaders choose accelerations from the pre-step state; every active UAV
//! moves by eq. 2; captures, then exits (failure outranks success in the same step); the
//! reallocation after a capture (§3); then the rewards (`rewards.rs`) and the outcome.

use super::{
    check_length, distance, first_non_finite, wrapped_direction, AgentId, Outcome, PursuitEnv, Step, StepInfo,
};
use crate::allocation::{allocate_among, reallocate_local};
use crate::config::{DistanceShaping, EvaderStrategy, ExitRule, Reallocation, ShapingTarget};
use crate::duel::{nearest_pursuer, wall_shield};
use crate::dynamics::ACTION_DIM;
use crate::dynamics::{step_eq2_with_direction, UavState};
use crate::error::SimError;
use crate::evader::{evader_accelerations, EvaderContext};
use crate::targets::exit_aware_target;

impl PursuitEnv {
    /// Steps with one normalised (a_v, a_alpha) pair per pursuer.
    pub fn step(&mut self, actions: &[[f32; ACTION_DIM]]) -> Result<Step, SimError> {
        let flat: Vec<f32> = actions.iter().flatten().copied().collect();
        let mut rewards = vec![0.0; self.n()];
        let mut obs = vec![0.0; self.n() * self.observation_dim()];
        let outcome = self.step_into(&flat, &mut obs, &mut rewards)?;
        Ok(Step {
            observations: obs.chunks(self.observation_dim()).map(<[f32]>::to_vec).collect(),
            rewards,
            terminated: outcome.terminated(),
            truncated: outcome.truncated(),
            info: self.step_info(),
        })
    }

    /// The info of the last step.
    pub fn step_info(&self) -> StepInfo {
        StepInfo {
            reward_terms: self.terms.clone(),
            captured: self.captured_now.clone(),
            out_of_bounds: self.out_now.clone(),
            collisions: self.collisions_now,
            outcome: self.outcome,
        }
    }

    /// The allocation-free step: `actions` holds 2n normalised numbers, `obs` receives
    /// n * obs_dim, `rewards` n. Reward terms and events of the step are then readable
    /// through the accessors.
    pub fn step_into(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f32],
    ) -> Result<Outcome, SimError> {
        self.check_actions(actions, 0)?;
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        check_length("rewards", self.n(), rewards.len())?;
        self.advance(actions);
        self.write_observations(obs);
        for (r, terms) in rewards.iter_mut().zip(&self.terms) {
            *r = terms.total() as f32;
        }
        Ok(self.outcome)
    }

    /// Refuses a wrong-length or non-finite action; `env` names the batch slot in errors.
    pub(crate) fn check_actions(&self, actions: &[f32], env: usize) -> Result<(), SimError> {
        self.check_pursuer_actions(actions, env)?;
        if self.config.learned_evaders() && !self.evader_actions_given {
            return Err(SimError::EvaderActionsMissing);
        }
        Ok(())
    }

    pub(super) fn check_pursuer_actions(&self, actions: &[f32], env: usize) -> Result<(), SimError> {
        if self.outcome.is_done() {
            return Err(SimError::EpisodeOver);
        }
        if actions.len() != ACTION_DIM * self.n() {
            return Err(SimError::ActionLength {
                expected: ACTION_DIM * self.n(),
                got: actions.len(),
            });
        }
        first_non_finite(actions, env, AgentId::Pursuer)
    }

    /// Refuses evader actions a learned-evader episode cannot take.
    pub(super) fn check_evader_actions(&self, actions: &[f32]) -> Result<(), SimError> {
        if !self.config.learned_evaders() {
            return Err(SimError::EvadersNotLearned);
        }
        if self.outcome.is_done() {
            return Err(SimError::EpisodeOver);
        }
        if actions.len() != ACTION_DIM * self.m() {
            return Err(SimError::ActionLength {
                expected: ACTION_DIM * self.m(),
                got: actions.len(),
            });
        }
        first_non_finite(actions, 0, AgentId::Evader)
    }

    /// One step of the two-sided game: both sides' normalised actions (2n and 2m numbers),
    /// the pursuers' observations and rewards written as by `step_into`; the evaders' are
    /// then readable through `evader_observations_into` and `evader_reward_terms`. Every
    /// check comes first, so a refused call changes nothing.
    pub fn step_duel_into(
        &mut self,
        actions: &[f32],
        evader_actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f32],
    ) -> Result<Outcome, SimError> {
        self.check_evader_actions(evader_actions)?;
        self.check_pursuer_actions(actions, 0)?;
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        check_length("rewards", self.n(), rewards.len())?;
        self.evader_actions.copy_from_slice(evader_actions);
        self.evader_actions_given = true;
        self.step_into(actions, obs, rewards)
    }

    /// Moves the world one step with checked actions and records rewards and events.
    pub(crate) fn advance(&mut self, actions: &[f32]) {
        let (n, m) = (self.n(), self.m());
        let dt = self.config.episode.dt;

        // Evaders decide from the pre-step state (docs/model.md §4).
        {
            let learned = self.config.learned_evaders();
            let detection = self.config.sensing.detection_radius;
            let swarm_losses = self.pursuer_active.iter().any(|&a| !a);
            let mut near = std::mem::take(&mut self.near_scratch);
            let mut near_index = std::mem::take(&mut self.near_index);
            for j in 0..m {
                self.evader_requests[j] = if !self.evader_active[j] {
                    (0.0, 0.0)
                } else if learned {
                    let (u_v, u_alpha) = (
                        self.evader_actions[ACTION_DIM * j] as f64,
                        self.evader_actions[ACTION_DIM * j + 1] as f64,
                    );
                    let request = self.evader_limits.scale_normalised(u_v, u_alpha);
                    let field = (self.config.field.width, self.config.field.height);
                    wall_shield(
                        &self.evaders[j],
                        request,
                        &self.evader_limits,
                        field,
                        (self.config.duel.wall_margin, dt),
                    )
                } else {
                    // Only an intelligent evader reads the pursuers: those it may detect. A
                    // scanning team in full gives its slice as it is.
                    let reacts = self.plans[j].strategy == EvaderStrategy::Intelligent;
                    let whole = reacts && !self.indexed && !swarm_losses;
                    if reacts && !whole {
                        self.pursuers_near(&self.evaders[j], detection, &mut near_index, &mut near);
                    } else {
                        near.clear();
                    }
                    let ctx = EvaderContext {
                        pursuers: if whole { &self.pursuers } else { &near },
                        detection_radius: detection,
                        params: &self.config.evader_strategy,
                        limits: &self.evader_limits,
                        dt,
                    };
                    evader_accelerations(&self.plans[j], &self.evaders[j], &ctx, &mut self.rng)
                };
                if learned {
                    self.nearest_before[j] = nearest_pursuer(&self.evaders[j], &self.pursuers);
                }
            }
            self.near_scratch = near;
            self.near_index = near_index;
            self.evader_actions_given = false;
        }
        match self.config.reward.shaping_target {
            ShapingTarget::Allocated => self.shaping_target.copy_from_slice(&self.allocation.target),
            ShapingTarget::ExitAware => {
                for i in 0..n {
                    let own = self.allocation.target[i];
                    let target = exit_aware_target(&self.view(), i).unwrap_or(own);
                    self.shaping_target[i] = target;
                }
            }
        }
        for i in 0..n {
            let e = &self.evaders[self.shaping_target[i]];
            let p = &self.pursuers[i];
            self.distance_before[i] = distance(p, e);
        }

        // eq. 2 for every active UAV; captured evaders stay frozen. Headings are kept wrapped
        // to (-pi, pi] (eq. 2 itself does not wrap; the motion is the same).
        for i in 0..n {
            if !self.pursuer_active[i] {
                // Out of the game (swarm rules): it stays where it left, its action unread.
                self.applied[i] = (0.0, 0.0);
                continue;
            }
            let (u_v, u_alpha) = (actions[ACTION_DIM * i] as f64, actions[ACTION_DIM * i + 1] as f64);
            let (a_v, a_alpha) = self.pursuer_limits.scale_normalised(u_v, u_alpha);
            let p = &mut self.pursuers[i];
            (self.applied[i], self.pursuer_direction[i]) =
                step_eq2_with_direction(p, a_v, a_alpha, &self.pursuer_limits, dt);
            self.directions[i] = wrapped_direction(p, self.pursuer_direction[i]);
        }
        for j in 0..m {
            self.applied[n + j] = if self.evader_active[j] {
                let (a_v, a_alpha) = self.evader_requests[j];
                let e = &mut self.evaders[j];
                let (applied, direction) = step_eq2_with_direction(e, a_v, a_alpha, &self.evader_limits, dt);
                self.directions[n + j] = wrapped_direction(e, direction);
                applied
            } else {
                (0.0, 0.0)
            };
        }
        self.t += 1;
        self.update_neighbourhood();

        // Captures, then exits of those still in the game.
        let capture_radius = self.config.sensing.capture_radius;
        let capture2 = capture_radius.powi(2);
        self.captured_now.clear();
        for j in 0..m {
            if self.evader_active[j] && self.pursuer_within(&self.evaders[j], capture_radius) {
                self.captured_now.push(j);
            }
        }
        let (width, height) = (self.config.field.width, self.config.field.height);
        let outside = |s: &UavState| !(0.0..=width).contains(&s.x) || !(0.0..=height).contains(&s.y);
        self.out_now.clear();
        for i in 0..n {
            if self.pursuer_active[i] && outside(&self.pursuers[i]) {
                self.out_now.push(AgentId::Pursuer(i));
            }
        }
        self.exited_now.clear();
        for j in 0..m {
            if self.evader_active[j] && !self.captured_now.contains(&j) && outside(&self.evaders[j]) {
                if self.config.learned_evaders() {
                    // The two-sided game: the wall catches it; the episode goes on.
                    self.exited_now.push(j);
                } else {
                    self.out_now.push(AgentId::Evader(j));
                }
            }
        }

        self.compute_rewards(capture2);
        if self.config.learned_evaders() {
            self.compute_evader_rewards();
        }

        for &j in self.captured_now.iter().chain(&self.exited_now) {
            self.evader_active[j] = false;
        }
        let swarm = self.config.episode.exit_rule == ExitRule::Swarm;
        let mut pursuer_left = false;
        if swarm {
            // An exit takes that UAV out of the game; the episode goes on.
            for &who in &self.out_now {
                match who {
                    AgentId::Pursuer(i) => {
                        self.pursuer_active[i] = false;
                        pursuer_left = true;
                    }
                    AgentId::Evader(j) => {
                        self.evader_active[j] = false;
                        self.escaped += 1;
                    }
                }
            }
            if pursuer_left {
                // Its neighbours and the pairs the next step compares with lose it.
                self.update_neighbourhood();
            }
        }
        // The observations' nearest evaders: only those still in the game.
        self.rebuild_evader_grid();
        self.reallocated_now = false;
        let changed = !(self.captured_now.is_empty() && self.exited_now.is_empty())
            || (swarm && !self.out_now.is_empty());
        if self.config.allocation.reallocate_after_capture
            && changed
            && (swarm || self.out_now.is_empty())
            && self.evader_active.iter().any(|&a| a)
            && self.pursuer_active.iter().any(|&a| a)
        {
            // docs/model.md §3: the sub-team whose evader is gone joins the hunt for another.
            self.reallocate();
            self.reallocated_now = true;
        }
        let evaders_left = self.evader_active.iter().any(|&a| a);
        self.outcome = if swarm {
            if !evaders_left {
                if self.escaped == 0 {
                    Outcome::Success
                } else {
                    Outcome::Failure
                }
            } else if !self.pursuer_active.iter().any(|&a| a) {
                Outcome::Failure
            } else if self.t >= self.config.episode.max_steps {
                Outcome::Truncated
            } else {
                Outcome::Running
            }
        } else if !self.out_now.is_empty() {
            Outcome::Failure
        } else if !evaders_left {
            Outcome::Success
        } else if self.t >= self.config.episode.max_steps {
            Outcome::Truncated
        } else {
            Outcome::Running
        };
        if self.config.reward.distance_shaping == DistanceShaping::Potential {
            self.add_next_potential();
        }
    }

    /// The allocation again among what is left in the game (docs/model.md §3), by
    /// `allocation.reallocation`'s rule.
    fn reallocate(&mut self) {
        let pursuers: Vec<_> = self.pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
        let evaders: Vec<_> = self.evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
        let rule = self.config.allocation.rule;
        match self.config.allocation.reallocation {
            Reallocation::Exact => {
                self.allocation = allocate_among(
                    rule,
                    &pursuers,
                    &evaders,
                    &self.pursuer_active,
                    &self.evader_active,
                    &self.allocation.target,
                );
            }
            Reallocation::Local => reallocate_local(
                rule,
                &pursuers,
                &evaders,
                &self.pursuer_active,
                &self.evader_active,
                &mut self.allocation,
            ),
        }
    }
}
