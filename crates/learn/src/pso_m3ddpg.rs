//! PSO-M3DDPG, the paper's contribution (docs/model.md §7, Steps 1-9): a particle swarm over a
//! population of K policies that flies episodes for the replay buffer of an M3DDPG learner,
//! whose actors in turn join the swarm. A policy is the learner's set of distinct actors
//! (one shared by all pursuers by default), flattened into one vector theta.
//!
//! One generation ([`run_generation`]):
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
//!    ranking tells whether that copy ended among the elites (logged).

use crate::config::Algorithm;
use crate::error::Result;
use crate::logging::{EpisodeRow, GenerationRow};
use crate::swarm::{fly_members, learner_theta};
use crate::trainer::Trainer;
use pursuit_sim::EvalStats;
use rand::RngCore;
use std::time::Instant;

/// The algorithm name of PSO-M3DDPG runs.
pub const NAME: &str = "pso-m3ddpg";

/// The learner inside PSO-M3DDPG is always M3DDPG.
pub const LEARNER: Algorithm = Algorithm::M3ddpg;

/// One generation of PSO-M3DDPG (docs/model.md §7, Steps 2-7) on the trainer's learner,
/// buffer, logs and random stream; the trainer holds the swarm.
pub fn run_generation(
    t: &mut Trainer,
    target: u64,
    start: Instant,
    on_episode: &mut dyn FnMut(&EpisodeRow),
) -> Result<()> {
    let pso = t.run.pso.clone();
    let scenario = t.run.scenario.clone();
    let left = (target - t.episodes_done) as usize;
    let s = t.swarm.as_mut().expect("a PSO-M3DDPG run has a swarm");
    let k = s.swarm.members.len();
    // Step 2: common seeds, so that members are ranked on the same episodes.
    let seeds: Vec<u64> = (0..pso.fitness_episodes).map(|_| t.rng.next_u64()).collect();
    let flying = k.min(left.div_ceil(pso.fitness_episodes));
    let flown = fly_members(
        &scenario,
        &s.swarm.members[..flying],
        &s.actor_widths,
        s.nets,
        &seeds,
    )?;
    let mut fitness = Vec::with_capacity(flying);
    let mut steps = 0u64;
    for (m, episodes) in flown.iter().enumerate() {
        for episode in episodes {
            t.store_flown(episode);
            steps += episode.summary.steps as u64;
            if t.episodes_done < target {
                let source = format!("member-{m}");
                let (captures, outcome) = (episode.summary.captures as u32, episode.summary.outcome);
                let row = t.log_episode(&episode.returns, captures, 0, outcome, &source, start)?;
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
        t.train_for(steps)?;
        return t.after_episodes(target, start);
    }
    let s = t.swarm.as_mut().expect("a PSO-M3DDPG run has a swarm");
    s.swarm.record_fitness(&fitness, s.generation, pso.best_max_age);
    // Steps 3-4: elites kept, the others move.
    let (elites, velocity_norm) = s.swarm.advance(&pso, &mut t.rng);
    let learner_member = s.learner_member;
    let learner_elite = learner_member.map(|m| elites.contains(&m));
    if let Some(hit) = learner_elite {
        s.learner_elite_checks += 1;
        s.learner_elite_hits += hit as u64;
    }
    let elite_rate =
        (s.learner_elite_checks > 0).then(|| s.learner_elite_hits as f64 / s.learner_elite_checks as f64);
    // Steps 5-6: the learner's own noisy episodes, training as it goes, plus the update
    // credit of the members' env steps.
    t.train_for(steps)?;
    let wanted = pso.learner_episodes.min((target - t.episodes_done) as usize);
    let learner_returns = t.collect_learner_episodes(wanted as u64, target, start, on_episode)?;
    // Step 7: the learner's actors replace the worst non-elite member.
    let theta = learner_theta(&t.learner)?;
    let (episodes, env_steps) = (t.episodes_done, t.env_steps);
    let s = t.swarm.as_mut().expect("a PSO-M3DDPG run has a swarm");
    let replaced = s.swarm.copy_in(theta, &elites);
    s.learner_member = Some(replaced);
    let finite = |v: f64| v.is_finite().then_some(v);
    let row = GenerationRow {
        generation: s.generation,
        episodes,
        env_steps,
        fitness_best: fitness.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        fitness_mean: fitness.iter().sum::<f64>() / fitness.len() as f64,
        fitness_worst: fitness.iter().cloned().fold(f64::INFINITY, f64::min),
        learner_return: (!learner_returns.is_empty())
            .then(|| learner_returns.iter().sum::<f64>() / learner_returns.len() as f64),
        learner_member,
        learner_elite,
        learner_elite_rate: elite_rate,
        global_best_member: s.swarm.best_member,
        global_best_fitness: finite(s.swarm.best_fitness),
        velocity_norm,
        elites,
        replaced_member: replaced,
    };
    s.log.append(&row)?;
    s.generation += 1;
    t.after_episodes(target, start)
}
