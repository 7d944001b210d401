//! A batch of B environments stepped in one call, with auto-reset, writing flat
//! preallocated buffers (no allocation per step). Environments are independent, so the
//! batch is stepped in parallel over rayon's current pool and the result does not depend on
//! the thread count.
//!
//! In the two-sided game (`evaders.policy = "learned"`, docs/model.md §9) every buffer has a
//! row per agent, the n pursuers then the m evaders ("the joint layout"): observations
//! padded with zeros to the longer of the two sides' lengths, actions and rewards per agent,
//! so that a learner sees one batch of n + m agents.

use crate::config::ScenarioConfig;
use crate::dynamics::ACTION_DIM;
use crate::env::{Outcome, PursuitEnv};
use crate::error::ConfigError;
use crate::error::SimError;
use crate::policy::Policy;
use crate::seed::derive_seed;
use crate::state::StateView;
use crate::step_pool::StepPool;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Environments per rayon task: enough work per task to amortise scheduling.
const MIN_ENVS_PER_TASK: usize = 32;

#[derive(serde::Serialize, serde::Deserialize)]
struct Slot {
    env: PursuitEnv,
    /// Draws each new episode's seed for this slot.
    #[serde(with = "crate::seed::rng_state")]
    seeds: ChaCha8Rng,
    /// When an episode ends: reset in the same step, or at the next one.
    #[serde(default)]
    autoreset: Autoreset,
    /// Under `Autoreset::NextStep`: the episode ended at the last step; the next step resets.
    #[serde(default)]
    pending_reset: bool,
}

/// When a `VecEnv` starts the next episode of an env whose episode ended (gymnasium's
/// autoreset modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Autoreset {
    /// In the same step: the step's observation is the next episode's first, the ended one's
    /// last is in `final_observations` (the default).
    #[default]
    SameStep,
    /// At the next step: the step's observation is the ended episode's last; the next step
    /// ignores that env's action, starts its next episode, and returns its first observation
    /// with zero rewards and no termination.
    NextStep,
}

/// The config every environment of a batch being rebuilt must share: the first one's.
fn v_config<'a>(slots: &'a [Slot], env: &'a PursuitEnv) -> &'a ScenarioConfig {
    slots.first().map_or(env.config(), |s| s.env.config())
}

/// Most environments in one VecEnv.
pub const MAX_BATCH: usize = 1 << 20;
/// Most floats in one VecEnv's observation buffer (B x n x obs_dim): 256 Mi floats, 1 GiB,
/// so that its two observation buffers stay within a few GB.
pub const MAX_OBSERVATION_FLOATS: usize = 1 << 28;

/// B environments with flat buffers laid out env-major, read through slices.
///
/// ```
/// use pursuit_sim::{ScenarioConfig, VecEnv};
///
/// let mut envs = VecEnv::new(&ScenarioConfig::paper(4, 2), 16, 1).unwrap();
/// let actions = vec![0.5f32; envs.batch() * envs.n() * 2];
/// for _ in 0..100 {
///     envs.step(&actions).unwrap(); // ended episodes are reset in the same call
/// }
/// assert_eq!(envs.observations().len(), 16 * 4 * envs.observation_dim());
/// assert_eq!(envs.rewards().len(), 16 * 4);
/// ```
#[derive(serde::Serialize, serde::Deserialize)]
pub struct VecEnv {
    slots: Vec<Slot>,
    n: usize,
    obs_dim: usize,
    observations: Vec<f32>,
    final_observations: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    outcomes: Vec<Outcome>,
    captures: Vec<u32>,
    collisions: Vec<u32>,
    /// Evaders the wall caught at the last step (the two-sided game), B.
    #[serde(default)]
    exits: Vec<u32>,
}

impl VecEnv {
    /// B environments of a validated scenario; slot b's episode seeds come from a stream
    /// seeded by (`seed`, b). The first episodes are reset at once. `batch` must be in
    /// 1..=`MAX_BATCH`, with B x n x obs_dim at most `MAX_OBSERVATION_FLOATS`.
    pub fn new(config: &ScenarioConfig, batch: usize, seed: u64) -> Result<Self, ConfigError> {
        let prototype = PursuitEnv::new(config.clone())?;
        if batch == 0 || batch > MAX_BATCH {
            return Err(ConfigError::Invalid {
                key: "batch".into(),
                value: batch.to_string(),
                reason: format!("must be in 1..={MAX_BATCH}"),
            });
        }
        let (n, obs_dim) = (prototype.joint_agents(), prototype.joint_observation_dim());
        if batch.saturating_mul(n * obs_dim) > MAX_OBSERVATION_FLOATS {
            return Err(ConfigError::Invalid {
                key: "batch".into(),
                value: batch.to_string(),
                reason: format!(
                    "{batch} x {n} pursuers x {obs_dim} observation floats exceeds the limit of {MAX_OBSERVATION_FLOATS}"
                ),
            });
        }
        let slots = (0..batch)
            .map(|b| Slot {
                env: prototype.clone(),
                seeds: ChaCha8Rng::seed_from_u64(derive_seed(seed, b as u64)),
                autoreset: Autoreset::SameStep,
                pending_reset: false,
            })
            .collect();
        let mut v = VecEnv {
            slots,
            n,
            obs_dim,
            observations: vec![0.0; batch * n * obs_dim],
            final_observations: vec![0.0; batch * n * obs_dim],
            rewards: vec![0.0; batch * n],
            terminated: vec![false; batch],
            truncated: vec![false; batch],
            outcomes: vec![Outcome::Running; batch],
            captures: vec![0; batch],
            collisions: vec![0; batch],
            exits: vec![0; batch],
        };
        let per_env = n * obs_dim;
        for (slot, obs) in v.slots.iter_mut().zip(v.observations.chunks_exact_mut(per_env)) {
            let episode_seed = slot.seeds.next_u64();
            slot.env.reset_joint_into(episode_seed, obs);
        }
        Ok(v)
    }

    /// Observations, B x n x obs_dim; after an auto-reset, the new episode's first ones.
    pub fn observations(&self) -> &[f32] {
        &self.observations
    }

    /// Final observations of episodes that ended at the last step, B x n x obs_dim; only
    /// slots with `terminated` or `truncated` set hold meaningful values.
    pub fn final_observations(&self) -> &[f32] {
        &self.final_observations
    }

    /// Rewards of the last step, B x n.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// The episode ended by success or failure at the last step, B.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// The episode hit the step limit at the last step, B.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// The outcome of the last step, B.
    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    /// Evaders captured at the last step, B.
    pub fn captures(&self) -> &[u32] {
        &self.captures
    }

    /// Pursuer pairs that came within the danger distance at the last step, B.
    pub fn collisions(&self) -> &[u32] {
        &self.collisions
    }

    /// Evaders the wall caught at the last step (the two-sided game; 0 otherwise), B.
    pub fn exits(&self) -> &[u32] {
        &self.exits
    }

    /// Pursuers per environment (the first rows of the joint layout).
    pub fn pursuers(&self) -> usize {
        self.slots[0].env.n()
    }

    /// The evaders are agents too: the batch is in the two-sided game's joint layout.
    pub fn learned_evaders(&self) -> bool {
        self.slots[0].env.config().learned_evaders()
    }

    /// Number of environments B.
    pub fn batch(&self) -> usize {
        self.slots.len()
    }

    /// Agents per environment: the n pursuers, plus the m evaders in the two-sided game.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Observation length per agent (in the two-sided game, the longer side's; shorter rows
    /// are padded with zeros).
    pub fn observation_dim(&self) -> usize {
        self.obs_dim
    }

    /// The whole batch as JSON text: every environment, every slot's seed stream and the last
    /// step's outputs. [`VecEnv::from_snapshot`] makes a batch of it that steps exactly like
    /// this one.
    pub fn snapshot(&self) -> String {
        serde_json::to_string(self).expect("a batch's state serialises")
    }

    /// The batch of a [`VecEnv::snapshot`]; text that is not one, or whose environments or
    /// buffers do not fit together, is refused with the reason.
    pub fn from_snapshot(text: &str) -> Result<Self, ConfigError> {
        let bad = |why: String| ConfigError::Parse(format!("batch snapshot: {why}"));
        let mut v: VecEnv = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
        let batch = v.slots.len();
        if v.exits.is_empty() {
            // A snapshot from before the two-sided game: no evader ever exited into it.
            v.exits = vec![0; batch];
        }
        if batch == 0 || batch > MAX_BATCH {
            return Err(bad(format!("{batch} environments, expected 1..={MAX_BATCH}")));
        }
        // Each environment is checked as a snapshot of its own is, and against the first's config.
        let mut slots = Vec::with_capacity(batch);
        for slot in v.slots {
            let env = slot.env.checked()?;
            if env.config() != v_config(&slots, &env) {
                return Err(bad("environments of different configs".into()));
            }
            slots.push(Slot { env, ..slot });
        }
        let (n, obs_dim) = (slots[0].env.joint_agents(), slots[0].env.joint_observation_dim());
        let lengths = [
            v.observations.len(),
            v.final_observations.len(),
            v.rewards.len(),
            v.terminated.len(),
            v.truncated.len(),
            v.outcomes.len(),
            v.captures.len(),
            v.collisions.len(),
            v.exits.len(),
        ];
        let want = [
            batch * n * obs_dim,
            batch * n * obs_dim,
            batch * n,
            batch,
            batch,
            batch,
            batch,
            batch,
            batch,
        ];
        if (v.n, v.obs_dim, lengths) != (n, obs_dim, want) {
            return Err(bad(format!(
                "buffers {lengths:?} do not fit {batch} x {n} pursuers x {obs_dim}"
            )));
        }
        Ok(VecEnv { slots, ..v })
    }

    /// The same batch, starting the next episode of an ended env `autoreset` (in the same
    /// step, the default, or at the next one).
    pub fn with_autoreset(mut self, autoreset: Autoreset) -> Self {
        for slot in &mut self.slots {
            slot.autoreset = autoreset;
        }
        self
    }

    /// When the batch starts the next episode of an ended env.
    pub fn autoreset(&self) -> Autoreset {
        self.slots[0].autoreset
    }

    /// Environment b (for its state, allocation and events).
    pub fn env(&self, b: usize) -> &PursuitEnv {
        &self.slots[b].env
    }

    /// A read-only view of environment b's state, what scripted policies act on.
    pub fn view(&self, b: usize) -> StateView<'_> {
        self.slots[b].env.view()
    }

    /// Fills `actions` (B x n x 2) with `policy`'s actions for every environment, from its
    /// state and its current observations, environment by environment.
    pub fn act_with(&self, policy: &mut dyn Policy, actions: &mut [f32]) -> Result<(), SimError> {
        if self.learned_evaders() {
            return Err(SimError::EvaderActionsMissing);
        }
        let per_env = self.n * ACTION_DIM;
        if actions.len() != self.slots.len() * per_env {
            return Err(SimError::Length {
                what: "actions (batch x n x 2)",
                expected: self.slots.len() * per_env,
                got: actions.len(),
            });
        }
        let per_obs = self.n * self.obs_dim;
        for (b, chunk) in actions.chunks_exact_mut(per_env).enumerate() {
            policy.act(
                &self.view(b),
                &self.observations[b * per_obs..(b + 1) * per_obs],
                chunk,
            );
        }
        Ok(())
    }

    /// Steps all B environments with `actions` (B x n x 2 normalised numbers), resetting
    /// those whose episode ends, in parallel over rayon's current pool. Every action is
    /// checked before anything moves, so a bad action leaves the batch untouched.
    pub fn step(&mut self, actions: &[f32]) -> Result<(), SimError> {
        self.check(actions)?;
        let batch = self.batch();
        let sizes: Vec<usize> = (0..batch)
            .step_by(MIN_ENVS_PER_TASK)
            .map(|start| MIN_ENVS_PER_TASK.min(batch - start))
            .collect();
        let mut parts = self.parts(actions, &sizes);
        parts.par_iter_mut().for_each(|part| part.step());
        Ok(())
    }

    /// `step` on the calling thread alone, with no thread pool involved: the same numbers,
    /// without the hand-off to a pool worker that costs a one-thread caller on every call.
    pub fn step_on_this_thread(&mut self, actions: &[f32]) -> Result<(), SimError> {
        self.check(actions)?;
        let batch = self.batch();
        let mut parts = self.parts(actions, &[batch]);
        parts[0].step();
        Ok(())
    }

    /// `step` on `pool`'s threads: the batch is cut into one contiguous share of
    /// environments per thread. The same numbers as `step`; faster than rayon when a batch is
    /// stepped in a tight loop, since the pool's threads spin between calls instead of
    /// sleeping (`step_pool.rs`).
    pub fn step_on(&mut self, actions: &[f32], pool: &StepPool) -> Result<(), SimError> {
        self.check(actions)?;
        let (batch, threads) = (self.batch(), pool.threads());
        let sizes: Vec<usize> = (0..threads)
            .map(|k| (k + 1) * batch / threads - k * batch / threads)
            .collect();
        let mut parts = self.parts(actions, &sizes);
        pool.run(&mut parts, &|part: &mut StepPart<'_>| part.step());
        Ok(())
    }

    /// The batch cut into consecutive shares of `sizes` environments.
    fn parts<'a>(&'a mut self, actions: &'a [f32], sizes: &[usize]) -> Vec<StepPart<'a>> {
        let (n, per_obs) = (self.n, self.n * self.obs_dim);
        let mut rest = StepPart {
            n,
            per_obs,
            slots: &mut self.slots,
            actions,
            obs: &mut self.observations,
            final_obs: &mut self.final_observations,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            outcomes: &mut self.outcomes,
            captures: &mut self.captures,
            collisions: &mut self.collisions,
            exits: &mut self.exits,
        };
        let mut parts = Vec::with_capacity(sizes.len());
        for &size in sizes {
            let (head, tail) = rest.split(size);
            parts.push(head);
            rest = tail;
        }
        parts
    }

    /// Refuses a wrong-length batch or any bad action before anything moves.
    fn check(&self, actions: &[f32]) -> Result<(), SimError> {
        let per_action = self.n * ACTION_DIM;
        if actions.len() != self.batch() * per_action {
            return Err(SimError::ActionLength {
                expected: self.batch() * per_action,
                got: actions.len(),
            });
        }
        for (b, (slot, a)) in self
            .slots
            .iter()
            .zip(actions.chunks_exact(per_action))
            .enumerate()
        {
            // A slot about to start its next episode ignores its action (gymnasium's
            // next-step autoreset).
            if !slot.pending_reset {
                slot.env.check_joint_actions(a, b)?;
            }
        }
        Ok(())
    }
}

/// A contiguous share of the batch: its slots, actions and buffers.
struct StepPart<'a> {
    n: usize,
    per_obs: usize,
    slots: &'a mut [Slot],
    actions: &'a [f32],
    obs: &'a mut [f32],
    final_obs: &'a mut [f32],
    rewards: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    outcomes: &'a mut [Outcome],
    captures: &'a mut [u32],
    collisions: &'a mut [u32],
    exits: &'a mut [u32],
}

impl<'a> StepPart<'a> {
    /// The first `envs` environments, and the rest.
    fn split(self, envs: usize) -> (StepPart<'a>, StepPart<'a>) {
        let (n, per_obs) = (self.n, self.per_obs);
        let (slots, slots_rest) = self.slots.split_at_mut(envs);
        let (actions, actions_rest) = self.actions.split_at(envs * n * ACTION_DIM);
        let (obs, obs_rest) = self.obs.split_at_mut(envs * per_obs);
        let (final_obs, final_rest) = self.final_obs.split_at_mut(envs * per_obs);
        let (rewards, rewards_rest) = self.rewards.split_at_mut(envs * n);
        let (terminated, terminated_rest) = self.terminated.split_at_mut(envs);
        let (truncated, truncated_rest) = self.truncated.split_at_mut(envs);
        let (outcomes, outcomes_rest) = self.outcomes.split_at_mut(envs);
        let (captures, captures_rest) = self.captures.split_at_mut(envs);
        let (collisions, collisions_rest) = self.collisions.split_at_mut(envs);
        let (exits, exits_rest) = self.exits.split_at_mut(envs);
        (
            StepPart {
                n,
                per_obs,
                slots,
                actions,
                obs,
                final_obs,
                rewards,
                terminated,
                truncated,
                outcomes,
                captures,
                collisions,
                exits,
            },
            StepPart {
                n,
                per_obs,
                slots: slots_rest,
                actions: actions_rest,
                obs: obs_rest,
                final_obs: final_rest,
                rewards: rewards_rest,
                terminated: terminated_rest,
                truncated: truncated_rest,
                outcomes: outcomes_rest,
                captures: captures_rest,
                collisions: collisions_rest,
                exits: exits_rest,
            },
        )
    }

    /// Steps every environment of this share, in order.
    fn step(&mut self) {
        let (n, per_obs) = (self.n, self.per_obs);
        for (b, (slot, a)) in self
            .slots
            .iter_mut()
            .zip(self.actions.chunks_exact(n * ACTION_DIM))
            .enumerate()
        {
            slot.step(
                a,
                SlotOut {
                    obs: &mut self.obs[b * per_obs..(b + 1) * per_obs],
                    final_obs: &mut self.final_obs[b * per_obs..(b + 1) * per_obs],
                    rewards: &mut self.rewards[b * n..(b + 1) * n],
                    terminated: &mut self.terminated[b],
                    truncated: &mut self.truncated[b],
                    outcome: &mut self.outcomes[b],
                    captures: &mut self.captures[b],
                    collisions: &mut self.collisions[b],
                    exits: &mut self.exits[b],
                },
            );
        }
    }
}

/// One slot's share of the batch buffers.
struct SlotOut<'a> {
    obs: &'a mut [f32],
    final_obs: &'a mut [f32],
    rewards: &'a mut [f32],
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    outcome: &'a mut Outcome,
    captures: &'a mut u32,
    collisions: &'a mut u32,
    exits: &'a mut u32,
}

impl Slot {
    /// Advances this slot's env by checked actions `a`, resetting it if its episode ends (or,
    /// under `Autoreset::NextStep`, resetting it instead of advancing after an ended one).
    fn step(&mut self, a: &[f32], out: SlotOut<'_>) {
        let env = &mut self.env;
        if self.pending_reset {
            self.pending_reset = false;
            let episode_seed = self.seeds.next_u64();
            env.reset_joint_into(episode_seed, out.obs);
            out.rewards.fill(0.0);
            *out.outcome = Outcome::Running;
            (*out.terminated, *out.truncated) = (false, false);
            (*out.captures, *out.collisions, *out.exits) = (0, 0, 0);
            return;
        }
        env.advance_joint(a);
        env.write_joint_rewards(out.rewards);
        let outcome = env.outcome();
        *out.outcome = outcome;
        *out.terminated = outcome.terminated();
        *out.truncated = outcome.truncated();
        *out.captures = env.captured_now().len() as u32;
        *out.collisions = env.collisions_now() as u32;
        *out.exits = env.exited_now().len() as u32;
        if outcome.is_done() {
            env.write_joint_observations(out.final_obs);
            match self.autoreset {
                Autoreset::SameStep => {
                    let episode_seed = self.seeds.next_u64();
                    env.reset_joint_into(episode_seed, out.obs);
                }
                Autoreset::NextStep => {
                    out.obs.copy_from_slice(out.final_obs);
                    self.pending_reset = true;
                }
            }
        } else {
            env.write_joint_observations(out.obs);
        }
    }
}
