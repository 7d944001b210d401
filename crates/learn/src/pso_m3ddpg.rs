//! PSO-M3DDPG, the paper's contribution (SPEC 7, Steps 1-9): a particle swarm over a
//! population of K policies (one actor per pursuer each) that flies episodes for the replay
//! buffer of an M3DDPG learner, whose actors in turn join the swarm.
//!
//! One generation:
//! 1. every member flies one episode with its deterministic actors (members in parallel,
//!    each from its own seed, so the result does not depend on the thread count); its
//!    fitness is the episode's global return; every transition enters the learner's buffer
//!    in member order (Step 2);
//! 2. personal and global bests are updated; members are ranked by fitness and the top
//!    `elite_fraction` are elites, kept unchanged (Step 3);
//! 3. every other member moves by PSO over its flat parameter vector theta (Step 4):
//!    v <- w v + c1 r1 (pbest - theta) + c2 r2 (gbest - theta), r1, r2 uniform per
//!    parameter, v clamped per parameter, theta <- theta + v, plus Gaussian mutation;
//! 4. the learner takes gradient steps in proportion to the env steps collected (Step 5);
//! 5. the learner's actors replace the worst non-elite member (Step 6).

use crate::config::Algorithm;
use crate::config::PsoConfig;
use crate::error::{LearnError, Result};
use crate::m3ddpg::M3ddpg;
use crate::network::{Mlp, OutputActivation};
use crate::policy::ActorPolicy;
use crate::trainer::standard_normal;
use candle_core::Device;
use pursuit_sim::{play_episode, EpisodeObserver, PursuitEnv, ScenarioConfig};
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

    /// Records each member's fitness, updating the personal and global bests (Step 2-3).
    pub fn record_fitness(&mut self, fitness: &[f64]) {
        for (k, (member, &f)) in self.members.iter_mut().zip(fitness).enumerate() {
            member.fitness = f;
            if f > member.best_fitness {
                member.best_fitness = f;
                member.best_position.clone_from(&member.position);
            }
            if f > self.best_fitness {
                self.best_fitness = f;
                self.best_position.clone_from(&member.position);
                self.best_member = k;
            }
        }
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
        member.fitness = f64::NEG_INFINITY;
        member.position = theta;
        worst
    }
}

/// The actors of a flat policy vector (n actors of `widths`).
pub fn actors_from(theta: &[f32], widths: &[usize], agents: usize) -> Result<Vec<Mlp>> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut actors = Vec::with_capacity(agents);
    let mut offset = 0;
    for _ in 0..agents {
        let actor = Mlp::new(widths, OutputActivation::Tanh, &mut rng, &Device::Cpu)?;
        let count = actor.parameter_count();
        actor.unflatten(&theta[offset..offset + count])?;
        offset += count;
        actors.push(actor);
    }
    Ok(actors)
}

/// The learner's actors as one flat policy vector.
pub fn learner_theta(learner: &M3ddpg) -> Result<Vec<f32>> {
    let mut theta = Vec::new();
    for agent in learner.agents() {
        theta.extend(agent.actor.flatten()?);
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
    /// Steps flown.
    pub steps: usize,
    /// Whether the last step terminated (else truncated).
    pub terminated: bool,
    /// Per-pursuer returns.
    pub returns: Vec<f64>,
    /// Evaders captured.
    pub captures: u32,
    /// `success`, `failure` or `truncated`.
    pub outcome: &'static str,
}

/// Keeps every transition of an episode and the per-pursuer returns.
impl EpisodeObserver for FlownEpisode {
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
    let mut env = PursuitEnv::new(scenario.clone());
    let mut policy = ActorPolicy::new(actors, env.observation_dim());
    let mut flown = FlownEpisode {
        states: Vec::new(),
        actions: Vec::new(),
        rewards: Vec::new(),
        next_states: Vec::new(),
        steps: 0,
        terminated: false,
        returns: vec![0.0; env.n()],
        captures: 0,
        outcome: "running",
    };
    let summary = play_episode(&mut env, &mut policy, seed, 0, &mut flown)
        .map_err(|e| LearnError::Episode(e.to_string()))?;
    flown.steps = summary.steps as usize;
    flown.terminated = summary.outcome.terminated();
    flown.captures = summary.captures as u32;
    flown.outcome = summary.outcome.name();
    Ok(flown)
}

/// Flies one episode per member in parallel; member k uses `seeds[k]`.
pub fn fly_members(
    scenario: &ScenarioConfig,
    members: &[Member],
    widths: &[usize],
    agents: usize,
    seeds: &[u64],
) -> Result<Vec<FlownEpisode>> {
    members
        .par_iter()
        .zip(seeds.par_iter())
        .map(|(m, &seed)| fly_episode(scenario, actors_from(&m.position, widths, agents)?, seed))
        .collect()
}

/// The algorithm name of PSO-M3DDPG runs.
pub const NAME: &str = "pso-m3ddpg";

/// The learner inside PSO-M3DDPG is always M3DDPG.
pub const LEARNER: Algorithm = Algorithm::M3ddpg;
