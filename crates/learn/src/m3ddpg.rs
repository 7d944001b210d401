//! M3DDPG (Li et al., AAAI 2019) with the MAAL approximation, SPEC 7, eqs. 20-28. MADDPG is
//! the same learner with every MAAL step size set to 0 (see `maddpg.rs`).
//!
//! Per agent i and minibatch (x, a, r, x', done):
//!
//! ```text
//! a'_j  = mu'_j(o'_j)                                    target actions            (eq. 23)
//! a'*   = a' + eps',  eps'_j = -alpha_ij g_j / |g_j|,  g = dQ'_i/da'(x', a')   MAAL (eq. 27)
//! y     = r_i + gamma (1 - terminated) Q'_i(x', a'*)     critic target        (eqs. 22, 28)
//! L_Q   = mean (Q_i(x, a) - y)^2                         critic loss               (eq. 22)
//! a^i   = a with a_i <- mu_i(o_i)
//! a^i*  = a^i + eps,  eps_j = -alpha_ij g_j / |g_j|,  g = dQ_i/da(x, a^i), eps_i = 0 (eq. 26)
//! L_mu  = -mean Q_i(x, a^i*) + l2 mean mu_i(o_i)^2       actor loss, through a_i only
//! theta' <- tau theta + (1 - tau) theta'                 soft target update        (eq. 24)
//! ```
//!
//! eps is a constant: no gradient flows through it. The perturbed actor loss is the one
//! that is optimised (the public M3DDPG code computes it and then uses the unperturbed one).

use crate::adam::Adam;
use crate::config::{Algorithm, TrainConfig};
use crate::error::Result;
use crate::network::{matrix, Mlp, OutputActivation};
use crate::replay::Batch;
use candle_core::{Device, Tensor, Var};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Norms below this count as a zero gradient: the MAAL step is then 0, not NaN.
const MIN_GRADIENT_NORM: f32 = 1e-12;

/// One agent's four networks and two optimisers.
#[derive(Debug, Clone)]
pub struct AgentNets {
    /// mu_i.
    pub actor: Mlp,
    /// Q_i.
    pub critic: Mlp,
    /// mu'_i.
    pub target_actor: Mlp,
    /// Q'_i.
    pub target_critic: Mlp,
    /// The actor's Adam.
    pub actor_opt: Adam,
    /// The critic's Adam.
    pub critic_opt: Adam,
}

/// Mean losses of one update over the agents.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// Mean over agents of L_Q.
    pub critic_loss: f64,
    /// Mean over agents of L_mu.
    pub actor_loss: f64,
}

/// The learner: n agents with centralised critics.
#[derive(Debug, Clone)]
pub struct M3ddpg {
    algorithm: Algorithm,
    agents: Vec<AgentNets>,
    obs_dim: usize,
    /// alpha[i][j]: MAAL step of agent j's action in agent i's objective (0 on the diagonal).
    alpha: Vec<Vec<f32>>,
    gamma: f64,
    tau: f64,
    max_grad_norm: Option<f64>,
    action_l2: f64,
    device: Device,
}

/// Action numbers per agent.
pub const ACTION_DIM: usize = 2;

impl M3ddpg {
    /// A learner for `sides.len()` agents (agents with equal side numbers are team-mates),
    /// each observing `obs_dim` numbers; networks drawn from `rng`.
    pub fn new(
        algorithm: Algorithm,
        sides: &[usize],
        obs_dim: usize,
        cfg: &TrainConfig,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let n = sides.len();
        let device = Device::Cpu;
        let state_dim = n * obs_dim;
        let mut actor_widths = vec![obs_dim];
        actor_widths.extend(&cfg.hidden);
        actor_widths.push(ACTION_DIM);
        let mut critic_widths = vec![state_dim + n * ACTION_DIM];
        critic_widths.extend(&cfg.hidden);
        critic_widths.push(1);
        let mut agents = Vec::with_capacity(n);
        for _ in 0..n {
            let actor = Mlp::new(&actor_widths, OutputActivation::Tanh, rng, &device)?;
            let critic = Mlp::new(&critic_widths, OutputActivation::Linear, rng, &device)?;
            agents.push(AgentNets {
                target_actor: actor.deep_clone()?,
                target_critic: critic.deep_clone()?,
                actor_opt: Adam::new(&actor, cfg.actor_lr),
                critic_opt: Adam::new(&critic, cfg.critic_lr),
                actor,
                critic,
            });
        }
        // MADDPG is the alpha = 0 case; PSO-M3DDPG's learner is M3DDPG.
        let maal = algorithm != Algorithm::Maddpg;
        let alpha = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if !maal || i == j {
                            0.0
                        } else if sides[i] == sides[j] {
                            cfg.maal_alpha_teammate as f32
                        } else {
                            cfg.maal_alpha_opponent as f32
                        }
                    })
                    .collect()
            })
            .collect();
        Ok(M3ddpg {
            algorithm,
            agents,
            obs_dim,
            alpha,
            gamma: cfg.gamma,
            tau: cfg.tau,
            max_grad_norm: (cfg.max_grad_norm > 0.0).then_some(cfg.max_grad_norm),
            action_l2: cfg.action_l2,
            device,
        })
    }

    /// Which algorithm this learner runs.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// Number of agents n.
    pub fn n(&self) -> usize {
        self.agents.len()
    }

    /// Observation length per agent.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// The agents' networks.
    pub fn agents(&self) -> &[AgentNets] {
        &self.agents
    }

    /// Mutable access to the agents' networks (checkpoint loading).
    pub fn agents_mut(&mut self) -> &mut [AgentNets] {
        &mut self.agents
    }

    /// The MAAL step sizes, alpha[i][j].
    pub fn alpha(&self) -> &[Vec<f32>] {
        &self.alpha
    }

    /// Deterministic actions mu_i(o_i) for `rows` joint observations (rows x n x obs_dim),
    /// written as rows x n x 2.
    pub fn act(&self, obs: &[f32], rows: usize, actions: &mut [f32]) -> Result<()> {
        let actors: Vec<&Mlp> = self.agents.iter().map(|a| &a.actor).collect();
        act_with(&actors, self.obs_dim, obs, rows, actions, &self.device)
    }

    /// One gradient step of every agent's critic and actor on `batch`, then the soft target
    /// updates. Agents are updated in parallel on rayon's current pool.
    pub fn update(&mut self, batch: &Batch) -> Result<UpdateStats> {
        let n = self.n();
        let b = batch.size;
        let state_dim = n * self.obs_dim;
        let dev = &self.device;
        let state = matrix(&batch.state, b, state_dim, dev)?;
        let next_state = matrix(&batch.next_state, b, state_dim, dev)?;
        let action = matrix(&batch.action, b, n * ACTION_DIM, dev)?;
        let not_terminated: Vec<f32> = batch.terminated.iter().map(|t| 1.0 - t).collect();
        let not_terminated = matrix(&not_terminated, b, 1, dev)?;

        // a'_j = mu'_j(o'_j), shared by every agent's critic target (eq. 23).
        let mut next_actions = Vec::with_capacity(n);
        for (j, agent) in self.agents.iter().enumerate() {
            let next_obs = next_state
                .narrow(1, j * self.obs_dim, self.obs_dim)?
                .contiguous()?;
            next_actions.push(agent.target_actor.forward(&next_obs, false)?);
        }
        let next_actions = Tensor::cat(&next_actions, 1)?;

        let shared = SharedBatch {
            state: &state,
            next_state: &next_state,
            action: &action,
            next_actions: &next_actions,
            not_terminated: &not_terminated,
            reward: &batch.reward,
            size: b,
        };
        let hyper = Hyper {
            obs_dim: self.obs_dim,
            gamma: self.gamma,
            max_grad_norm: self.max_grad_norm,
            action_l2: self.action_l2,
            tau: self.tau,
            n,
        };
        let alpha = &self.alpha;
        let losses: Vec<(f64, f64)> = self
            .agents
            .par_iter_mut()
            .enumerate()
            .map(|(i, agent)| update_agent(i, agent, &alpha[i], &shared, &hyper))
            .collect::<Result<_>>()?;
        Ok(UpdateStats {
            critic_loss: losses.iter().map(|l| l.0).sum::<f64>() / n as f64,
            actor_loss: losses.iter().map(|l| l.1).sum::<f64>() / n as f64,
        })
    }
}

/// Deterministic joint actions from a set of actors (one per agent).
pub fn act_with(
    actors: &[&Mlp],
    obs_dim: usize,
    obs: &[f32],
    rows: usize,
    actions: &mut [f32],
    device: &Device,
) -> Result<()> {
    let n = actors.len();
    let joint = matrix(obs, rows, n * obs_dim, device)?;
    for (i, actor) in actors.iter().enumerate() {
        let o = joint.narrow(1, i * obs_dim, obs_dim)?.contiguous()?;
        let a = actor.forward(&o, false)?.to_vec2::<f32>()?;
        for (r, row) in a.iter().enumerate() {
            actions[(r * n + i) * ACTION_DIM..(r * n + i + 1) * ACTION_DIM].copy_from_slice(row);
        }
    }
    Ok(())
}

struct SharedBatch<'a> {
    state: &'a Tensor,
    next_state: &'a Tensor,
    action: &'a Tensor,
    next_actions: &'a Tensor,
    not_terminated: &'a Tensor,
    reward: &'a [f32],
    size: usize,
}

struct Hyper {
    obs_dim: usize,
    gamma: f64,
    max_grad_norm: Option<f64>,
    action_l2: f64,
    tau: f64,
    n: usize,
}

/// Critic and actor step of agent i; returns (critic loss, actor loss).
fn update_agent(
    i: usize,
    agent: &mut AgentNets,
    alpha: &[f32],
    d: &SharedBatch<'_>,
    h: &Hyper,
) -> Result<(f64, f64)> {
    let dev = d.state.device();
    let reward: Vec<f32> = (0..d.size).map(|r| d.reward[r * h.n + i]).collect();
    let reward = matrix(&reward, d.size, 1, dev)?;
    let y = critic_target(
        &agent.target_critic,
        d.next_state,
        d.next_actions,
        &reward,
        d.not_terminated,
        h.gamma,
        alpha,
    )?;
    let q = agent
        .critic
        .forward(&Tensor::cat(&[d.state, d.action], 1)?, true)?;
    let critic_loss = (q - y)?.sqr()?.mean_all()?;
    let grads = critic_loss.backward()?;
    agent.critic_opt.step(&agent.critic, &grads, h.max_grad_norm)?;

    // Actor: ascend Q_i through a_i, the others' actions perturbed by MAAL (eq. 26).
    let obs = d.state.narrow(1, i * h.obs_dim, h.obs_dim)?.contiguous()?;
    let mu = agent.actor.forward(&obs, true)?;
    let with_mu = replace_block(d.action, &mu.detach(), i)?;
    let perturbed = maal_actions(&agent.critic, d.state, &with_mu, alpha)?;
    let joint = replace_block(&perturbed, &mu, i)?;
    let q_pi = agent
        .critic
        .forward(&Tensor::cat(&[d.state, &joint], 1)?, false)?;
    let actor_loss = (q_pi.mean_all()?.neg()? + mu.sqr()?.mean_all()?.affine(h.action_l2, 0.0)?)?;
    let grads = actor_loss.backward()?;
    agent.actor_opt.step(&agent.actor, &grads, h.max_grad_norm)?;

    // eq. 24.
    agent.target_actor.soft_update_from(&agent.actor, h.tau)?;
    agent.target_critic.soft_update_from(&agent.critic, h.tau)?;
    Ok((
        critic_loss.to_scalar::<f32>()? as f64,
        actor_loss.to_scalar::<f32>()? as f64,
    ))
}

/// y = r_i + gamma (1 - terminated) Q'_i(x', a'*) with a'* the MAAL-perturbed target
/// actions (eqs. 22, 27-28): no bootstrap after a termination, bootstrap after a truncation.
pub fn critic_target(
    target_critic: &Mlp,
    next_state: &Tensor,
    next_actions: &Tensor,
    reward: &Tensor,
    not_terminated: &Tensor,
    gamma: f64,
    alpha: &[f32],
) -> Result<Tensor> {
    let next_star = maal_actions(target_critic, next_state, next_actions, alpha)?;
    let q_next = target_critic.forward(&Tensor::cat(&[next_state, &next_star], 1)?, false)?;
    Ok((reward + (q_next * not_terminated)?.affine(gamma, 0.0)?)?.detach())
}

/// The joint action with agent i's block (columns 2i, 2i+1) replaced by `block`.
fn replace_block(joint: &Tensor, block: &Tensor, i: usize) -> Result<Tensor> {
    let width = joint.dims()[1];
    let mut parts = Vec::with_capacity(3);
    if i > 0 {
        parts.push(joint.narrow(1, 0, i * ACTION_DIM)?);
    }
    parts.push(block.clone());
    let after = width - (i + 1) * ACTION_DIM;
    if after > 0 {
        parts.push(joint.narrow(1, (i + 1) * ACTION_DIM, after)?);
    }
    Ok(Tensor::cat(&parts, 1)?)
}

/// MAAL (eqs. 25-27): every agent j's action moves one normalised gradient step down
/// `critic`, a*_j = a_j - alpha_j g_j / |g_j| with g = dQ/da at (state, joint); returned as
/// a constant tensor. With every alpha zero (MADDPG) the actions are returned unchanged.
pub fn maal_actions(critic: &Mlp, state: &Tensor, joint: &Tensor, alpha: &[f32]) -> Result<Tensor> {
    if alpha.iter().all(|&a| a == 0.0) {
        return Ok(joint.detach());
    }
    let actions = Var::from_tensor(&joint.detach())?;
    let q = critic.forward(&Tensor::cat(&[state, actions.as_tensor()], 1)?, false)?;
    let grads = q.sum_all()?.backward()?;
    let gradient = grads
        .get(actions.as_tensor())
        .expect("Q depends on the actions")
        .to_vec2::<f32>()?;
    let mut perturbed = joint.detach().to_vec2::<f32>()?;
    for (row, g) in perturbed.iter_mut().zip(&gradient) {
        let eps = maal_perturbation(g, alpha);
        for (a, e) in row.iter_mut().zip(eps) {
            *a += e;
        }
    }
    let rows = perturbed.len();
    let flat: Vec<f32> = perturbed.into_iter().flatten().collect();
    Ok(matrix(&flat, rows, alpha.len() * ACTION_DIM, joint.device())?)
}

/// eps_j = -alpha_j g_j / |g_j| per agent block of one sample's gradient `g` (2 numbers per
/// agent); 0 where alpha_j is 0 or the gradient vanishes.
pub fn maal_perturbation(g: &[f32], alpha: &[f32]) -> Vec<f32> {
    let mut eps = vec![0.0; g.len()];
    for (j, &a) in alpha.iter().enumerate() {
        let block = &g[j * ACTION_DIM..(j + 1) * ACTION_DIM];
        let norm = block.iter().map(|x| x * x).sum::<f32>().sqrt();
        if a == 0.0 || norm < MIN_GRADIENT_NORM {
            continue;
        }
        for k in 0..ACTION_DIM {
            eps[j * ACTION_DIM + k] = -a * block[k] / norm;
        }
    }
    eps
}
