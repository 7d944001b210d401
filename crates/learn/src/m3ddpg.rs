//! M3DDPG (Li et al., AAAI 2019) with the MAAL approximation, docs/model.md §7, eqs. 20-28. MADDPG is
//! the same learner with every MAAL step size set to 0 (see `maddpg.rs`).
//!
//! Per agent i and minibatch (x, a, R, x', d), with R the (n-step) return and
//! d = gamma^k (1 - terminated) its bootstrap factor (`replay.rs`, `nstep.rs`):
//!
//! ```text
//! a'_j  = mu'_j(o'_j) (+ clipped noise, optional)          target actions          (eq. 23)
//! a'*   = a' + eps',  eps'_j = -alpha_ij g_j / |g_j|,  g = dQ'_i/da'(x', a')   MAAL (eq. 27)
//! y     = R_i + d Q'_i(x', a'*)                             critic target      (eqs. 22, 28)
//! L_Q   = mean (Q_i(x, a) - y)^2                            critic loss             (eq. 22)
//! a^i   = a with a_i <- mu_i(o_i)
//! a^i*  = a^i + eps,  eps_j = -alpha_ij g_j / |g_j|,  g = dQ_i/da(x, a^i), eps_i = 0 (eq. 26)
//! L_mu  = -mean Q_i(x, a^i*) + l2 mean u_i(o_i)^2            actor loss, through a_i only
//!         (u_i the pre-tanh output, mu_i = tanh(u_i))
//! theta' <- tau theta + (1 - tau) theta'                    soft target update      (eq. 24)
//! ```
//!
//! eps is a constant: no gradient flows through it. The perturbed actor loss is the one
//! that is optimised (the public M3DDPG code computes it and then uses the unperturbed one).
//!
//! Every critic sees its agent's view of the joint state and action *rotated* so that the
//! agent itself comes first: Q_i(o_i, o_{i+1}, .., o_{i-1}, a_i, a_{i+1}, .., a_{i-1}). With
//! `share_networks` (the default; the pursuers are identical) one actor and one critic serve
//! every pursuer, and the n agents' rows of a minibatch go through them as one matrix; with
//! separate networks each agent has its own, exactly MADDPG's layout. Options beyond the
//! paper, each a `[train]` key: a twin critic whose minimum forms the target (Fujimoto et
//! al., 2018), target-action smoothing, delayed actor updates, and the critic's state input
//! (all observations or the agent's own).

use crate::adam::Adam;
use crate::config::{Algorithm, CriticInput, TrainConfig, UpdateBackend};
use crate::cpu_update;
use crate::error::{LearnError, Result};
use crate::network::{matrix, Mlp, OutputActivation};
use crate::noise::standard_normal;
use crate::replay::Batch;
use candle_core::{Device, Tensor, Var};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Norms below this count as a zero gradient: the MAAL step is then 0, not NaN.
const MIN_GRADIENT_NORM: f32 = 1e-12;

/// Action numbers per agent.
pub const ACTION_DIM: usize = 2;

/// The networks and optimisers shared by a set of agents (all pursuers, or one).
#[derive(Debug, Clone)]
pub struct NetSet {
    /// The agents these networks serve, in increasing order.
    pub agents: Vec<usize>,
    /// mu.
    pub actor: Mlp,
    /// Q (the first critic).
    pub critic: Mlp,
    /// The twin critic, when `twin_critic` is set.
    pub critic2: Option<Mlp>,
    /// mu'.
    pub target_actor: Mlp,
    /// Q'.
    pub target_critic: Mlp,
    /// The twin's target.
    pub target_critic2: Option<Mlp>,
    /// The actor's Adam.
    pub actor_opt: Adam,
    /// The critic's Adam.
    pub critic_opt: Adam,
    /// The twin critic's Adam.
    pub critic2_opt: Option<Adam>,
}

/// Mean losses of one update over the network sets.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// Mean of L_Q (the first critic's).
    pub critic_loss: f64,
    /// Mean of L_mu; `None` on an update that delayed the actor.
    pub actor_loss: Option<f64>,
    /// Mean of Q(x, a) over the minibatch (to compare with measured returns).
    pub q_mean: f64,
}

/// The learner: n agents with centralised critics.
#[derive(Debug, Clone)]
pub struct M3ddpg {
    algorithm: Algorithm,
    nets: Vec<NetSet>,
    /// net_of[i]: the set that serves agent i.
    net_of: Vec<usize>,
    obs_dim: usize,
    /// alpha[i][j]: MAAL step of agent j's action in agent i's objective (0 on the diagonal).
    alpha: Vec<Vec<f32>>,
    critic_input: CriticInput,
    tau: f64,
    max_grad_norm: Option<f64>,
    action_l2: f64,
    action_smoothness: f64,
    policy_delay: u64,
    target_noise_std: f64,
    target_noise_clip: f64,
    updates: u64,
    backend: UpdateBackend,
    /// The native update's buffers, one per network set.
    workspaces: Vec<cpu_update::Workspace>,
    device: Device,
}

impl M3ddpg {
    /// A learner for `sides.len()` agents (agents with equal side numbers are team-mates),
    /// each observing `obs_dim` numbers; networks drawn from `rng`. Shared networks need
    /// every agent on one side.
    pub fn new(
        algorithm: Algorithm,
        sides: &[usize],
        obs_dim: usize,
        cfg: &TrainConfig,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let n = sides.len();
        let device = Device::Cpu;
        let state_in = match cfg.critic_input {
            CriticInput::Global => n * obs_dim,
            CriticInput::Own => obs_dim,
        };
        let mut actor_widths = vec![obs_dim];
        actor_widths.extend(cfg.actor_hidden_widths());
        actor_widths.push(ACTION_DIM);
        let mut critic_widths = vec![state_in + n * ACTION_DIM];
        critic_widths.extend(&cfg.hidden);
        critic_widths.push(1);
        let one_side = sides.iter().all(|&s| s == sides[0]);
        let groups: Vec<Vec<usize>> = if cfg.share_networks && one_side {
            vec![(0..n).collect()]
        } else {
            (0..n).map(|i| vec![i]).collect()
        };
        let mut net_of = vec![0; n];
        let mut nets = Vec::with_capacity(groups.len());
        for (g, agents) in groups.into_iter().enumerate() {
            for &i in &agents {
                net_of[i] = g;
            }
            let actor = Mlp::new(&actor_widths, OutputActivation::Tanh, rng, &device)?;
            let critic = Mlp::new(&critic_widths, OutputActivation::Linear, rng, &device)?;
            let critic2 = if cfg.twin_critic {
                Some(Mlp::new(&critic_widths, OutputActivation::Linear, rng, &device)?)
            } else {
                None
            };
            nets.push(NetSet {
                agents,
                target_actor: actor.deep_clone()?,
                target_critic: critic.deep_clone()?,
                target_critic2: critic2.as_ref().map(Mlp::deep_clone).transpose()?,
                actor_opt: Adam::new(&actor, cfg.actor_lr),
                critic_opt: Adam::new(&critic, cfg.critic_lr),
                critic2_opt: critic2.as_ref().map(|c| Adam::new(c, cfg.critic_lr)),
                actor,
                critic,
                critic2,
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
            nets,
            net_of,
            obs_dim,
            alpha,
            critic_input: cfg.critic_input,
            tau: cfg.tau,
            max_grad_norm: (cfg.max_grad_norm > 0.0).then_some(cfg.max_grad_norm),
            action_l2: cfg.action_l2,
            action_smoothness: cfg.action_smoothness,
            policy_delay: cfg.policy_delay.max(1),
            target_noise_std: cfg.target_noise_std,
            target_noise_clip: cfg.target_noise_clip,
            updates: 0,
            backend: cfg.update_backend,
            workspaces: Vec::new(),
            device,
        })
    }

    /// Q_i(s, a) of every agent's first critic for `rows` joint observations (rows x n x
    /// obs_dim) and actions (rows x n x 2), built as the update builds the critic's input;
    /// one value per row and agent, row-major.
    pub fn q_values(&self, obs: &[f32], actions: &[f32], rows: usize) -> Result<Vec<f32>> {
        let (n, od) = (self.n(), self.obs_dim);
        let mut q = vec![0.0; rows * n];
        for set in &self.nets {
            let agents = &set.agents;
            let k = rows * agents.len();
            let (state, sd) = critic_state_rows(self.critic_input, obs, rows, n, od, agents);
            let joint = gather_rotated(actions, rows, n, ACTION_DIM, agents);
            let x = Tensor::cat(
                &[
                    &matrix(&state, k, sd, &self.device)?,
                    &matrix(&joint, k, n * ACTION_DIM, &self.device)?,
                ],
                1,
            )?;
            let out = set.critic.forward(&x, false)?.flatten_all()?.to_vec1::<f32>()?;
            for r in 0..rows {
                for (a, &i) in agents.iter().enumerate() {
                    q[r * n + i] = out[r * agents.len() + a];
                }
            }
        }
        Ok(q)
    }

    /// Gives every actor (and its target) the weights of `actor`, which must have the actors'
    /// widths: a warm start before any update.
    pub fn start_actors_from(&mut self, actor: &Mlp) -> Result<()> {
        for set in &mut self.nets {
            if set.actor.widths() != actor.widths() {
                return Err(LearnError::config(
                    "train.actor_init",
                    format!("{:?}", actor.widths()),
                    &format!(
                        "the starting actor must have the learner's widths {:?}",
                        set.actor.widths()
                    ),
                ));
            }
            set.actor.copy_from(actor)?;
            set.target_actor.copy_from(actor)?;
        }
        Ok(())
    }

    /// Whether updates run on the hand-written CPU path (`update_backend = "native"` on the
    /// CPU) rather than on candle's graph.
    pub fn uses_native_update(&self) -> bool {
        self.backend == UpdateBackend::Native && self.device.is_cpu()
    }

    /// Moves every network to `device` (the optimisers' moments live on the host either way).
    /// On a device other than the CPU the update runs on candle's graph.
    pub fn to_device(&mut self, device: &Device) -> Result<()> {
        for set in &mut self.nets {
            let moved = |m: &Mlp| m.to_device(device);
            set.actor = moved(&set.actor)?;
            set.critic = moved(&set.critic)?;
            set.target_actor = moved(&set.target_actor)?;
            set.target_critic = moved(&set.target_critic)?;
            set.critic2 = set.critic2.as_ref().map(moved).transpose()?;
            set.target_critic2 = set.target_critic2.as_ref().map(moved).transpose()?;
        }
        self.device = device.clone();
        Ok(())
    }

    /// The device the networks live on.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Which algorithm this learner runs.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// Number of agents n.
    pub fn n(&self) -> usize {
        self.net_of.len()
    }

    /// Observation length per agent.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// The network sets (one when shared, n otherwise).
    pub fn nets(&self) -> &[NetSet] {
        &self.nets
    }

    /// Mutable access to the network sets (checkpoint loading).
    pub fn nets_mut(&mut self) -> &mut [NetSet] {
        &mut self.nets
    }

    /// The set serving each agent.
    pub fn net_of(&self) -> &[usize] {
        &self.net_of
    }

    /// Agent i's actor.
    pub fn actor_of(&self, i: usize) -> &Mlp {
        &self.nets[self.net_of[i]].actor
    }

    /// The distinct actors, one per network set (what a PSO member's theta holds).
    pub fn actors(&self) -> Vec<Mlp> {
        self.nets.iter().map(|s| s.actor.clone()).collect()
    }

    /// Updates taken so far (checkpointed: it decides which updates move the actor).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Sets the update counter (checkpoint loading).
    pub fn set_updates(&mut self, updates: u64) {
        self.updates = updates;
    }

    /// The MAAL step sizes, alpha[i][j].
    pub fn alpha(&self) -> &[Vec<f32>] {
        &self.alpha
    }

    /// Deterministic actions mu_i(o_i) for `rows` joint observations (rows x n x obs_dim),
    /// written as rows x n x 2.
    pub fn act(&self, obs: &[f32], rows: usize, actions: &mut [f32]) -> Result<()> {
        act_with(
            &self.actors(),
            &self.net_of,
            self.obs_dim,
            obs,
            rows,
            actions,
            &self.device,
        )
    }

    /// One gradient step of every critic (and, every `policy_delay` updates, every actor) on
    /// `batch`, then the soft target updates. Separate network sets are updated in parallel
    /// on rayon's current pool; `rng` draws the target-smoothing noise.
    pub fn update(&mut self, batch: &Batch, rng: &mut ChaCha8Rng) -> Result<UpdateStats> {
        let n = self.n();
        let b = batch.size;
        let od = self.obs_dim;

        // a'_j = mu'_j(o'_j) for every agent, shared by every critic target (eq. 23).
        let mut next_actions = vec![0.0f32; b * n * ACTION_DIM];
        let native = self.uses_native_update();
        if native {
            self.workspaces.resize_with(self.nets.len(), Default::default);
            for (set, work) in self.nets.iter().zip(&mut self.workspaces) {
                cpu_update::load_params(set, work)?;
                cpu_update::target_actions(set, work, &batch.next_state, b, n, &mut next_actions);
            }
        } else {
            let target_actors: Vec<Mlp> = self.nets.iter().map(|s| s.target_actor.clone()).collect();
            act_with(
                &target_actors,
                &self.net_of,
                od,
                &batch.next_state,
                b,
                &mut next_actions,
                &self.device,
            )?;
        }
        if self.target_noise_std > 0.0 {
            let (std, clip) = (self.target_noise_std, self.target_noise_clip);
            for a in next_actions.iter_mut() {
                let noise = (std * standard_normal(rng)).clamp(-clip, clip);
                *a = (*a as f64 + noise).clamp(-1.0, 1.0) as f32;
            }
        }

        let update_actor = (self.updates + 1) % self.policy_delay == 0;
        let inputs = UpdateInputs {
            batch,
            next_actions: &next_actions,
            n,
            obs_dim: od,
            critic_input: self.critic_input,
            alpha: &self.alpha,
            max_grad_norm: self.max_grad_norm,
            action_l2: self.action_l2,
            action_smoothness: self.action_smoothness,
            tau: self.tau,
            update_actor,
        };
        let results: Vec<SetLosses> = if native {
            self.nets
                .par_iter_mut()
                .zip(self.workspaces.par_iter_mut())
                .map(|(set, work)| cpu_update::update_set(set, work, &inputs))
                .collect::<Result<_>>()?
        } else {
            let device = &self.device;
            self.nets
                .par_iter_mut()
                .map(|set| update_set(set, &inputs, device))
                .collect::<Result<_>>()?
        };
        self.updates += 1;
        let sets = results.len() as f64;
        Ok(UpdateStats {
            critic_loss: results.iter().map(|r| r.critic).sum::<f64>() / sets,
            actor_loss: update_actor.then(|| results.iter().map(|r| r.actor).sum::<f64>() / sets),
            q_mean: results.iter().map(|r| r.q_mean).sum::<f64>() / sets,
        })
    }
}

/// What every network set's update reads, on either path.
pub(crate) struct UpdateInputs<'a> {
    /// The minibatch.
    pub batch: &'a Batch,
    /// a' for every agent of every transition (b x n x 2), target noise included.
    pub next_actions: &'a [f32],
    /// Agents n.
    pub n: usize,
    /// Observation length.
    pub obs_dim: usize,
    /// What the critic sees.
    pub critic_input: CriticInput,
    /// alpha[i][j], the MAAL steps.
    pub alpha: &'a [Vec<f32>],
    /// Gradient-norm clip.
    pub max_grad_norm: Option<f64>,
    /// The actor's penalty on u^2.
    pub action_l2: f64,
    /// The actor's temporal smoothness weight on (mu(o) - mu(o'))^2.
    pub action_smoothness: f64,
    /// Soft update rate.
    pub tau: f64,
    /// Whether this update moves the actor.
    pub update_actor: bool,
}

/// Mean losses of one network set's update.
pub(crate) struct SetLosses {
    /// Mean L_Q of the first critic.
    pub critic: f64,
    /// L_mu (0 when the actor did not move).
    pub actor: f64,
    /// Mean Q(x, a).
    pub q_mean: f64,
}

/// Deterministic joint actions: agent i acts with `actors[net_of[i]]`. Each actor runs once
/// over all rows of all its agents.
pub fn act_with(
    actors: &[Mlp],
    net_of: &[usize],
    obs_dim: usize,
    obs: &[f32],
    rows: usize,
    actions: &mut [f32],
    device: &Device,
) -> Result<()> {
    let n = net_of.len();
    // A wrong `rows` or buffer is the caller's mistake: say so instead of slicing past the end.
    for (what, expected, got) in [
        ("observations (rows x n x obs_dim)", rows * n * obs_dim, obs.len()),
        ("actions (rows x n x 2)", rows * n * ACTION_DIM, actions.len()),
    ] {
        if expected != got {
            return Err(pursuit_sim::SimError::Length { what, expected, got }.into());
        }
    }
    for (s, actor) in actors.iter().enumerate() {
        let agents: Vec<usize> = (0..n).filter(|&i| net_of[i] == s).collect();
        let input = gather_own_rows(obs, rows, n, obs_dim, &agents);
        let out = actor
            .forward(&matrix(&input, rows * agents.len(), obs_dim, device)?, false)?
            .flatten_all()?
            .to_vec1::<f32>()?;
        for r in 0..rows {
            for (k, &i) in agents.iter().enumerate() {
                let src = (r * agents.len() + k) * ACTION_DIM;
                let dst = (r * n + i) * ACTION_DIM;
                actions[dst..dst + ACTION_DIM].copy_from_slice(&out[src..src + ACTION_DIM]);
            }
        }
    }
    Ok(())
}

/// Agent-rows of a joint block (rows x n x width), row r's agents in `agents` order.
fn gather_own_rows(joint: &[f32], rows: usize, n: usize, width: usize, agents: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(rows * agents.len() * width);
    gather_own_rows_into(joint, rows, n, width, agents, &mut out);
    out
}

/// `gather_own_rows` into a reused buffer.
pub(crate) fn gather_own_rows_into(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
    out: &mut Vec<f32>,
) {
    out.clear();
    if agents.len() == n {
        out.extend_from_slice(&joint[..rows * n * width]);
        return;
    }
    for r in 0..rows {
        for &i in agents {
            let start = (r * n + i) * width;
            out.extend_from_slice(&joint[start..start + width]);
        }
    }
}

/// The joint block (rows x n x width) rotated for each agent in `agents`: for row r and agent
/// i, the n blocks in the order i, i+1, .., i-1. One output row per (r, agent).
fn gather_rotated(joint: &[f32], rows: usize, n: usize, width: usize, agents: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(rows * agents.len() * n * width);
    gather_rotated_into(joint, rows, n, width, agents, &mut out);
    out
}

/// `gather_rotated` into a reused buffer.
pub(crate) fn gather_rotated_into(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
    out: &mut Vec<f32>,
) {
    out.clear();
    for r in 0..rows {
        let row = &joint[r * n * width..(r + 1) * n * width];
        for &i in agents {
            out.extend_from_slice(&row[i * width..]);
            out.extend_from_slice(&row[..i * width]);
        }
    }
}

/// The critic's state input for each agent in `agents` and each of `rows` joint
/// observations (rows x n x obs_dim): its own observation, or all of them rotated so that
/// its own comes first. Returns the rows and their width.
fn critic_state_rows(
    input: CriticInput,
    joint: &[f32],
    rows: usize,
    n: usize,
    obs_dim: usize,
    agents: &[usize],
) -> (Vec<f32>, usize) {
    match input {
        CriticInput::Global => (gather_rotated(joint, rows, n, obs_dim, agents), n * obs_dim),
        CriticInput::Own => (gather_own_rows(joint, rows, n, obs_dim, agents), obs_dim),
    }
}

/// Critic and (maybe) actor step of one network set over the rows of all its agents.
fn update_set(set: &mut NetSet, d: &UpdateInputs<'_>, dev: &Device) -> Result<SetLosses> {
    let (n, od, b) = (d.n, d.obs_dim, d.batch.size);
    let agents = set.agents.clone();
    let rows = b * agents.len();
    let (x, sd) = critic_state_rows(d.critic_input, &d.batch.state, b, n, od, &agents);
    let (x_next, _) = critic_state_rows(d.critic_input, &d.batch.next_state, b, n, od, &agents);
    let x = matrix(&x, rows, sd, dev)?;
    let x_next = matrix(&x_next, rows, sd, dev)?;
    let actions = gather_rotated(&d.batch.action, b, n, ACTION_DIM, &agents);
    let next_actions = matrix(
        &gather_rotated(d.next_actions, b, n, ACTION_DIM, &agents),
        rows,
        n * ACTION_DIM,
        dev,
    )?;
    let reward: Vec<f32> = (0..b)
        .flat_map(|r| agents.iter().map(move |&i| d.batch.reward[r * n + i]))
        .collect();
    let discount: Vec<f32> = (0..b)
        .flat_map(|r| std::iter::repeat_n(d.batch.discount[r], agents.len()))
        .collect();
    // alpha in rotated order: block k of agent i's row is agent (i + k) mod n.
    let alpha_rows: Vec<f32> = (0..b)
        .flat_map(|_| {
            agents
                .iter()
                .flat_map(|&i| (0..n).map(move |k| d.alpha[i][(i + k) % n]))
        })
        .collect();

    let targets: Vec<&Mlp> = std::iter::once(&set.target_critic)
        .chain(set.target_critic2.as_ref())
        .collect();
    let y = critic_target(
        &targets,
        &x_next,
        &next_actions,
        &matrix(&reward, rows, 1, dev)?,
        &matrix(&discount, rows, 1, dev)?,
        &alpha_rows,
    )?;
    let input = Tensor::cat(&[&x, &matrix(&actions, rows, n * ACTION_DIM, dev)?], 1)?;
    let q = set.critic.forward(&input, true)?;
    let q_mean = q.mean_all()?.to_scalar::<f32>()? as f64;
    let critic_loss = (q - &y)?.sqr()?.mean_all()?;
    let grads = critic_loss.backward()?;
    set.critic_opt.step(&set.critic, &grads, d.max_grad_norm)?;
    if let (Some(c2), Some(opt)) = (&set.critic2, &mut set.critic2_opt) {
        let loss2 = (c2.forward(&input, true)? - &y)?.sqr()?.mean_all()?;
        let grads = loss2.backward()?;
        opt.step(c2, &grads, d.max_grad_norm)?;
    }

    let mut actor_loss_value = 0.0;
    if d.update_actor {
        // Actor: ascend Q_i through a_i, the others' actions perturbed by MAAL (eq. 26).
        let own_obs = gather_own_rows(&d.batch.state, b, n, od, &agents);
        let pre = set
            .actor
            .forward_linear(&matrix(&own_obs, rows, od, dev)?, true)?;
        let mu = pre.tanh()?;
        let mu_values = mu.flatten_all()?.to_vec1::<f32>()?;
        let mut with_mu = actions.clone();
        for r in 0..rows {
            let at = r * n * ACTION_DIM;
            with_mu[at..at + ACTION_DIM].copy_from_slice(&mu_values[r * ACTION_DIM..(r + 1) * ACTION_DIM]);
        }
        let with_mu = matrix(&with_mu, rows, n * ACTION_DIM, dev)?;
        let joint = if n > 1 {
            let perturbed = maal_actions(&set.critic, &x, &with_mu, &alpha_rows)?;
            let others = perturbed.narrow(1, ACTION_DIM, (n - 1) * ACTION_DIM)?;
            Tensor::cat(&[&mu, &others], 1)?
        } else {
            mu.clone()
        };
        let q_pi = set.critic.forward(&Tensor::cat(&[&x, &joint], 1)?, false)?;
        // The penalty acts on the pre-tanh value: it keeps the actor out of tanh's flat tails,
        // where a penalty on mu itself would have no gradient left.
        let mut actor_loss = (q_pi.mean_all()?.neg()? + pre.sqr()?.mean_all()?.affine(d.action_l2, 0.0)?)?;
        if d.action_smoothness > 0.0 {
            // Both ends carry the actor's gradient (CAPS's temporal term).
            let own_next = gather_own_rows(&d.batch.next_state, b, n, od, &agents);
            let mu_next = set
                .actor
                .forward_linear(&matrix(&own_next, rows, od, dev)?, true)?
                .tanh()?;
            let smooth = (&mu - &mu_next)?.sqr()?.mean_all()?;
            actor_loss = (actor_loss + smooth.affine(d.action_smoothness, 0.0)?)?;
        }
        let grads = actor_loss.backward()?;
        set.actor_opt.step(&set.actor, &grads, d.max_grad_norm)?;
        set.target_actor.soft_update_from(&set.actor, d.tau)?;
        actor_loss_value = actor_loss.to_scalar::<f32>()? as f64;
    }

    // eq. 24.
    set.target_critic.soft_update_from(&set.critic, d.tau)?;
    if let (Some(t2), Some(c2)) = (&set.target_critic2, &set.critic2) {
        t2.soft_update_from(c2, d.tau)?;
    }
    Ok(SetLosses {
        critic: critic_loss.to_scalar::<f32>()? as f64,
        actor: actor_loss_value,
        q_mean,
    })
}

/// y = R + d min_k Q'_k(x', a'*) with a'* the MAAL-perturbed target actions, perturbed
/// along the first target critic's gradient (eqs. 22, 27-28). `discount` is gamma^steps where
/// the episode went on and 0 after a termination, so truncations bootstrap and terminations
/// do not. `alpha_rows` holds each row's n step sizes in the critic's (rotated) agent order.
pub fn critic_target(
    target_critics: &[&Mlp],
    next_state: &Tensor,
    next_actions: &Tensor,
    reward: &Tensor,
    discount: &Tensor,
    alpha_rows: &[f32],
) -> Result<Tensor> {
    let next_star = maal_actions(target_critics[0], next_state, next_actions, alpha_rows)?;
    let input = Tensor::cat(&[next_state, &next_star], 1)?;
    let mut q_next = target_critics[0].forward(&input, false)?;
    for critic in &target_critics[1..] {
        q_next = q_next.minimum(&critic.forward(&input, false)?)?;
    }
    Ok((reward + (q_next * discount)?)?.detach())
}

/// MAAL (eqs. 25-27): every agent j's action moves one normalised gradient step down
/// `critic`, a*_j = a_j - alpha_j g_j / |g_j| with g = dQ/da at (state, joint); returned as
/// a constant tensor. `alpha_rows` holds n step sizes per row (one row's alphas may be given
/// for all rows by passing exactly n numbers). With every alpha zero (MADDPG) the actions are
/// returned unchanged.
pub fn maal_actions(critic: &Mlp, state: &Tensor, joint: &Tensor, alpha_rows: &[f32]) -> Result<Tensor> {
    if alpha_rows.iter().all(|&a| a == 0.0) {
        return Ok(joint.detach());
    }
    let (rows, width) = joint.dims2()?;
    let n = width / ACTION_DIM;
    let actions = Var::from_tensor(&joint.detach())?;
    let q = critic.forward(&Tensor::cat(&[state, actions.as_tensor()], 1)?, false)?;
    let grads = q.sum_all()?.backward()?;
    let gradient = grads
        .get(actions.as_tensor())
        .expect("Q depends on the actions")
        .flatten_all()?
        .to_vec1::<f32>()?;
    let mut perturbed = joint.detach().flatten_all()?.to_vec1::<f32>()?;
    for r in 0..rows {
        let alpha = if alpha_rows.len() == n {
            alpha_rows
        } else {
            &alpha_rows[r * n..(r + 1) * n]
        };
        let g = &gradient[r * width..(r + 1) * width];
        let eps = maal_perturbation(g, alpha);
        for (a, e) in perturbed[r * width..(r + 1) * width].iter_mut().zip(eps) {
            *a += e;
        }
    }
    Ok(matrix(&perturbed, rows, width, joint.device())?)
}

/// eps_j = -alpha_j g_j / |g_j| per agent block of one sample's gradient `g` (2 numbers per
/// agent); 0 where alpha_j is 0 or the gradient vanishes.
pub fn maal_perturbation(g: &[f32], alpha: &[f32]) -> Vec<f32> {
    let mut eps = Vec::with_capacity(g.len());
    maal_perturbation_into(g, alpha, &mut eps);
    eps
}

/// `maal_perturbation` into a reused buffer.
pub(crate) fn maal_perturbation_into(g: &[f32], alpha: &[f32], eps: &mut Vec<f32>) {
    eps.clear();
    eps.resize(g.len(), 0.0);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_puts_each_agent_first() {
        // 1 row, 3 agents, width 2: blocks A B C.
        let joint = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5];
        let out = gather_rotated(&joint, 1, 3, 2, &[0, 1, 2]);
        assert_eq!(
            out,
            vec![
                1.0, 1.5, 2.0, 2.5, 3.0, 3.5, // agent 0: A B C
                2.0, 2.5, 3.0, 3.5, 1.0, 1.5, // agent 1: B C A
                3.0, 3.5, 1.0, 1.5, 2.0, 2.5, // agent 2: C A B
            ]
        );
        assert_eq!(gather_own_rows(&joint, 1, 3, 2, &[2]), vec![3.0, 3.5]);
        assert_eq!(
            gather_rotated(&joint, 1, 3, 2, &[1]),
            vec![2.0, 2.5, 3.0, 3.5, 1.0, 1.5]
        );
    }

    #[test]
    fn a_warm_start_sets_actor_and_target_and_refuses_other_widths() {
        use rand::SeedableRng;
        let cfg = TrainConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut learner = M3ddpg::new(Algorithm::M3ddpg, &[0, 0], 6, &cfg, &mut rng).unwrap();
        let mut widths = vec![6];
        widths.extend(cfg.actor_hidden_widths());
        widths.push(ACTION_DIM);
        let start = Mlp::new(&widths, OutputActivation::Tanh, &mut rng, &Device::Cpu).unwrap();
        learner.start_actors_from(&start).unwrap();
        let want = start.flatten().unwrap();
        for set in learner.nets() {
            assert_eq!(set.actor.flatten().unwrap(), want);
            assert_eq!(set.target_actor.flatten().unwrap(), want);
        }
        let narrow = Mlp::new(
            &[6, 8, ACTION_DIM],
            OutputActivation::Tanh,
            &mut rng,
            &Device::Cpu,
        )
        .unwrap();
        let err = learner.start_actors_from(&narrow).unwrap_err().to_string();
        assert!(err.contains("train.actor_init"), "{err}");
    }
}
