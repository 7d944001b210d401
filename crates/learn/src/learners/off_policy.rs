//! MADDPG and M3DDPG (docs/model.md §7, eqs. 20-28) as the run trains them: every
//! environment of a `VecEnv` steps with the actors plus Gaussian exploration noise (linear
//! decay, eq. M4 of docs/model.md) after a warm-up of uniform random steps; transitions enter
//! the replay buffer as n-step returns (`data/nstep.rs`, eq. M3); the learner takes an update
//! round every `update_every` env steps. Its periodic evaluation flies the deterministic
//! actors against the run's manoeuvre.
//!
//! The same collection serves PSO-M3DDPG's learner episodes (`pso_m3ddpg.rs`), the two-sided
//! learner (`two_sided.rs`) and a best response (`best_response.rs`), which keeps one side
//! frozen: that side flies its deterministic actions while the other explores. What those
//! wrappers use of it, and nothing else:
//! - the [`Learner`] methods (`fresh`, `resume`, `advance`, `evaluate`, `save`, `to_device`);
//! - [`OffPolicy::learner`] and `learner_mut`: the networks;
//! - `freeze`: one side fixed, or flown by a mixture of other runs' teams;
//! - for PSO-M3DDPG, which flies its population between the learner's steps, a step in
//!   pieces through `in_pieces()` ([`StepInPieces`]): `advance_step` (with `mid_step` and
//!   `take_finished` for the episodes it ended), `store_flown` (the population's transitions
//!   into the buffer), `train_for` (update rounds) and `row_stats` (the noise and losses an
//!   episode row reports);
//! - `check_buffer_memory`, to refuse a buffer too large before anything is allocated.
//!
//! Checkpoint layout: every network set `s` under `learner.net{s}.{actor, critic,
//! target_actor, target_critic, actor_opt, critic_opt}` (and `critic2`, `target_critic2`,
//! `critic2_opt` with a twin critic); `learner.net{s}.actor` is where every learner keeps its
//! actors, so evaluation reads any run the same way.

use crate::algorithms::m3ddpg::{M3ddpg, ACTION_DIM};
use crate::data::noise::standard_normal;
use crate::data::nstep::NStepAccumulator;
use crate::data::replay::{Batch, ReplayBuffer, TransitionLayout};
use crate::error::{LearnError, Result};
use crate::parts::behaviour_clone::initial_actor;
use crate::run::checkpoint::{put_adam, put_network, take_adam, take_network, CheckpointMeta, TensorMap};
use crate::run::core::RunCore;
use crate::run::core::{EpisodeEnd, LearnerMeta, Losses};
use crate::run::evaluation::periodic_eval;
use crate::run::learner::{Evaluation, Learner, Pause};
use crate::run::mixture::Mixture;
use pursuit_runs::config::Algorithm;
use pursuit_runs::logging::EpisodeRow;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::Side;
use pursuit_sim::VecEnv;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::Path;

/// Most memory the replay buffer may take (it is allocated whole at the start).
pub const MAX_BUFFER_BYTES: u64 = 4 << 30;

/// Running sums of update statistics between two log rows.
#[derive(Default)]
struct LossSums {
    critic: f64,
    critic_count: u64,
    actor: f64,
    actor_count: u64,
    q: f64,
}

impl LossSums {
    /// The means since the last row (critic loss, actor loss, Q), and a fresh start.
    fn take(&mut self) -> Losses {
        let l = std::mem::take(self);
        let mean = |sum: f64, count: u64| (count > 0).then(|| sum / count as f64);
        [
            mean(l.critic, l.critic_count),
            mean(l.actor, l.actor_count),
            mean(l.q, l.critic_count),
        ]
    }
}

/// An off-policy learner (MADDPG or M3DDPG) with its replay buffer and environments.
pub struct OffPolicy {
    learner: M3ddpg,
    buffer: ReplayBuffer,
    nstep: NStepAccumulator,
    /// For whole episodes flown elsewhere (PSO-M3DDPG's members).
    flown_nstep: NStepAccumulator,
    vec_env: VecEnv,
    /// Every agent's return so far in each environment's episode.
    returns: Vec<f64>,
    captures: Vec<u32>,
    /// Evaders the wall caught in each environment's episode so far (the two-sided game).
    exits: Vec<u32>,
    losses: LossSums,
    update_credit: u64,
    actions: Vec<f32>,
    state: Vec<f32>,
    batch: Batch,
    /// The side an exploit run keeps fixed.
    frozen: Option<Side>,
    /// A frozen side flown by a mixture of trained actors instead of the learner's set, and
    /// the member each environment's episode drew (a league's best response).
    opponent: Option<(Mixture, Vec<usize>)>,
    /// Environments whose episode ended in the current step, and how many are logged.
    ended: Vec<usize>,
    ended_done: usize,
    /// Inside a step: its ended episodes are being logged.
    mid_step: bool,
    /// Global returns of the episodes logged since the last `take_finished`.
    finished: Vec<f64>,
}

/// The replay row layout of a scenario: global state, joint action, per-agent rewards (in
/// the two-sided game, the joint layout's n + m agents).
pub fn transition_layout(scenario: &pursuit_sim::ScenarioConfig) -> TransitionLayout {
    let n = scenario.joint_agents();
    TransitionLayout {
        state: n * scenario.joint_observation_dim(),
        action: n * ACTION_DIM,
        agents: n,
    }
}

/// Refuses a replay buffer above `MAX_BUFFER_BYTES`, before anything is written.
pub(crate) fn check_buffer_memory(run: &RunConfig) -> Result<()> {
    let layout = transition_layout(&run.scenario);
    let bytes = run.train.buffer_capacity as u64 * layout.row_len() as u64 * 4;
    if bytes > MAX_BUFFER_BYTES {
        return Err(LearnError::config(
            "train.buffer_capacity",
            run.train.buffer_capacity,
            &format!(
                "{} transitions of {} floats need {:.1} GiB, above the limit of {} GiB",
                run.train.buffer_capacity,
                layout.row_len(),
                bytes as f64 / (1u64 << 30) as f64,
                MAX_BUFFER_BYTES >> 30
            ),
        ));
    }
    Ok(())
}

/// A learner for the run's agents with the run's network sizes: the pursuers, all on one
/// side, or in the two-sided game the pursuers (side 0) and the learned evaders (side 1)
/// of the joint layout.
pub(crate) fn build_learner(run: &RunConfig, algorithm: Algorithm, rng: &mut ChaCha8Rng) -> Result<M3ddpg> {
    let sides = run.scenario.agent_sides();
    let obs_dim = run.scenario.joint_observation_dim();
    M3ddpg::new(algorithm, &sides, obs_dim, &run.train, rng)
}

/// The resolved config, the algorithm and the off-policy learner (networks and optimisers)
/// a checkpoint holds; `path` names it in errors.
pub fn learner_from_checkpoint(
    tensors: &TensorMap,
    meta: &CheckpointMeta,
    path: &Path,
) -> Result<(RunConfig, Algorithm, M3ddpg)> {
    let algorithm = Algorithm::parse(&meta.algorithm)
        .ok_or_else(|| LearnError::checkpoint(path, format!("unknown algorithm `{}`", meta.algorithm)))?;
    if algorithm == Algorithm::Mappo {
        return Err(LearnError::checkpoint(
            path,
            "it holds a MAPPO learner (an actor and a value function), not an off-policy learner with critics",
        ));
    }
    let run = RunConfig::from_toml_str(&meta.config)?;
    // The networks are overwritten from the checkpoint; the stream only sizes them.
    let mut learner = build_learner(&run, algorithm, &mut ChaCha8Rng::seed_from_u64(0))?;
    take_learner(tensors, meta, &mut learner, path)?;
    Ok((run, algorithm, learner))
}

/// Adds every network and optimiser of `learner` under `learner.net{s}.*`.
fn put_learner(map: &mut TensorMap, learner: &M3ddpg) -> Result<Vec<(u64, u64)>> {
    let mut steps = Vec::new();
    for (s, set) in learner.nets().iter().enumerate() {
        let p = format!("learner.net{s}");
        put_network(map, &format!("{p}.actor"), &set.actor)?;
        put_network(map, &format!("{p}.critic"), &set.critic)?;
        put_network(map, &format!("{p}.target_actor"), &set.target_actor)?;
        put_network(map, &format!("{p}.target_critic"), &set.target_critic)?;
        put_adam(map, &format!("{p}.actor_opt"), &set.actor_opt)?;
        put_adam(map, &format!("{p}.critic_opt"), &set.critic_opt)?;
        if let (Some(c2), Some(t2), Some(o2)) = (&set.critic2, &set.target_critic2, &set.critic2_opt) {
            put_network(map, &format!("{p}.critic2"), c2)?;
            put_network(map, &format!("{p}.target_critic2"), t2)?;
            put_adam(map, &format!("{p}.critic2_opt"), o2)?;
        }
        steps.push((set.actor_opt.t, set.critic_opt.t));
    }
    Ok(steps)
}

/// Restores `learner` (built from the same config) from a checkpoint's tensors.
fn take_learner(map: &TensorMap, meta: &CheckpointMeta, learner: &mut M3ddpg, path: &Path) -> Result<()> {
    if meta.agents != learner.n() || meta.nets != learner.nets().len() || meta.adam_steps.len() != meta.nets {
        return Err(LearnError::checkpoint(
            path,
            format!(
                "it holds {} agents in {} network sets, the config has {} in {}",
                meta.agents,
                meta.nets,
                learner.n(),
                learner.nets().len()
            ),
        ));
    }
    learner.set_updates(meta.updates);
    for (s, set) in learner.nets_mut().iter_mut().enumerate() {
        let p = format!("learner.net{s}");
        take_network(map, &format!("{p}.actor"), &set.actor, path)?;
        take_network(map, &format!("{p}.critic"), &set.critic, path)?;
        take_network(map, &format!("{p}.target_actor"), &set.target_actor, path)?;
        take_network(map, &format!("{p}.target_critic"), &set.target_critic, path)?;
        let (actor_steps, critic_steps) = meta.adam_steps[s];
        take_adam(
            map,
            &format!("{p}.actor_opt"),
            &mut set.actor_opt,
            actor_steps,
            path,
        )?;
        take_adam(
            map,
            &format!("{p}.critic_opt"),
            &mut set.critic_opt,
            critic_steps,
            path,
        )?;
        if let (Some(c2), Some(t2), Some(o2)) = (&set.critic2, &set.target_critic2, &mut set.critic2_opt) {
            take_network(map, &format!("{p}.critic2"), c2, path)?;
            take_network(map, &format!("{p}.target_critic2"), t2, path)?;
            take_adam(map, &format!("{p}.critic2_opt"), o2, critic_steps, path)?;
        }
    }
    Ok(())
}

impl OffPolicy {
    /// The learner with the run's buffer and environments (at the run's counters).
    pub(crate) fn assemble(core: &RunCore, learner: M3ddpg) -> Result<Self> {
        let run = &core.run;
        let n = run.scenario.joint_agents();
        let obs_dim = learner.obs_dim();
        let envs = run.train.envs;
        let train = &run.train;
        Ok(OffPolicy {
            buffer: ReplayBuffer::new(transition_layout(&run.scenario), train.buffer_capacity),
            nstep: NStepAccumulator::new(envs, train.n_step, train.gamma, train.reward_scale),
            flown_nstep: NStepAccumulator::new(1, train.n_step, train.gamma, train.reward_scale),
            vec_env: VecEnv::new(&run.scenario, envs, core.vec_env_seed())?,
            returns: vec![0.0; envs * n],
            captures: vec![0; envs],
            exits: vec![0; envs],
            losses: LossSums::default(),
            update_credit: 0,
            actions: vec![0.0; envs * n * ACTION_DIM],
            state: vec![0.0; envs * n * obs_dim],
            batch: Batch::default(),
            frozen: None,
            opponent: None,
            ended: Vec::with_capacity(envs),
            ended_done: 0,
            mid_step: false,
            finished: Vec::new(),
            learner,
        })
    }

    /// The learner (networks and optimisers).
    pub fn learner(&self) -> &M3ddpg {
        &self.learner
    }

    pub(crate) fn learner_mut(&mut self) -> &mut M3ddpg {
        &mut self.learner
    }

    /// Keeps `side` fixed: its networks take no update and fly without noise, or, with a
    /// `mixture`, that side is flown by it (a member drawn per episode and environment)
    /// instead of the learner's set.
    pub(crate) fn freeze(&mut self, side: Side, mixture: Option<Mixture>) {
        self.frozen = Some(side);
        self.learner.freeze_set(side.index());
        if let Some(mut mixture) = mixture {
            let assigned = (0..self.vec_env.batch()).map(|_| mixture.draw()).collect();
            self.opponent = Some((mixture, assigned));
        }
    }

    /// The mixture flying the frozen side, when one does.
    pub(crate) fn frozen_mixture(&self) -> Option<&Mixture> {
        self.opponent.as_ref().map(|(mixture, _)| mixture)
    }

    /// Inside a step whose ended episodes are not all logged yet.
    fn mid_step(&self) -> bool {
        self.mid_step
    }

    /// The global returns of the episodes logged since the last call.
    fn take_finished(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.finished)
    }

    /// Advances one step of every environment, in pieces: the step itself, then each ended
    /// episode's row (returning `per_episode` after each logged one), then the update rounds
    /// the step's env steps buy (returning [`Pause::BOUNDARY`]).
    fn advance_step(
        &mut self,
        core: &mut RunCore,
        on_episode: &mut dyn FnMut(&EpisodeRow),
        per_episode: Pause,
    ) -> Result<Pause> {
        if !self.mid_step {
            self.step_envs(core)?;
            self.mid_step = true;
        }
        let n = self.learner.n();
        while self.ended_done < self.ended.len() {
            let b = self.ended[self.ended_done];
            self.ended_done += 1;
            let logged = core.wants_episodes();
            if logged {
                let returns = &self.returns[b * n..(b + 1) * n];
                self.finished
                    .push(returns[..core.run.scenario.n_pursuers()].iter().sum());
                let row = core.log_episode(EpisodeEnd {
                    returns,
                    captures: self.captures[b],
                    exits: self.exits[b],
                    outcome: self.vec_env.outcomes()[b],
                    source: "learner",
                    weight_stats: self.learner.actor_of(0).weight_stats()?,
                    losses: self.losses.take(),
                })?;
                on_episode(&row);
            }
            self.returns[b * n..(b + 1) * n].fill(0.0);
            self.captures[b] = 0;
            self.exits[b] = 0;
            if logged {
                return Ok(per_episode);
            }
        }
        self.mid_step = false;
        self.train_for(core, self.vec_env.batch() as u64)?;
        Ok(Pause::BOUNDARY)
    }

    /// One step of every environment with the actors plus exploration noise; its transitions
    /// enter the buffer and the environments whose episode ended are listed.
    fn step_envs(&mut self, core: &mut RunCore) -> Result<()> {
        let train = &core.run.train;
        let n = self.learner.n();
        let envs = self.vec_env.batch();
        let warmup = core.env_steps < train.warmup_steps;
        if !warmup || self.frozen.is_some() {
            self.learner
                .act(self.vec_env.observations(), envs, &mut self.actions)?;
        }
        let pursuers = core.run.scenario.n_pursuers();
        if let (Some((mixture, assigned)), Some(side)) = (&self.opponent, self.frozen) {
            let (agents, width) = (n, self.learner.obs_dim());
            let rows = match side {
                Side::Pursuers => 0..pursuers,
                Side::Evaders => pursuers..agents,
            };
            let obs = self.vec_env.observations();
            for (b, &member) in assigned.iter().enumerate() {
                let at = b * agents;
                mixture.act_member(
                    member,
                    &obs[(at + rows.start) * width..(at + rows.end) * width],
                    &mut self.actions[(at + rows.start) * ACTION_DIM..(at + rows.end) * ACTION_DIM],
                );
            }
        }
        // A frozen side flies its deterministic actions; the rest explore (the same draws,
        // in the same order, as without a frozen side).
        let frozen = |i: usize| match self.frozen {
            Some(Side::Pursuers) => i < pursuers,
            Some(Side::Evaders) => i >= pursuers,
            None => false,
        };
        let std = train.noise_std(core.episodes_done);
        for (k, a) in self.actions.iter_mut().enumerate() {
            if frozen((k / ACTION_DIM) % n) {
                continue;
            }
            *a = if warmup {
                core.rng.random_range(-1.0..=1.0)
            } else {
                (*a as f64 + std * standard_normal(&mut core.rng)).clamp(-1.0, 1.0) as f32
            };
        }
        self.state.copy_from_slice(self.vec_env.observations());
        self.vec_env.step(&self.actions)?;
        core.env_steps += envs as u64;
        self.nstep
            .push_vec_env(&mut self.buffer, &self.vec_env, &self.state, &self.actions);
        self.ended.clear();
        self.ended_done = 0;
        let v = &self.vec_env;
        for b in 0..envs {
            for i in 0..n {
                self.returns[b * n + i] += v.rewards()[b * n + i] as f64;
            }
            self.captures[b] += v.captures()[b];
            self.exits[b] += v.exits()[b];
            if v.terminated()[b] || v.truncated()[b] {
                self.ended.push(b);
                if let Some((mixture, assigned)) = &mut self.opponent {
                    assigned[b] = mixture.draw();
                }
            }
        }
        Ok(())
    }

    /// Adds `steps` env steps of update credit and takes the update rounds it buys.
    fn train_for(&mut self, core: &mut RunCore, steps: u64) -> Result<()> {
        let train = &core.run.train;
        if core.env_steps < train.warmup_steps || self.buffer.len() < train.batch_size {
            return Ok(());
        }
        self.update_credit += steps;
        while self.update_credit >= train.update_every {
            self.update_credit -= train.update_every;
            for _ in 0..train.gradient_steps {
                self.buffer
                    .sample_into(train.batch_size, &mut core.rng, &mut self.batch);
                let stats = self.learner.update(&self.batch, &mut core.rng)?;
                let l = &mut self.losses;
                l.critic += stats.critic_loss;
                l.q += stats.q_mean;
                l.critic_count += 1;
                if let Some(a) = stats.actor_loss {
                    l.actor += a;
                    l.actor_count += 1;
                }
            }
        }
        Ok(())
    }

    /// Stores one whole episode flown elsewhere (joint states, actions, rewards and next
    /// states, row after row) as n-step returns and counts its env steps.
    fn store_flown(&mut self, core: &mut RunCore, episode: &crate::algorithms::swarm::FlownEpisode) {
        let n = self.learner.n();
        let per_obs = n * self.learner.obs_dim();
        let steps = episode.summary.steps as usize;
        let terminated = episode.summary.outcome.terminated();
        for t in 0..steps {
            let last = t + 1 == steps;
            self.flown_nstep.push(
                &mut self.buffer,
                0,
                &episode.states[t * per_obs..(t + 1) * per_obs],
                &episode.actions[t * n * ACTION_DIM..(t + 1) * n * ACTION_DIM],
                &episode.rewards[t * n..(t + 1) * n],
                &episode.next_states[t * per_obs..(t + 1) * per_obs],
                last && terminated,
                last && !terminated,
            );
        }
        core.env_steps += steps as u64;
    }

    /// The logged row's actor statistics and the losses since the last row, for an episode
    /// flown elsewhere.
    fn row_stats(&mut self) -> Result<((f64, f64), Losses)> {
        Ok((self.learner.actor_of(0).weight_stats()?, self.losses.take()))
    }
}

/// A step of the collection in pieces, for PSO-M3DDPG, which flies its population between the
/// learner's steps (`pso_m3ddpg.rs`): the only way in to them, so that the rest of
/// [`OffPolicy`] stays its own.
pub(crate) struct StepInPieces<'a>(&'a mut OffPolicy);

impl OffPolicy {
    /// The collection's step in pieces ([`StepInPieces`]).
    pub(crate) fn in_pieces(&mut self) -> StepInPieces<'_> {
        StepInPieces(self)
    }
}

impl StepInPieces<'_> {
    /// One step of every environment: the step itself, then each ended episode's row
    /// (returning `per_episode` after each logged one), then the update rounds its env steps
    /// buy (returning [`Pause::BOUNDARY`]).
    pub(crate) fn advance_step(
        &mut self,
        core: &mut RunCore,
        on_episode: &mut dyn FnMut(&EpisodeRow),
        per_episode: Pause,
    ) -> Result<Pause> {
        self.0.advance_step(core, on_episode, per_episode)
    }

    /// Inside a step whose ended episodes are not all logged yet.
    pub(crate) fn mid_step(&self) -> bool {
        self.0.mid_step()
    }

    /// The global returns of the episodes logged since the last call.
    pub(crate) fn take_finished(&mut self) -> Vec<f64> {
        self.0.take_finished()
    }

    /// Stores one whole episode flown elsewhere as n-step returns and counts its env steps.
    pub(crate) fn store_flown(
        &mut self,
        core: &mut RunCore,
        episode: &crate::algorithms::swarm::FlownEpisode,
    ) {
        self.0.store_flown(core, episode)
    }

    /// Adds `steps` env steps of update credit and takes the update rounds it buys.
    pub(crate) fn train_for(&mut self, core: &mut RunCore, steps: u64) -> Result<()> {
        self.0.train_for(core, steps)
    }

    /// The logged row's actor statistics and the losses since the last row.
    pub(crate) fn row_stats(&mut self) -> Result<((f64, f64), Losses)> {
        self.0.row_stats()
    }
}

impl Learner for OffPolicy {
    fn check(run: &RunConfig) -> Result<()> {
        check_buffer_memory(run)
    }

    fn fresh(core: &RunCore, init: &mut ChaCha8Rng) -> Result<Self> {
        let mut learner = build_learner(&core.run, core.algorithm, init)?;
        if let Some(actor) = initial_actor(&core.run, core.seed)? {
            learner.start_actors_from(&actor)?;
        }
        Self::assemble(core, learner)
    }

    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self> {
        let (_, _, learner) = learner_from_checkpoint(tensors, meta, path)?;
        Self::assemble(core, learner)
    }

    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        // Only PSO-M3DDPG reads the finished returns.
        self.finished.clear();
        self.advance_step(core, on_episode, Pause::EPISODE)
    }

    fn evaluate(&self, core: &RunCore) -> Result<Evaluation> {
        Ok(Evaluation::of(&periodic_eval(&core.run, self.learner.actors())?))
    }

    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta> {
        let adam_steps = put_learner(tensors, &self.learner)?;
        let set = &self.learner.nets()[0];
        Ok(LearnerMeta {
            agents: self.learner.n(),
            nets: self.learner.nets().len(),
            updates: self.learner.updates(),
            actor_widths: set.actor.widths(),
            critic_widths: set.critic.widths(),
            adam_steps,
            extra: serde_json::Value::Null,
        })
    }

    fn to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.learner.to_device(device)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
