//! PSO-M3DDPG's swarm (docs/model.md §7, Steps 2-4 and 7; docs/pso.md): the members, the
//! particle-swarm step over their flattened actor parameters, their episodes for the replay
//! buffer. `learners/pso_m3ddpg.rs` runs the generations and checkpoints the swarm.

use crate::algorithms::actor_policy::ActorPolicy;
use crate::algorithms::m3ddpg::M3ddpg;
use crate::data::noise::standard_normal;
use crate::error::{LearnError, Result};
use crate::nets::network::{Mlp, OutputActivation};
use candle_core::Device;
use pursuit_runs::config::PsoConfig;
use pursuit_sim::{play_episode, EpisodeObserver, EpisodeSummary, PursuitEnv, ScenarioConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// One particle: a policy's flat parameters (all n actors, concatenated in agent order).
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// theta.
    pub position: Vec<f32>,
    /// v.
    pub velocity: Vec<f32>,
    /// The best theta this member has flown.
    pub best_position: Vec<f32>,
    /// Its fitness (negative infinity before the first episode).
    pub best_fitness: f64,
    /// The generation in which it was set (it expires `best_max_age` generations later).
    pub best_generation: u64,
    /// Fitness of the last episode flown.
    pub fitness: f64,
}

/// The population, its bests and the last generation's ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct Swarm {
    /// The K members.
    pub members: Vec<Member>,
    /// The swarm's best theta.
    pub best_position: Vec<f32>,
    /// Its fitness.
    pub best_fitness: f64,
    /// Which member flew it.
    pub best_member: usize,
}

/// The random draws of one PSO step, separated out so that the step can be checked by hand.
pub struct PsoDraws<'a> {
    /// r1 per parameter.
    pub r1: &'a [f32],
    /// r2 per parameter.
    pub r2: &'a [f32],
    /// Standard normal noise per parameter (scaled by the mutation size).
    pub noise: &'a [f32],
}

/// The PSO move of one member (Step 4) with given draws; `scale` is the parameters'
/// standard deviation, which sizes the velocity clamp and the mutation.
pub fn pso_step(member: &mut Member, global_best: &[f32], cfg: &PsoConfig, scale: f32, draws: &PsoDraws<'_>) {
    let (w, c1, c2) = (cfg.inertia as f32, cfg.cognitive as f32, cfg.social as f32);
    let clamp = cfg.velocity_clamp as f32 * scale;
    let mutation = cfg.mutation_std as f32 * scale;
    #[allow(clippy::needless_range_loop)] // five parallel arrays read at one index
    for k in 0..member.position.len() {
        let x = member.position[k];
        let v = w * member.velocity[k]
            + c1 * draws.r1[k] * (member.best_position[k] - x)
            + c2 * draws.r2[k] * (global_best[k] - x);
        let v = v.clamp(-clamp, clamp);
        member.velocity[k] = v;
        member.position[k] = x + v + mutation * draws.noise[k];
    }
}

/// Standard deviation of a parameter vector (the scale of PSO moves).
pub fn parameter_scale(theta: &[f32]) -> f32 {
    let n = theta.len().max(1) as f64;
    let mean = theta.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = theta.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n;
    (var.sqrt() as f32).max(1e-6)
}

impl Swarm {
    /// K members, each a freshly initialised set of actors drawn from `rng`, at rest.
    pub fn new(k: usize, actor_widths: &[usize], agents: usize, rng: &mut ChaCha8Rng) -> Result<Self> {
        let mut members = Vec::with_capacity(k);
        for _ in 0..k {
            let mut position = Vec::new();
            for _ in 0..agents {
                position
                    .extend(Mlp::new(actor_widths, OutputActivation::Tanh, rng, &Device::Cpu)?.flatten()?);
            }
            members.push(Member {
                velocity: vec![0.0; position.len()],
                best_position: position.clone(),
                best_fitness: f64::NEG_INFINITY,
                best_generation: 0,
                fitness: f64::NEG_INFINITY,
                position,
            });
        }
        let best_position = members[0].position.clone();
        Ok(Swarm {
            members,
            best_position,
            best_fitness: f64::NEG_INFINITY,
            best_member: 0,
        })
    }

    /// Records each member's fitness in `generation`, updating the personal bests (a better
    /// fitness, or an expired best, replaces it) and the global best, the best unexpired
    /// personal best (Steps 2-3).
    pub fn record_fitness(&mut self, fitness: &[f64], generation: u64, max_age: u64) {
        for (member, &f) in self.members.iter_mut().zip(fitness) {
            member.fitness = f;
            let expired = generation.saturating_sub(member.best_generation) >= max_age;
            if f > member.best_fitness || expired {
                member.best_fitness = f;
                member.best_position.clone_from(&member.position);
                member.best_generation = generation;
            }
        }
        let (k, best) = self
            .members
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bk, bf), (k, m)| {
                if m.best_fitness > bf {
                    (k, m.best_fitness)
                } else {
                    (bk, bf)
                }
            });
        self.best_fitness = best;
        self.best_member = k;
        self.best_position.clone_from(&self.members[k].best_position);
    }

    /// Member indices by fitness, best first (ties by index, so the order is deterministic).
    pub fn ranking(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.members.len()).collect();
        order.sort_by(|&a, &b| {
            self.members[b]
                .fitness
                .total_cmp(&self.members[a].fitness)
                .then(a.cmp(&b))
        });
        order
    }

    /// Number of elites for `cfg` (at least 1 and at most K - 1, so that one member can take
    /// the learner's actors).
    pub fn elite_count(&self, cfg: &PsoConfig) -> usize {
        let k = self.members.len();
        ((cfg.elite_fraction * k as f64).round() as usize).clamp(1, k - 1)
    }

    /// Step 3-4: elites unchanged, every other member takes a PSO step with fresh draws.
    /// Returns the elites (best first) and the mean velocity norm after the step.
    pub fn advance(&mut self, cfg: &PsoConfig, rng: &mut ChaCha8Rng) -> (Vec<usize>, f64) {
        let ranking = self.ranking();
        let elites = ranking[..self.elite_count(cfg)].to_vec();
        let len = self.best_position.len();
        let (mut r1, mut r2, mut noise) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        for &k in &ranking[elites.len()..] {
            for i in 0..len {
                r1[i] = rng.random::<f32>();
                r2[i] = rng.random::<f32>();
                noise[i] = standard_normal(rng) as f32;
            }
            let scale = parameter_scale(&self.members[k].position);
            let draws = PsoDraws {
                r1: &r1,
                r2: &r2,
                noise: &noise,
            };
            let best = self.best_position.clone();
            pso_step(&mut self.members[k], &best, cfg, scale, &draws);
        }
        let velocity_norm = self
            .members
            .iter()
            .map(|m| m.velocity.iter().map(|&v| (v as f64).powi(2)).sum::<f64>().sqrt())
            .sum::<f64>()
            / self.members.len() as f64;
        (elites, velocity_norm)
    }

    /// Step 6: `theta` (the learner's actors) replaces the worst member that is not an elite;
    /// its velocity is reset and its personal best is its new position. Returns that member.
    pub fn copy_in(&mut self, theta: Vec<f32>, elites: &[usize]) -> usize {
        let worst = self
            .ranking()
            .into_iter()
            .rev()
            .find(|k| !elites.contains(k))
            .expect("at least one non-elite member");
        let member = &mut self.members[worst];
        member.velocity.fill(0.0);
        member.best_position.clone_from(&theta);
        member.best_fitness = f64::NEG_INFINITY;
        member.best_generation = 0;
        member.fitness = f64::NEG_INFINITY;
        member.position = theta;
        worst
    }
}

/// The actors of a flat policy vector (`nets` actors of `widths`).
pub fn actors_from(theta: &[f32], widths: &[usize], nets: usize) -> Result<Vec<Mlp>> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut actors = Vec::with_capacity(nets);
    let mut offset = 0;
    for _ in 0..nets {
        let actor = Mlp::new(widths, OutputActivation::Tanh, &mut rng, &Device::Cpu)?;
        let count = actor.parameter_count();
        actor.unflatten(&theta[offset..offset + count])?;
        offset += count;
        actors.push(actor);
    }
    Ok(actors)
}

/// The learner's distinct actors as one flat policy vector.
pub fn learner_theta(learner: &M3ddpg) -> Result<Vec<f32>> {
    let mut theta = Vec::new();
    for actor in learner.actors() {
        theta.extend(actor.flatten()?);
    }
    Ok(theta)
}

/// One episode flown by a fixed policy: its transitions (joint rows) and its summary.
pub struct FlownEpisode {
    /// Global states, n x obs_dim per step.
    pub states: Vec<f32>,
    /// Joint actions, n x 2 per step.
    pub actions: Vec<f32>,
    /// Rewards, n per step.
    pub rewards: Vec<f32>,
    /// Next global states.
    pub next_states: Vec<f32>,
    /// Per-pursuer returns (of the f32 rewards the buffer stores).
    pub returns: Vec<f64>,
    /// How it ended, its length, captures and global return.
    pub summary: EpisodeSummary,
}

/// An episode being flown: every transition so far and the per-pursuer returns.
struct Flight {
    states: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_states: Vec<f32>,
    returns: Vec<f64>,
}

/// Keeps every transition of an episode and the per-pursuer returns.
impl EpisodeObserver for Flight {
    fn step(
        &mut self,
        _env: &PursuitEnv,
        obs: &[f32],
        actions: &[f32],
        rewards: &[f32],
        next: &[f32],
    ) -> std::io::Result<()> {
        self.states.extend_from_slice(obs);
        self.actions.extend_from_slice(actions);
        self.rewards.extend_from_slice(rewards);
        self.next_states.extend_from_slice(next);
        for (r, &x) in self.returns.iter_mut().zip(rewards) {
            *r += x as f64;
        }
        Ok(())
    }
}

/// Flies episode `seed` with deterministic `actors` (no noise) and keeps every transition.
pub fn fly_episode(scenario: &ScenarioConfig, actors: Vec<Mlp>, seed: u64) -> Result<FlownEpisode> {
    let mut env = PursuitEnv::new(scenario.clone())?;
    let mut policy = ActorPolicy::new(actors, env.n(), env.observation_dim());
    let mut flown = Flight {
        states: Vec::new(),
        actions: Vec::new(),
        rewards: Vec::new(),
        next_states: Vec::new(),
        returns: vec![0.0; env.n()],
    };
    // Returns are not discounted here: fitness is the undiscounted global return.
    let summary = play_episode(&mut env, &mut policy, seed, 0, 1.0, &mut flown)
        .map_err(|e| LearnError::Episode(e.to_string()))?;
    let Flight {
        states,
        actions,
        rewards,
        next_states,
        returns,
    } = flown;
    Ok(FlownEpisode {
        states,
        actions,
        rewards,
        next_states,
        returns,
        summary,
    })
}

/// Flies every member on every one of `seeds`, in parallel; result `[member][seed]`.
pub fn fly_members(
    scenario: &ScenarioConfig,
    members: &[Member],
    widths: &[usize],
    nets: usize,
    seeds: &[u64],
) -> Result<Vec<Vec<FlownEpisode>>> {
    let jobs: Vec<(usize, u64)> = (0..members.len())
        .flat_map(|m| seeds.iter().map(move |&s| (m, s)))
        .collect();
    let mut flown: Vec<FlownEpisode> = jobs
        .par_iter()
        .map(|&(m, seed)| fly_episode(scenario, actors_from(&members[m].position, widths, nets)?, seed))
        .collect::<Result<_>>()?;
    let mut out = Vec::with_capacity(members.len());
    for _ in 0..members.len() {
        let rest = flown.split_off(seeds.len());
        out.push(std::mem::replace(&mut flown, rest));
    }
    Ok(out)
}
