//! The environment API, in the spirit of PettingZoo's ParallelEnv: `reset(seed)` and
//! `step(actions)` over the n pursuers, with the evaders driven by their manoeuvres.
//!
//! One step (docs/model.md §1-6): evaders choose accelerations from the pre-step state; every active
//! UAV moves by eq. 2; evaders within the capture radius of any pursuer are captured (they
//! leave the game and freeze); then any still-active UAV outside the closed rectangle
//! [0, W] x [0, H] fails the mission. Failure outranks success in the same step. Rewards
//! follow eqs. 31-39 with every term recorded. After a capture the allocation is run again
//! among the evaders still in the game (docs/model.md §3), unless the config keeps the reset one. The game is
//! a team game: termination and truncation are shared by all pursuers.

use crate::allocation::{allocate, allocate_among_active, Allocation};
use crate::config::{
    CaptureCredit, DistanceShaping, EvaderStrategy, ExitPenaltyScope, ScenarioConfig, ShapingTarget,
    SideConfig, StrategyChoice,
};
use crate::duel::{
    evader_observation_dim, evader_reward, nearest_pursuer, write_evader_observation, EvaderFrame,
    EvaderRewardTerms, EvaderStepEvents,
};
use crate::dynamics::{step_eq2_with_direction, wrap_angle, Limits, UavState};
use crate::error::{ConfigError, SimError};
use crate::evader::{evader_accelerations, EvaderContext, EvaderPlan};
use crate::observation::{
    heading_directions, pursuer_distances2, write_all_observations, ObservationInput, ObservationScale,
};
use crate::reward::{alignment_term, danger_term, distance_term, RewardTerms};
use crate::state::StateView;
use crate::targets::exit_aware_target;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// How an episode stands after a step; written lowercase in trajectory files and logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Still going.
    Running,
    /// Every evader captured (terminated).
    Success,
    /// An active UAV left the field (terminated).
    Failure,
    /// Step limit reached (truncated, not terminated).
    Truncated,
}

impl Outcome {
    /// Ended by termination (success or failure).
    pub fn terminated(self) -> bool {
        matches!(self, Outcome::Success | Outcome::Failure)
    }

    /// Ended by the step limit.
    pub fn truncated(self) -> bool {
        self == Outcome::Truncated
    }

    /// Ended either way.
    pub fn is_done(self) -> bool {
        self != Outcome::Running
    }

    /// `success`, `failure`, `truncated` or `running`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Running => "running",
            Outcome::Success => "success",
            Outcome::Failure => "failure",
            Outcome::Truncated => "truncated",
        }
    }
}

/// A UAV: pursuers are numbered 0..n, evaders n..n+m, in `out_of_bounds` and the like.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum AgentId {
    /// Pursuer i (`p{i}`).
    Pursuer(usize),
    /// Evader j (`e{j}`).
    Evader(usize),
}

impl std::fmt::Display for AgentId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AgentId::Pursuer(i) => write!(f, "p{i}"),
            AgentId::Evader(j) => write!(f, "e{j}"),
        }
    }
}

/// What a step reports besides observations and rewards.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Every pursuer's reward terms; `reward_terms[i].total()` is its reward.
    pub reward_terms: Vec<RewardTerms>,
    /// Evaders captured at this step.
    pub captured: Vec<usize>,
    /// UAVs that left the field at this step.
    pub out_of_bounds: Vec<AgentId>,
    /// Pursuer pairs that came within `reward.danger_distance` at this step.
    pub collisions: usize,
    /// The episode's state after the step.
    pub outcome: Outcome,
}

/// The result of `PursuitEnv::step`.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Each pursuer's observation.
    pub observations: Vec<Vec<f32>>,
    /// Each pursuer's reward r_i.
    pub rewards: Vec<f32>,
    /// The episode ended by success or failure (no bootstrap).
    pub terminated: bool,
    /// The episode hit the step limit (bootstrap).
    pub truncated: bool,
    /// Reward terms, events and outcome.
    pub info: StepInfo,
}

/// One battlefield episode at a time, seeded at reset. Serialisable whole
/// ([`PursuitEnv::snapshot`]), so that a copy made anywhere steps exactly like its original.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PursuitEnv {
    config: ScenarioConfig,
    pursuer_limits: Limits,
    evader_limits: Limits,
    scale: ObservationScale,
    #[serde(with = "crate::seed::rng_state")]
    rng: ChaCha8Rng,
    seed: u64,
    t: u32,
    outcome: Outcome,
    pursuers: Vec<UavState>,
    evaders: Vec<UavState>,
    evader_active: Vec<bool>,
    plans: Vec<EvaderPlan>,
    allocation: Allocation,
    team_formed: Vec<bool>,
    /// Pursuer pairs (a < b, row-major upper triangle) within the danger distance.
    close_pairs: Vec<bool>,
    // Per-step records, reused so that a step allocates nothing.
    applied: Vec<(f64, f64)>,
    /// (sin, cos) of each pursuer's heading after the step: its velocity's direction.
    pursuer_direction: Vec<(f64, f64)>,
    /// Squared pursuer-pursuer distances of the current state, n x n.
    pursuer_distance2: Vec<f64>,
    /// (sin, cos) of every UAV's current heading, pursuers then evaders, for observations.
    directions: Vec<(f64, f64)>,
    evader_requests: Vec<(f64, f64)>,
    distance_before: Vec<f64>,
    /// The evader r_d and r_a measure each pursuer against this step.
    shaping_target: Vec<usize>,
    terms: Vec<RewardTerms>,
    captured_now: Vec<usize>,
    out_now: Vec<AgentId>,
    collisions_now: usize,
    /// The allocation was run again at the last step (after a capture).
    reallocated_now: bool,
    // The two-sided game (`evaders.policy = "learned"`, docs/model.md §9).
    /// The evaders' normalised actions for the next step, 2m numbers.
    evader_actions: Vec<f32>,
    /// `set_evader_actions` was called since the last step.
    evader_actions_given: bool,
    /// Evaders that left the field at this step (learned evaders: each one is out, caught by
    /// the wall, and the episode goes on).
    exited_now: Vec<usize>,
    /// Every evader's reward terms of the last step.
    evader_terms: Vec<EvaderRewardTerms>,
    /// Each evader's distance to its nearest pursuer before the step.
    nearest_before: Vec<f64>,
}

impl PursuitEnv {
    /// A new environment of a validated config (`ScenarioConfig::validate`, with the file's
    /// checks and messages). The environment is reset with seed 0; call `reset` to choose the
    /// episode.
    ///
    /// ```
    /// use pursuit_sim::{PursuitEnv, ScenarioConfig};
    ///
    /// let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
    /// let observations = env.reset(7);
    /// assert_eq!(observations.len(), 4);
    /// // Full throttle, no turn, for every pursuer, until the episode ends.
    /// loop {
    ///     let step = env.step(&[[1.0, 0.0]; 4]).unwrap();
    ///     if step.terminated || step.truncated {
    ///         println!("{} after {} steps", step.info.outcome.name(), env.t());
    ///         break;
    ///     }
    /// }
    /// // An invalid scenario is an error naming the key, not a panic.
    /// let mut bad = ScenarioConfig::paper(4, 2);
    /// bad.evaders.count = 5;
    /// assert!(PursuitEnv::new(bad).unwrap_err().to_string().contains("pursuers.count"));
    /// ```
    pub fn new(config: ScenarioConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self::new_validated(config))
    }

    /// `new` for a config already validated (a clone of one that built an environment).
    pub(crate) fn new_validated(config: ScenarioConfig) -> Self {
        let (n, m) = (config.n_pursuers(), config.n_evaders());
        let scale = ObservationScale {
            width: config.field.width,
            height: config.field.height,
            top_speed: config.pursuers.speed_range[1].max(config.evaders.speed_range[1]),
            comm_range: config.sensing.comm_range,
            encoding: config.observation.encoding,
            evader_slots: config.observation.evader_slots,
        };
        let mut env = PursuitEnv {
            pursuer_limits: Limits::of_side(&config.pursuers),
            evader_limits: Limits::of_side(&config.evaders),
            scale,
            rng: ChaCha8Rng::seed_from_u64(0),
            seed: 0,
            t: 0,
            outcome: Outcome::Running,
            pursuers: vec![UavState::default(); n],
            evaders: vec![UavState::default(); m],
            evader_active: vec![true; m],
            plans: Vec::with_capacity(m),
            allocation: Allocation::default(),
            team_formed: vec![false; m],
            close_pairs: vec![false; n * n.saturating_sub(1) / 2],
            applied: vec![(0.0, 0.0); n + m],
            pursuer_direction: vec![(0.0, 1.0); n],
            pursuer_distance2: vec![0.0; n * n],
            directions: vec![(0.0, 1.0); n + m],
            evader_requests: vec![(0.0, 0.0); m],
            distance_before: vec![0.0; n],
            shaping_target: vec![0; n],
            terms: vec![RewardTerms::default(); n],
            captured_now: Vec::with_capacity(m),
            out_now: Vec::with_capacity(n + m),
            collisions_now: 0,
            reallocated_now: false,
            evader_actions: vec![0.0; 2 * m],
            evader_actions_given: false,
            exited_now: Vec::with_capacity(m),
            evader_terms: vec![EvaderRewardTerms::default(); m],
            nearest_before: vec![0.0; m],
            config,
        };
        env.reset_state(0);
        env
    }

    /// Pursuer ids `p0..p{n-1}` (the learning agents).
    pub fn agents(&self) -> Vec<String> {
        (0..self.n()).map(|i| AgentId::Pursuer(i).to_string()).collect()
    }

    /// Number of pursuers n.
    pub fn n(&self) -> usize {
        self.pursuers.len()
    }

    /// Number of evaders m.
    pub fn m(&self) -> usize {
        self.evaders.len()
    }

    /// Length of each pursuer's observation.
    pub fn observation_dim(&self) -> usize {
        self.config.observation_dim()
    }

    /// Length of each pursuer's action: (a_v, a_alpha), normalised.
    pub fn action_dim(&self) -> usize {
        2
    }

    /// Bounds of every action component: policies output [-1, 1], scaled to the limits.
    pub fn action_bounds(&self) -> (f32, f32) {
        (-1.0, 1.0)
    }

    /// The scenario.
    pub fn config(&self) -> &ScenarioConfig {
        &self.config
    }

    /// Starts episode `seed` and returns every pursuer's observation.
    pub fn reset(&mut self, seed: u64) -> Vec<Vec<f32>> {
        self.reset_state(seed);
        let mut flat = vec![0.0; self.n() * self.observation_dim()];
        self.write_observations(&mut flat);
        flat.chunks(self.observation_dim()).map(<[f32]>::to_vec).collect()
    }

    /// Starts episode `seed` and writes the observations into `obs` (n * obs_dim floats).
    pub fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), SimError> {
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        self.reset_state_into(seed, obs);
        Ok(())
    }

    /// Starts episode `seed` and writes the joint layout's observations (`write_joint_observations`).
    pub(crate) fn reset_joint_into(&mut self, seed: u64, out: &mut [f32]) {
        self.reset_state(seed);
        self.write_joint_observations(out);
    }

    /// `reset_into` for a buffer whose length the caller guarantees.
    pub(crate) fn reset_state_into(&mut self, seed: u64, obs: &mut [f32]) {
        self.reset_state(seed);
        self.write_observations(obs);
    }

    fn reset_state(&mut self, seed: u64) {
        self.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.t = 0;
        self.outcome = Outcome::Running;
        let (width, height) = (self.config.field.width, self.config.field.height);
        for p in self.pursuers.iter_mut() {
            *p = spawn(&self.config.pursuers, width, height, &mut self.rng);
        }
        for e in self.evaders.iter_mut() {
            *e = spawn(&self.config.evaders, width, height, &mut self.rng);
        }
        self.evader_active.fill(true);
        self.team_formed.fill(false);
        self.close_pairs.fill(false);
        self.plans.clear();
        for e in &self.evaders {
            let strategy = draw_strategy(&self.config, &mut self.rng);
            self.plans.push(EvaderPlan::new(strategy, e));
        }
        let pursuers: Vec<_> = self.pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
        let evaders: Vec<_> = self.evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
        self.allocation = allocate(self.config.allocation.rule, &pursuers, &evaders);
        pursuer_distances2(&self.pursuers, &mut self.pursuer_distance2);
        heading_directions(&self.pursuers, &self.evaders, &mut self.directions);
        self.applied.fill((0.0, 0.0));
        self.terms.fill(RewardTerms::default());
        self.captured_now.clear();
        self.out_now.clear();
        self.collisions_now = 0;
        self.reallocated_now = false;
        self.evader_actions_given = false;
        self.exited_now.clear();
        self.evader_terms.fill(EvaderRewardTerms::default());
    }

    /// Steps with one normalised (a_v, a_alpha) pair per pursuer.
    pub fn step(&mut self, actions: &[[f32; 2]]) -> Result<Step, SimError> {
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

    fn check_pursuer_actions(&self, actions: &[f32], env: usize) -> Result<(), SimError> {
        if self.outcome.is_done() {
            return Err(SimError::EpisodeOver);
        }
        if actions.len() != 2 * self.n() {
            return Err(SimError::ActionLength {
                expected: 2 * self.n(),
                got: actions.len(),
            });
        }
        first_non_finite(actions, env, AgentId::Pursuer)
    }

    /// Refuses evader actions a learned-evader episode cannot take.
    fn check_evader_actions(&self, actions: &[f32]) -> Result<(), SimError> {
        if !self.config.learned_evaders() {
            return Err(SimError::EvadersNotLearned);
        }
        if self.outcome.is_done() {
            return Err(SimError::EpisodeOver);
        }
        if actions.len() != 2 * self.m() {
            return Err(SimError::ActionLength {
                expected: 2 * self.m(),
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
            let ctx = EvaderContext {
                pursuers: &self.pursuers,
                detection_radius: self.config.sensing.detection_radius,
                params: &self.config.evader_strategy,
                limits: &self.evader_limits,
                dt,
            };
            let learned = self.config.learned_evaders();
            for j in 0..m {
                self.evader_requests[j] = if !self.evader_active[j] {
                    (0.0, 0.0)
                } else if learned {
                    let (u_v, u_alpha) = (
                        self.evader_actions[2 * j] as f64,
                        self.evader_actions[2 * j + 1] as f64,
                    );
                    self.evader_limits.scale_normalised(u_v, u_alpha)
                } else {
                    evader_accelerations(&self.plans[j], &self.evaders[j], &ctx, &mut self.rng)
                };
                self.nearest_before[j] = nearest_pursuer(&self.evaders[j], &self.pursuers);
            }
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
            let (u_v, u_alpha) = (actions[2 * i] as f64, actions[2 * i + 1] as f64);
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
        pursuer_distances2(&self.pursuers, &mut self.pursuer_distance2);

        // Captures, then exits of those still in the game.
        let capture2 = self.config.sensing.capture_radius.powi(2);
        self.captured_now.clear();
        for j in 0..m {
            if !self.evader_active[j] {
                continue;
            }
            let e = self.evaders[j];
            if self
                .pursuers
                .iter()
                .any(|p| (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= capture2)
            {
                self.captured_now.push(j);
            }
        }
        let (width, height) = (self.config.field.width, self.config.field.height);
        let outside = |s: &UavState| !(0.0..=width).contains(&s.x) || !(0.0..=height).contains(&s.y);
        self.out_now.clear();
        for i in 0..n {
            if outside(&self.pursuers[i]) {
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
        self.reallocated_now = false;
        if self.config.allocation.reallocate_after_capture
            && !(self.captured_now.is_empty() && self.exited_now.is_empty())
            && self.out_now.is_empty()
            && self.evader_active.iter().any(|&a| a)
        {
            // docs/model.md §3: the sub-team whose evader is gone joins the hunt for another.
            let pursuers: Vec<_> = self.pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
            let evaders: Vec<_> = self.evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
            self.allocation = allocate_among_active(
                self.config.allocation.rule,
                &pursuers,
                &evaders,
                &self.evader_active,
            );
            self.reallocated_now = true;
        }
        self.outcome = if !self.out_now.is_empty() {
            Outcome::Failure
        } else if self.evader_active.iter().all(|&a| !a) {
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

    /// The potential-based r_d's gamma_s Phi(s') = -gamma_s beta dis' for every pursuer whose
    /// evader (after any re-allocation) is in the game. Phi(s') is 0 after a termination, so a
    /// success or failure adds nothing; a truncation is not one (the learner bootstraps there).
    fn add_next_potential(&mut self) {
        if matches!(self.outcome, Outcome::Success | Outcome::Failure) {
            return;
        }
        let cfg = &self.config.reward;
        for (i, p) in self.pursuers.iter().enumerate() {
            let j = self.allocation.target[i];
            if self.evader_active[j] {
                let e = &self.evaders[j];
                let dis = distance(p, e);
                self.terms[i].distance -= cfg.shaping_discount * cfg.distance_weight * dis;
            }
        }
    }

    /// eqs. 31-39 for every pursuer; evader activity is still the pre-capture one here.
    fn compute_rewards(&mut self, capture2: f64) {
        let cfg = &self.config.reward;
        let n = self.n();
        for i in 0..n {
            let target = self.allocation.target[i];
            let chased = self.shaping_target[i];
            let p = self.pursuers[i];
            let mut terms = RewardTerms::default();
            if self.evader_active[chased] {
                // Shaping terms only while the pursuer's evader is in the game (docs/model.md §8).
                let e = self.evaders[chased];
                let dis_next = distance(&p, &e);
                terms.distance = match cfg.distance_shaping {
                    DistanceShaping::Difference => distance_term(cfg, self.distance_before[i], dis_next),
                    // -Phi(s); gamma_s Phi(s') is added once the outcome and the allocation
                    // after this step are known (`add_next_potential`).
                    DistanceShaping::Potential => cfg.distance_weight * self.distance_before[i],
                };
                terms.alignment = alignment_term(cfg, self.pursuer_direction[i], &p, &e);
            }
            if self.evader_active[target] && self.captured_now.contains(&target) {
                let credited = match cfg.capture_credit {
                    CaptureCredit::Captor => {
                        let e = self.evaders[target];
                        let dis_next = distance(&p, &e);
                        dis_next * dis_next <= capture2
                    }
                    CaptureCredit::SubTeam => true,
                    CaptureCredit::Team => false,
                };
                if credited {
                    terms.capture = cfg.capture_bonus;
                }
            }
            if cfg.capture_credit == CaptureCredit::Team {
                terms.capture = cfg.capture_bonus * self.captured_now.len() as f64;
            }
            match cfg.exit_penalty_scope {
                ExitPenaltyScope::Own => {
                    if self.out_now.contains(&AgentId::Pursuer(i)) {
                        terms.boundary -= cfg.exit_penalty;
                    }
                    if self.out_now.contains(&AgentId::Evader(target)) {
                        terms.boundary -= cfg.evader_exit_penalty;
                    }
                }
                ExitPenaltyScope::Team => {
                    for who in &self.out_now {
                        terms.boundary -= match who {
                            AgentId::Pursuer(_) => cfg.exit_penalty,
                            AgentId::Evader(_) => cfg.evader_exit_penalty,
                        };
                    }
                }
            }
            let row = &self.pursuer_distance2[i * n..(i + 1) * n];
            let nearest2 = if n < 16 {
                (0..n)
                    .filter(|&k| k != i)
                    .map(|k| row[k])
                    .fold(f64::INFINITY, f64::min)
            } else {
                // Large teams: four running minima instead of one chain of dependent mins.
                min_of(&row[..i]).min(min_of(&row[i + 1..]))
            };
            terms.danger = danger_term(cfg, nearest2.sqrt());
            self.terms[i] = terms;
        }

        // r_team (docs/model.md §8): once per sub-team of two or more, at the first step when all its
        // members are within the team radius of their still-active evader.
        let team2 = self.config.sensing.team_radius.powi(2);
        for j in 0..self.m() {
            if self.team_formed[j] || !self.evader_active[j] {
                continue;
            }
            let e = self.evaders[j];
            let mut members = 0;
            let mut all_close = true;
            for i in self.allocation.pursuers_of(j) {
                members += 1;
                let p = &self.pursuers[i];
                all_close &= (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= team2;
            }
            if members >= 2 && all_close {
                self.team_formed[j] = true;
                for i in 0..n {
                    if self.allocation.target[i] == j {
                        self.terms[i].team = cfg.team_bonus;
                    }
                }
            }
        }

        // A collision is a pair of pursuers coming within the danger distance.
        let danger2 = cfg.danger_distance.powi(2);
        self.collisions_now = 0;
        let mut pair = 0;
        for a in 0..n {
            for b in a + 1..n {
                let close = self.pursuer_distance2[a * n + b] <= danger2;
                if close && !self.close_pairs[pair] {
                    self.collisions_now += 1;
                }
                self.close_pairs[pair] = close;
                pair += 1;
            }
        }
    }

    /// docs/model.md §9 for every evader; activity is still the pre-step one here.
    fn compute_evader_rewards(&mut self) {
        for j in 0..self.m() {
            let events = EvaderStepEvents {
                was_active: self.evader_active[j],
                captured: self.captured_now.contains(&j),
                exited: self.exited_now.contains(&j),
                nearest_before: self.nearest_before[j],
                nearest_after: nearest_pursuer(&self.evaders[j], &self.pursuers),
            };
            self.evader_terms[j] = evader_reward(&self.config.duel, &events);
        }
    }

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
        let split = 2 * self.n();
        if self.config.learned_evaders() {
            self.evader_actions.copy_from_slice(&joint[split..]);
            self.evader_actions_given = true;
        }
        self.advance(&joint[..split]);
    }

    /// Refuses joint actions (pursuers' then, learned, evaders') that `advance_joint` cannot
    /// take; `env` names the batch slot.
    pub(crate) fn check_joint_actions(&self, joint: &[f32], env: usize) -> Result<(), SimError> {
        if joint.len() != 2 * self.joint_agents() {
            return Err(SimError::ActionLength {
                expected: 2 * self.joint_agents(),
                got: joint.len(),
            });
        }
        let split = 2 * self.n();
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

    /// Writes every pursuer's observation (the global state) into `obs`, which must hold
    /// n * obs_dim floats.
    pub fn observations_into(&self, obs: &mut [f32]) -> Result<(), SimError> {
        check_length("obs", self.n() * self.observation_dim(), obs.len())?;
        self.write_observations(obs);
        Ok(())
    }

    /// Writes every pursuer's observation into `obs` (length checked by the callers).
    pub(crate) fn write_observations(&self, obs: &mut [f32]) {
        let input = ObservationInput {
            pursuers: &self.pursuers,
            evaders: &self.evaders,
            evader_active: &self.evader_active,
            target: &self.allocation.target,
            team: &self.allocation.team,
            pursuer_distance2: &self.pursuer_distance2,
            directions: &self.directions,
        };
        write_all_observations(&input, &self.scale, obs);
    }

    /// Every evader's path from the current state as it would fly with no pursuer in the
    /// game: the states after steps 1, 2, .. (the motion of a step, on a copy of the env's
    /// random stream, in the step's evader order), each path ending at the first state
    /// outside the field or after `steps` steps. For straight and curving evaders, whose
    /// manoeuvres ignore the pursuers, these are the paths they fly until a capture (the
    /// reachability bound, `bound.rs`).
    pub(crate) fn evader_paths(&self, steps: u32) -> Vec<Vec<UavState>> {
        let (m, dt) = (self.m(), self.config.episode.dt);
        let (width, height) = (self.config.field.width, self.config.field.height);
        let inside = |s: &UavState| (0.0..=width).contains(&s.x) && (0.0..=height).contains(&s.y);
        let mut rng = self.rng.clone();
        let mut states = self.evaders.clone();
        let mut flying: Vec<bool> = (0..m).map(|j| self.evader_active[j]).collect();
        let mut paths = vec![Vec::new(); m];
        let ctx = EvaderContext {
            pursuers: &[],
            detection_radius: self.config.sensing.detection_radius,
            params: &self.config.evader_strategy,
            limits: &self.evader_limits,
            dt,
        };
        for _ in 0..steps {
            if !flying.iter().any(|&f| f) {
                break;
            }
            let requests: Vec<(f64, f64)> = (0..m)
                .map(|j| {
                    if flying[j] {
                        evader_accelerations(&self.plans[j], &states[j], &ctx, &mut rng)
                    } else {
                        (0.0, 0.0)
                    }
                })
                .collect();
            for j in 0..m {
                if !flying[j] {
                    continue;
                }
                let e = &mut states[j];
                let (_, direction) =
                    step_eq2_with_direction(e, requests[j].0, requests[j].1, &self.evader_limits, dt);
                wrapped_direction(e, direction);
                paths[j].push(*e);
                flying[j] = inside(e);
            }
        }
        paths
    }

    /// The whole environment as JSON text: its config, the episode so far and the random
    /// stream where it stands. [`PursuitEnv::from_snapshot`] makes an environment of it that
    /// steps exactly like this one (Python's pickle and copy use it).
    pub fn snapshot(&self) -> String {
        serde_json::to_string(self).expect("an environment's state serialises")
    }

    /// The environment of a [`PursuitEnv::snapshot`]; text that is not one, or whose config
    /// or buffers do not fit together, is refused with the reason.
    pub fn from_snapshot(text: &str) -> Result<Self, ConfigError> {
        let env: PursuitEnv = serde_json::from_str(text)
            .map_err(|e| ConfigError::Parse(format!("environment snapshot: {e}")))?;
        env.checked()
    }

    /// `self` if its config validates and its buffers, evader indices and limits fit it:
    /// what a deserialised environment must satisfy before it steps.
    pub(crate) fn checked(self) -> Result<Self, ConfigError> {
        let env = self;
        let bad = |why: String| ConfigError::Parse(format!("environment snapshot: {why}"));
        env.config.validate()?;
        // Every buffer must have the length a fresh environment of the config gives it, and
        // every evader index must name an evader.
        let fresh = PursuitEnv::new_validated(env.config.clone());
        let lengths = |e: &PursuitEnv| {
            [
                e.pursuers.len(),
                e.evaders.len(),
                e.evader_active.len(),
                e.plans.len(),
                e.allocation.target.len(),
                e.allocation.team.len(),
                e.allocation.advantage.len(),
                e.team_formed.len(),
                e.close_pairs.len(),
                e.applied.len(),
                e.pursuer_direction.len(),
                e.pursuer_distance2.len(),
                e.directions.len(),
                e.evader_requests.len(),
                e.distance_before.len(),
                e.shaping_target.len(),
                e.terms.len(),
                e.evader_actions.len(),
                e.evader_terms.len(),
                e.nearest_before.len(),
            ]
        };
        if lengths(&env) != lengths(&fresh) {
            return Err(bad(format!(
                "buffer lengths {:?} do not fit the config's {:?}",
                lengths(&env),
                lengths(&fresh)
            )));
        }
        let m = env.m();
        let indices = env
            .allocation
            .target
            .iter()
            .chain(&env.shaping_target)
            .chain(&env.captured_now)
            .chain(&env.exited_now);
        if let Some(j) = indices.copied().find(|&j| j >= m) {
            return Err(bad(format!("evader index {j} with {m} evaders")));
        }
        if env.pursuer_limits != fresh.pursuer_limits
            || env.evader_limits != fresh.evader_limits
            || env.scale != fresh.scale
        {
            return Err(bad(
                "limits or observation scales that are not the config's".into()
            ));
        }
        Ok(env)
    }

    /// A read-only view of the current state, what scripted policies act on.
    pub fn view(&self) -> StateView<'_> {
        StateView {
            config: &self.config,
            t: self.t,
            pursuers: &self.pursuers,
            evaders: &self.evaders,
            evader_active: &self.evader_active,
            allocation: &self.allocation,
            pursuer_limits: &self.pursuer_limits,
            evader_limits: &self.evader_limits,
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

    /// Places the UAVs by hand (tests and what-if studies); the allocation is recomputed.
    /// States must be finite with speeds in their side's range.
    pub fn set_states(
        &mut self,
        pursuers: &[UavState],
        evaders: &[UavState],
        strategies: &[EvaderStrategy],
    ) -> Result<(), SimError> {
        check_length("pursuer states", self.n(), pursuers.len())?;
        check_length("evader states", self.m(), evaders.len())?;
        check_length("evader strategies", self.m(), strategies.len())?;
        let sides = [
            (pursuers, &self.pursuer_limits, 'p'),
            (evaders, &self.evader_limits, 'e'),
        ];
        for (states, limits, letter) in sides {
            for (k, u) in states.iter().enumerate() {
                let bad = |reason: String| SimError::InvalidState {
                    agent: format!("{letter}{k}"),
                    reason,
                };
                if ![u.x, u.y, u.v, u.heading].iter().all(|x| x.is_finite()) {
                    return Err(bad(format!("{u:?} has a non-finite number")));
                }
                // Within ten field limits: far enough to place a UAV outside on purpose,
                // near enough that the allocation's costs stay finite.
                let reach = 10.0 * crate::config::limits::MAX_FIELD_SIDE;
                if u.x.abs() > reach || u.y.abs() > reach || u.heading.abs() > 1e6 {
                    return Err(bad(format!(
                        "{u:?} is beyond {reach} m from the origin or turned beyond 1e6 rad"
                    )));
                }
                if u.v < limits.speed[0] || u.v > limits.speed[1] {
                    return Err(bad(format!(
                        "speed {} outside [{}, {}]",
                        u.v, limits.speed[0], limits.speed[1]
                    )));
                }
            }
        }
        self.pursuers.copy_from_slice(pursuers);
        self.evaders.copy_from_slice(evaders);
        for (plan, (e, &s)) in self.plans.iter_mut().zip(evaders.iter().zip(strategies)) {
            *plan = EvaderPlan::new(s, e);
        }
        let p: Vec<_> = pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
        let e: Vec<_> = evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
        self.allocation = allocate(self.config.allocation.rule, &p, &e);
        pursuer_distances2(&self.pursuers, &mut self.pursuer_distance2);
        heading_directions(&self.pursuers, &self.evaders, &mut self.directions);
        self.evader_active.fill(true);
        self.team_formed.fill(false);
        self.close_pairs.fill(false);
        self.t = 0;
        self.outcome = Outcome::Running;
        Ok(())
    }
}

/// Euclidean distance between two UAVs.
fn distance(a: &UavState, b: &UavState) -> f64 {
    ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt()
}

/// The first NaN or infinite component of `actions`, as the error naming its UAV.
fn first_non_finite(actions: &[f32], env: usize, agent: fn(usize) -> AgentId) -> Result<(), SimError> {
    match actions.iter().position(|a| !a.is_finite()) {
        None => Ok(()),
        Some(k) => Err(SimError::NonFiniteAction {
            env,
            agent: agent(k / 2).to_string(),
            component: if k % 2 == 0 { "a_v" } else { "a_alpha" },
            value: actions[k],
        }),
    }
}

fn check_length(what: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    if expected == got {
        Ok(())
    } else {
        Err(SimError::Length { what, expected, got })
    }
}

/// Wraps `uav`'s heading to (-pi, pi] and returns (sin, cos) of the wrapped heading: eq. 2's
/// own (sin, cos) when wrapping left the heading as it was (nearly always), so that the
/// observation's direction is bit for bit what evaluating it again would give.
fn wrapped_direction(uav: &mut UavState, direction: (f64, f64)) -> (f64, f64) {
    let wrapped = wrap_angle(uav.heading);
    if wrapped == uav.heading {
        direction
    } else {
        uav.heading = wrapped;
        wrapped.sin_cos()
    }
}

/// A spawn inside the field shrunk by the side's margin; heading toward the centre plus a
/// uniform deviation of at most the side's spread; speed uniform in its range.
fn spawn(side: &SideConfig, width: f64, height: f64, rng: &mut ChaCha8Rng) -> UavState {
    let margin = side.spawn_margin;
    let x = rng.random_range(margin..=width - margin);
    let y = rng.random_range(margin..=height - margin);
    let spread = side.heading_spread_deg.to_radians();
    let to_centre = (height * 0.5 - y).atan2(width * 0.5 - x);
    let heading = if spread >= PI {
        rng.random_range(-PI..PI)
    } else {
        to_centre + rng.random_range(-spread..=spread)
    };
    let [lo, hi] = side.speed_range;
    let v = if hi > lo { rng.random_range(lo..=hi) } else { lo };
    UavState { x, y, v, heading }
}

fn draw_strategy(config: &ScenarioConfig, rng: &mut ChaCha8Rng) -> EvaderStrategy {
    match config.evader_strategy.kind {
        StrategyChoice::Straight => EvaderStrategy::Straight,
        StrategyChoice::Curve => EvaderStrategy::Curve,
        StrategyChoice::Intelligent => EvaderStrategy::Intelligent,
        StrategyChoice::Mix => {
            let w = config.evader_strategy.mix_weights;
            let mut u = rng.random_range(0.0..w.iter().sum::<f64>());
            for (k, &wk) in w.iter().enumerate() {
                if u < wk {
                    return EvaderStrategy::ALL[k];
                }
                u -= wk;
            }
            EvaderStrategy::ALL[w.iter().rposition(|&x| x > 0.0).unwrap_or(0)]
        }
    }
}

/// The smallest value of `values` (infinity when empty), over four running minima so the
/// loop is not one long chain of dependent `min`s. The minimum of non-NaN numbers does not
/// depend on the order they are taken in, so the result is the sequential fold's.
#[inline(always)]
fn min_of(values: &[f64]) -> f64 {
    let mut lanes = [f64::INFINITY; 4];
    let mut chunks = values.chunks_exact(4);
    for c in &mut chunks {
        for (l, &v) in lanes.iter_mut().zip(c) {
            *l = l.min(v);
        }
    }
    let tail = chunks.remainder().iter().fold(f64::INFINITY, |a, &v| a.min(v));
    lanes.iter().fold(tail, |a, &l| a.min(l))
}
