//! PSO-M3DDPG, the paper's contribution (docs/model.md §7, Steps 1-9): a particle swarm over a
//! population of K policies that flies episodes for the replay buffer of an M3DDPG learner,
//! whose actors in turn join the swarm. A policy is the learner's set of distinct actors
//! (one shared by all pursuers by default), flattened into one vector theta; the swarm's
//! arithmetic is `algorithms/swarm.rs`.
//!
//! One generation is the run's unit of work:
//! 1. every member flies the same `fitness_episodes` episode seeds with its deterministic
//!    actors (members in parallel; the result does not depend on the thread count); its
//!    fitness is the mean global return; every transition enters the learner's buffer and
//!    every episode is a training round (Step 2);
//! 2. personal bests are updated, and one older than `best_max_age` generations is replaced
//!    by the member's current position, so a single lucky episode cannot stay the swarm's
//!    best; the global best is the best unexpired personal best; members are ranked and the
//!    top `elite_fraction` are elites, kept unchanged (Step 3);
//! 3. every other member moves by PSO over theta (Step 4):
//!    v <- w v + c1 r1 (pbest - theta) + c2 r2 (gbest - theta), r1, r2 uniform per
//!    parameter, v clamped per parameter, theta <- theta + v, plus Gaussian mutation;
//! 4. the learner flies `learner_episodes` episodes with a = mu(o) + N_t (Step 5), training
//!    as M3DDPG does, in proportion to all env steps of the generation (Step 6);
//! 5. the learner's actors replace the worst non-elite member (Step 7); the next generation's
//!    ranking tells whether that copy ended among the elites (logged in `generations.jsonl`).
//!
//! No checkpoint falls inside a generation; periodic evaluations may (after the learner's
//! episodes).
//!
//! Checkpoint layout: the learner's (`off_policy.rs`), plus every member's position, velocity
//! and personal best under `swarm.member{k}.*`, the global best under `swarm.best_position`
//! and as actors under `swarm.best.net{s}.actor` (for `eval --member best`), and the scalars
//! in `meta.extra`.

use super::off_policy::OffPolicy;
use super::two_sided::refuse_two_sided;
use crate::algorithms::swarm::{actors_from, fly_members, learner_theta, Member, Swarm};
use crate::error::{LearnError, Result};
use crate::run::checkpoint::{put_network, CheckpointMeta, TensorMap};
use crate::run::core::RunCore;
use crate::run::core::{EpisodeEnd, LearnerMeta};
use crate::run::learner::{Evaluation, Learner, Pause};
use candle_core::{Device, Tensor};
use pursuit_runs::logging::{EpisodeRow, GenerationLog, GenerationRow};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::EvalStats;
use rand::RngCore;
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::Path;

/// What a generation carries from the members' part to its end.
struct Generation {
    fitness: Vec<f64>,
    elites: Vec<usize>,
    velocity_norm: f64,
    learner_member: Option<usize>,
    learner_elite: Option<bool>,
    elite_rate: Option<f64>,
    /// The learner's episodes wanted, and their global returns so far.
    wanted: u64,
    learner_returns: Vec<f64>,
}

/// A PSO-M3DDPG learner: the swarm and the M3DDPG learner it feeds.
pub struct PsoM3ddpg {
    inner: OffPolicy,
    swarm: Swarm,
    actor_widths: Vec<usize>,
    nets: usize,
    generation: u64,
    log: GenerationLog,
    /// The member holding the learner's latest copy.
    learner_member: Option<usize>,
    /// Generations in which that copy ended among the elites, and those with a copy to rank.
    learner_elite_hits: u64,
    learner_elite_checks: u64,
    /// Inside a generation, after its members' part.
    current: Option<Generation>,
}

impl PsoM3ddpg {
    /// The swarm.
    pub fn swarm(&self) -> &Swarm {
        &self.swarm
    }

    /// The M3DDPG learner.
    pub fn off_policy(&self) -> &OffPolicy {
        &self.inner
    }

    /// Steps 2-4 and the members' update credit; the generation then goes on with the
    /// learner's episodes, or, when the run ends inside it, stops here.
    fn fly_members(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        let pso = core.run.pso.clone();
        let scenario = core.run.scenario.clone();
        let left = core.episodes_left() as usize;
        let k = self.swarm.members.len();
        // Step 2: common seeds, so that members are ranked on the same episodes.
        let seeds: Vec<u64> = (0..pso.fitness_episodes).map(|_| core.rng.next_u64()).collect();
        let flying = k.min(left.div_ceil(pso.fitness_episodes));
        let flown = fly_members(
            &scenario,
            &self.swarm.members[..flying],
            &self.actor_widths,
            self.nets,
            &seeds,
        )?;
        let mut fitness = Vec::with_capacity(flying);
        let mut steps = 0u64;
        for (m, episodes) in flown.iter().enumerate() {
            for episode in episodes {
                self.inner.in_pieces().store_flown(core, episode);
                steps += episode.summary.steps as u64;
                if core.wants_episodes() {
                    let source = format!("member-{m}");
                    let (weight_stats, losses) = self.inner.in_pieces().row_stats()?;
                    let row = core.log_episode(EpisodeEnd {
                        returns: &episode.returns,
                        captures: episode.summary.captures as u32,
                        exits: 0,
                        outcome: episode.summary.outcome,
                        source: &source,
                        weight_stats,
                        losses,
                    })?;
                    on_episode(&row);
                }
            }
            // Fitness: the member's mean global return, summed up by the toolkit's evaluation.
            let summaries: Vec<_> = episodes.iter().map(|e| e.summary).collect();
            let kind = scenario.evader_strategy.kind;
            fitness.push(EvalStats::from_summaries(&summaries, scenario.n_evaders(), kind, 1.0).mean_return);
        }
        if flying < k {
            // The run ends inside this generation: no PSO step for members that did not fly.
            self.inner.in_pieces().train_for(core, steps)?;
            return Ok(Pause::UNIT_DONE);
        }
        self.swarm
            .record_fitness(&fitness, self.generation, pso.best_max_age);
        // Steps 3-4: elites kept, the others move.
        let (elites, velocity_norm) = self.swarm.advance(&pso, &mut core.rng);
        let learner_member = self.learner_member;
        let learner_elite = learner_member.map(|m| elites.contains(&m));
        if let Some(hit) = learner_elite {
            self.learner_elite_checks += 1;
            self.learner_elite_hits += hit as u64;
        }
        let elite_rate = (self.learner_elite_checks > 0)
            .then(|| self.learner_elite_hits as f64 / self.learner_elite_checks as f64);
        // Step 6's credit for the members' env steps; Step 5's episodes follow.
        self.inner.in_pieces().train_for(core, steps)?;
        self.inner.in_pieces().take_finished();
        self.current = Some(Generation {
            fitness,
            elites,
            velocity_norm,
            learner_member,
            learner_elite,
            elite_rate,
            wanted: (pso.learner_episodes as u64).min(core.episodes_left()),
            learner_returns: Vec::new(),
        });
        Ok(Pause::NONE)
    }

    /// Step 7 and the generation's row.
    fn finish_generation(&mut self, core: &RunCore, g: Generation) -> Result<()> {
        let theta = learner_theta(self.inner.learner())?;
        let replaced = self.swarm.copy_in(theta, &g.elites);
        self.learner_member = Some(replaced);
        let finite = |v: f64| v.is_finite().then_some(v);
        let returns = &g.learner_returns;
        let row = GenerationRow {
            generation: self.generation,
            episodes: core.episodes_done,
            env_steps: core.env_steps,
            fitness_best: g.fitness.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            fitness_mean: g.fitness.iter().sum::<f64>() / g.fitness.len() as f64,
            fitness_worst: g.fitness.iter().cloned().fold(f64::INFINITY, f64::min),
            learner_return: (!returns.is_empty()).then(|| returns.iter().sum::<f64>() / returns.len() as f64),
            learner_member: g.learner_member,
            learner_elite: g.learner_elite,
            learner_elite_rate: g.elite_rate,
            global_best_member: self.swarm.best_member,
            global_best_fitness: finite(self.swarm.best_fitness),
            velocity_norm: g.velocity_norm,
            elites: g.elites,
            replaced_member: replaced,
        };
        self.log.append(&row)?;
        self.generation += 1;
        Ok(())
    }

    fn with_swarm(inner: OffPolicy, swarm: Swarm, generation: u64, log: GenerationLog) -> Result<Self> {
        let learner = inner.learner();
        Ok(PsoM3ddpg {
            actor_widths: learner.actor_of(0).widths(),
            nets: learner.nets().len(),
            inner,
            swarm,
            generation,
            log,
            learner_member: None,
            learner_elite_hits: 0,
            learner_elite_checks: 0,
            current: None,
        })
    }
}

impl Learner for PsoM3ddpg {
    fn check(run: &RunConfig) -> Result<()> {
        super::off_policy::check_buffer_memory(run)?;
        refuse_two_sided(run, "pso-m3ddpg")
    }

    fn fresh(core: &RunCore, init: &mut ChaCha8Rng) -> Result<Self> {
        let inner = OffPolicy::fresh(core, init)?;
        let learner = inner.learner();
        let swarm = Swarm::new(
            core.run.pso.population,
            &learner.actor_of(0).widths(),
            learner.nets().len(),
            init,
        )?;
        Self::with_swarm(inner, swarm, 0, GenerationLog::create(&core.dir)?)
    }

    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self> {
        let inner = OffPolicy::resume(core, tensors, meta, path)?;
        let swarm = take_swarm(tensors, meta, path)?;
        let extra = &meta.extra;
        let generation = extra["generation"].as_u64().unwrap_or(0);
        let log = GenerationLog::resume(&core.dir, generation)?;
        let mut pso = Self::with_swarm(inner, swarm, generation, log)?;
        pso.learner_member = extra["learner_member"].as_u64().map(|m| m as usize);
        pso.learner_elite_hits = extra["learner_elite_hits"].as_u64().unwrap_or(0);
        pso.learner_elite_checks = extra["learner_elite_checks"].as_u64().unwrap_or(0);
        Ok(pso)
    }

    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause> {
        let Some(g) = &mut self.current else {
            return self.fly_members(core, on_episode);
        };
        // Step 5: whole vector steps until the generation's learner episodes are flown.
        if self.inner.in_pieces().mid_step()
            || ((g.learner_returns.len() as u64) < g.wanted && core.wants_episodes())
        {
            let pause = self
                .inner
                .in_pieces()
                .advance_step(core, on_episode, Pause::EVALUATE_ONLY)?;
            g.learner_returns.extend(self.inner.in_pieces().take_finished());
            return Ok(match pause.boundary {
                true => Pause::NONE,
                false => pause,
            });
        }
        let g = self.current.take().expect("inside a generation");
        self.finish_generation(core, g)?;
        Ok(Pause::UNIT_DONE)
    }

    fn evaluate(&self, core: &RunCore) -> Result<Evaluation> {
        self.inner.evaluate(core)
    }

    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta> {
        let mut meta = self.inner.save(tensors)?;
        let mut extra = put_swarm(
            tensors,
            &self.swarm,
            &self.actor_widths,
            self.nets,
            self.generation,
        )?;
        extra["learner_member"] = serde_json::json!(self.learner_member);
        extra["learner_elite_hits"] = serde_json::json!(self.learner_elite_hits);
        extra["learner_elite_checks"] = serde_json::json!(self.learner_elite_checks);
        meta.extra = extra;
        Ok(meta)
    }

    fn sync_logs(&self) -> Result<()> {
        Ok(self.log.sync()?)
    }

    fn to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        self.inner.to_device(device)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// Adds the swarm (every member's position, velocity and personal best, the global best, and
/// the global best as actors under `swarm.best.net{s}.actor` for `eval --member best`);
/// returns the scalars for `meta.extra`. `nets` is the number of actors in a theta.
fn put_swarm(
    map: &mut TensorMap,
    swarm: &Swarm,
    widths: &[usize],
    nets: usize,
    generation: u64,
) -> Result<serde_json::Value> {
    let vector = |v: &[f32]| Tensor::from_slice(v, v.len(), &Device::Cpu);
    for (k, m) in swarm.members.iter().enumerate() {
        map.insert(format!("swarm.member{k}.position"), vector(&m.position)?);
        map.insert(format!("swarm.member{k}.velocity"), vector(&m.velocity)?);
        map.insert(
            format!("swarm.member{k}.best_position"),
            vector(&m.best_position)?,
        );
    }
    map.insert("swarm.best_position".into(), vector(&swarm.best_position)?);
    for (s, actor) in actors_from(&swarm.best_position, widths, nets)?
        .iter()
        .enumerate()
    {
        put_network(map, &format!("swarm.best.net{s}.actor"), actor)?;
    }
    let finite = |v: f64| match v.is_finite() {
        true => serde_json::json!(v),
        false => serde_json::Value::Null,
    };
    Ok(serde_json::json!({
        "generation": generation,
        "members": swarm.members.len(),
        "fitness": swarm.members.iter().map(|m| finite(m.fitness)).collect::<Vec<_>>(),
        "best_fitness": swarm.members.iter().map(|m| finite(m.best_fitness)).collect::<Vec<_>>(),
        "best_generation": swarm.members.iter().map(|m| m.best_generation).collect::<Vec<_>>(),
        "global_best_fitness": finite(swarm.best_fitness),
        "global_best_member": swarm.best_member,
    }))
}

/// Restores the swarm written by [`put_swarm`].
fn take_swarm(map: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Swarm> {
    let extra = &meta.extra;
    let bad = |what: &str| LearnError::checkpoint(path, format!("swarm metadata lacks {what}"));
    let count = extra["members"].as_u64().ok_or_else(|| bad("members"))? as usize;
    let number = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NEG_INFINITY);
    let vector = |key: String| -> Result<Vec<f32>> {
        let t = map
            .get(&key)
            .ok_or_else(|| LearnError::checkpoint(path, format!("tensor `{key}` is missing")))?;
        Ok(t.flatten_all()?.to_vec1::<f32>()?)
    };
    let mut members = Vec::with_capacity(count);
    for k in 0..count {
        members.push(Member {
            position: vector(format!("swarm.member{k}.position"))?,
            velocity: vector(format!("swarm.member{k}.velocity"))?,
            best_position: vector(format!("swarm.member{k}.best_position"))?,
            fitness: number(&extra["fitness"][k]),
            best_fitness: number(&extra["best_fitness"][k]),
            best_generation: extra["best_generation"][k].as_u64().unwrap_or(0),
        });
    }
    Ok(Swarm {
        members,
        best_position: vector("swarm.best_position".into())?,
        best_fitness: number(&extra["global_best_fitness"]),
        best_member: extra["global_best_member"]
            .as_u64()
            .ok_or_else(|| bad("global_best_member"))? as usize,
    })
}
