//! The two-sided game's API of the environment (docs/model.md §9): the evaders' actions and
//! observations, the joint layout of n pursuers and m learned evaders (observations padded
//! to one width, rewards and actions side by side) and its step.

use super::{check_length, first_non_finite, AgentId, Outcome, PursuitEnv};
use crate::duel::{evader_observation_dim, write_evader_observation, EvaderFrame, EvaderRewardTerms};
use crate::dynamics::ACTION_DIM;
use crate::error::SimError;

impl PursuitEnv {
    /// Gives the evaders' normalised (a_v, a_alpha) actions for the next step, 2m numbers in
    /// evader order (scaled to the evaders' limits like the pursuers' are). Only a scenario with
    /// `evaders.policy = "learned"` takes them, and each of its steps needs them first.
    pub fn set_evader_actions(&mut self, actions: &[f32]) -> Result<(), SimError> {
        self.check_evader_actions(actions)?;
        self.evader_actions.copy_from_slice(actions);
        self.evader_actions_given = true;
        Ok(())
    }

    /// Length of each learned evader's observation (docs/model.md §9).
    pub fn evader_observation_dim(&self) -> usize {
        evader_observation_dim(self.n(), self.m())
    }

    /// Writes every evader's observation (docs/model.md §9) into `obs`, m * evader_obs_dim
    /// floats. Any scenario has them; only learned evaders use them.
    pub fn evader_observations_into(&self, obs: &mut [f32]) -> Result<(), SimError> {
        let dim = self.evader_observation_dim();
        check_length("evader obs", self.m() * dim, obs.len())?;
        let frame = EvaderFrame {
            width: self.config.field.width,
            height: self.config.field.height,
            top_speed: self.scale.top_speed,
        };
        for (j, out) in obs.chunks_mut(dim).enumerate() {
            write_evader_observation(&frame, j, &self.pursuers, &self.evaders, &self.evader_active, out);
        }
        Ok(())
    }

    /// Agents of the two-sided game's joint layout (a `VecEnv`'s rows): the n pursuers, then
    /// the m evaders when they are learned.
    pub fn joint_agents(&self) -> usize {
        self.n()
            + if self.config.learned_evaders() {
                self.m()
            } else {
                0
            }
    }

    /// Width of a row of the joint layout: the pursuers' observation length, or with
    /// learned evaders the longer of it and the evaders'.
    pub fn joint_observation_dim(&self) -> usize {
        self.config.joint_observation_dim()
    }

    /// Every agent's observation in the joint layout (`joint_agents` rows of
    /// `joint_observation_dim` floats): the pursuers', then the learned evaders', each padded
    /// with zeros to the row's width. One-sided, exactly `write_observations`.
    pub(crate) fn write_joint_observations(&self, out: &mut [f32]) {
        let (n, od, width) = (self.n(), self.observation_dim(), self.joint_observation_dim());
        if width == od {
            self.write_observations(&mut out[..n * od]);
        } else {
            let mut pursuers = vec![0.0; n * od];
            self.write_observations(&mut pursuers);
            for (row, obs) in out.chunks_exact_mut(width).zip(pursuers.chunks_exact(od)) {
                row[..od].copy_from_slice(obs);
                row[od..].fill(0.0);
            }
        }
        if !self.config.learned_evaders() {
            return;
        }
        let ed = self.evader_observation_dim();
        let frame = EvaderFrame {
            width: self.config.field.width,
            height: self.config.field.height,
            top_speed: self.scale.top_speed,
        };
        for (j, row) in out[n * width..].chunks_exact_mut(width).enumerate() {
            write_evader_observation(
                &frame,
                j,
                &self.pursuers,
                &self.evaders,
                &self.evader_active,
                &mut row[..ed],
            );
            row[ed..].fill(0.0);
        }
    }

    /// Writes every agent's observation in the joint layout into `out` (`joint_agents` x
    /// `joint_observation_dim` floats): the pursuers', then the learned evaders', zero-padded.
    pub fn joint_observations_into(&self, out: &mut [f32]) -> Result<(), SimError> {
        check_length(
            "joint obs",
            self.joint_agents() * self.joint_observation_dim(),
            out.len(),
        )?;
        self.write_joint_observations(out);
        Ok(())
    }

    /// One step with the joint layout's actions (the n pursuers' pairs, then the learned
    /// evaders'), writing the joint observations and every agent's reward. Everything is
    /// checked first, so a refused call changes nothing. One-sided, it is `step_into`.
    pub fn step_joint_into(
        &mut self,
        joint_actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f32],
    ) -> Result<Outcome, SimError> {
        self.check_joint_actions(joint_actions, 0)?;
        check_length(
            "joint obs",
            self.joint_agents() * self.joint_observation_dim(),
            obs.len(),
        )?;
        check_length("rewards", self.joint_agents(), rewards.len())?;
        self.advance_joint(joint_actions);
        self.write_joint_observations(obs);
        self.write_joint_rewards(rewards);
        Ok(self.outcome)
    }

    /// Advances a learned-evader episode by checked joint actions: the n pursuers' pairs,
    /// then the m evaders'.
    pub(crate) fn advance_joint(&mut self, joint: &[f32]) {
        let split = ACTION_DIM * self.n();
        if self.config.learned_evaders() {
            self.evader_actions.copy_from_slice(&joint[split..]);
            self.evader_actions_given = true;
        }
        self.advance(&joint[..split]);
    }

    /// Refuses joint actions (pursuers' then, learned, evaders') that `advance_joint` cannot
    /// take; `env` names the batch slot.
    pub(crate) fn check_joint_actions(&self, joint: &[f32], env: usize) -> Result<(), SimError> {
        if joint.len() != ACTION_DIM * self.joint_agents() {
            return Err(SimError::ActionLength {
                expected: ACTION_DIM * self.joint_agents(),
                got: joint.len(),
            });
        }
        let split = ACTION_DIM * self.n();
        self.check_pursuer_actions(&joint[..split], env)?;
        if self.config.learned_evaders() {
            first_non_finite(&joint[split..], env, AgentId::Evader)?;
        }
        Ok(())
    }

    /// Every agent's reward of the last step in the joint layout: the pursuers', then the
    /// learned evaders'.
    pub(crate) fn write_joint_rewards(&self, out: &mut [f32]) {
        let n = self.n();
        for (r, terms) in out[..n].iter_mut().zip(&self.terms) {
            *r = terms.total() as f32;
        }
        for (r, terms) in out[n..].iter_mut().zip(&self.evader_terms) {
            *r = terms.total() as f32;
        }
    }

    /// Every evader's reward terms of the last step (all zero unless the evaders are learned).
    pub fn evader_reward_terms(&self) -> &[EvaderRewardTerms] {
        &self.evader_terms
    }

    /// Evaders that left the field at the last step in the two-sided game (each is out of the
    /// game, caught by the wall; with scripted evaders an exit is in `out_of_bounds_now`).
    pub fn exited_now(&self) -> &[usize] {
        &self.exited_now
    }
}
