//! M3DDPG (Li et al., AAAI 2019) with the MAAL approximation, docs/model.md §7, eqs. 20-28.
//! MADDPG (Lowe et al., NeurIPS 2017; eqs. 20-24) is the same learner with every MAAL step
//! size alpha = 0, so both share one tested update.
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
//! [`M3ddpg::update`] takes these steps in this order for every network set, through
//! `backend.rs`'s `SetUpdate`: candle's graph (`candle_update.rs`, also on CUDA) or the
//! hand-written CPU path (`native_update.rs`, the default), chosen once by
//! `train.update_backend` and the device. eq. 27's perturbation itself is
//! `backend::maal_perturbation`, shared by both.
//!
//! Every critic sees its agent's view of the joint state and action *rotated* so that the
//! agent itself comes first: Q_i(o_i, o_{i+1}, .., o_{i-1}, a_i, a_{i+1}, .., a_{i-1}). With
//! `share_networks` (the default; the pursuers are identical) one actor and one critic serve
//! every pursuer, and the n agents' rows of a minibatch go through them as one matrix; with
//! separate networks each agent has its own, exactly MADDPG's layout. Options beyond the
//! paper, each a `[train]` key (docs/model.md §7b, eqs. M1-M2): a twin critic whose minimum forms the target (Fujimoto et
//! al., 2018), target-action smoothing, delayed actor updates, and the critic's state input
//! (all observations or the agent's own).

use crate::data::noise::standard_normal;
use crate::data::replay::Batch;
use crate::error::{LearnError, Result};
use crate::nets::adam::Adam;
pub use crate::nets::backend::{maal_perturbation, AgentOrder, NetSet, ACTION_DIM};
use crate::nets::backend::{SetUpdate, UpdateInputs};
use crate::nets::candle_update::{self, CandleSet};
pub use crate::nets::candle_update::{act_with, critic_target, maal_actions};
use crate::nets::native_update::NativeSet;
use crate::nets::network::{Mlp, OutputActivation};
use candle_core::Device;
use pursuit_runs::config::{Algorithm, CriticInput, TrainConfig, UpdateBackend};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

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
    /// The order each agent's critic sees the agents in (one team: cyclic).
    order: AgentOrder,
    /// frozen[s]: set s is never updated (`pursuit exploit`'s fixed side).
    frozen: Vec<bool>,
    critic_input: CriticInput,
    tau: f64,
    max_grad_norm: Option<f64>,
    action_l2: f64,
    action_smoothness: f64,
    policy_delay: u64,
    actor_warmup_updates: u64,
    target_noise_std: f64,
    target_noise_clip: f64,
    updates: u64,
    backend: UpdateBackend,
    /// Each network set's update on the chosen backend, made at the first update.
    updaters: Updaters,
    device: Device,
}

/// The backends' per-set state. A copy of a learner starts without it: the buffers are
/// rebuilt, and the parameters read from the networks, at its next update.
#[derive(Default)]
struct Updaters(Vec<Box<dyn SetUpdate>>);

impl Clone for Updaters {
    fn clone(&self) -> Self {
        Updaters::default()
    }
}

impl std::fmt::Debug for Updaters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} set updaters", self.0.len())
    }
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
        // Shared networks: one set per side (the identical pursuers; the identical evaders of
        // the two-sided game), in side order.
        let groups: Vec<Vec<usize>> = if cfg.share_networks {
            let mut side_list: Vec<usize> = sides.to_vec();
            side_list.sort_unstable();
            side_list.dedup();
            side_list
                .iter()
                .map(|&s| (0..n).filter(|&i| sides[i] == s).collect())
                .collect()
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
            order: AgentOrder::for_sides(sides),
            frozen: Vec::new(),
            critic_input: cfg.critic_input,
            tau: cfg.tau,
            max_grad_norm: (cfg.max_grad_norm > 0.0).then_some(cfg.max_grad_norm),
            action_l2: cfg.action_l2,
            action_smoothness: cfg.action_smoothness,
            policy_delay: cfg.policy_delay.max(1),
            actor_warmup_updates: cfg.actor_warmup_updates,
            target_noise_std: cfg.target_noise_std,
            target_noise_clip: cfg.target_noise_clip,
            updates: 0,
            backend: cfg.update_backend,
            updaters: Updaters::default(),
            device,
        })
    }

    /// Q_i(s, a) of every agent's first critic for `rows` joint observations (rows x n x
    /// obs_dim) and actions (rows x n x 2), built as the update builds the critic's input;
    /// one value per row and agent, row-major.
    pub fn q_values(&self, obs: &[f32], actions: &[f32], rows: usize) -> Result<Vec<f32>> {
        let n = self.n();
        let mut q = vec![0.0; rows * n];
        for set in &self.nets {
            let out = candle_update::critic_values(
                set,
                self.critic_input,
                &self.order,
                obs,
                actions,
                rows,
                n,
                &self.device,
            )?;
            for r in 0..rows {
                for (a, &i) in set.agents.iter().enumerate() {
                    q[r * n + i] = out[r * set.agents.len() + a];
                }
            }
        }
        Ok(q)
    }

    /// Freezes network set `set`: updates leave its actor and critics as they are, so its
    /// agents fly a fixed policy while the others learn against it (`pursuit exploit`).
    pub fn freeze_set(&mut self, set: usize) {
        self.frozen.resize(self.nets.len(), false);
        self.frozen[set] = true;
    }

    /// Whether network set `set` is frozen.
    pub fn is_frozen(&self, set: usize) -> bool {
        self.frozen.get(set).copied().unwrap_or(false)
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
        // The next update builds the updaters for the new device.
        self.updaters = Updaters::default();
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
        let (n, b) = (self.n(), batch.size);
        if self.updaters.0.len() != self.nets.len() {
            let native = self.uses_native_update();
            let device = &self.device;
            self.updaters.0 = (0..self.nets.len())
                .map(|_| -> Box<dyn SetUpdate> {
                    if native {
                        Box::new(NativeSet::default())
                    } else {
                        Box::new(CandleSet::new(device.clone()))
                    }
                })
                .collect();
        }

        // a'_j = mu'_j(o'_j) for every agent, shared by every critic target (eq. 23), plus
        // clipped Gaussian noise when target smoothing is on.
        let mut next_actions = vec![0.0f32; b * n * ACTION_DIM];
        for (set, updater) in self.nets.iter().zip(&mut self.updaters.0) {
            updater.target_actions(set, &batch.next_state, b, n, &mut next_actions)?;
        }
        if self.target_noise_std > 0.0 {
            let (std, clip) = (self.target_noise_std, self.target_noise_clip);
            for a in next_actions.iter_mut() {
                let noise = (std * standard_normal(rng)).clamp(-clip, clip);
                *a = (*a as f64 + noise).clamp(-1.0, 1.0) as f32;
            }
        }

        let update_actor =
            (self.updates + 1) % self.policy_delay == 0 && self.updates >= self.actor_warmup_updates;
        let inputs = UpdateInputs {
            batch,
            next_actions: &next_actions,
            n,
            obs_dim: self.obs_dim,
            critic_input: self.critic_input,
            alpha: &self.alpha,
            order: &self.order,
            max_grad_norm: self.max_grad_norm,
            action_l2: self.action_l2,
            action_smoothness: self.action_smoothness,
            tau: self.tau,
        };
        let frozen = &self.frozen;
        let losses: Vec<(f64, f64, f64)> = self
            .nets
            .par_iter_mut()
            .zip(self.updaters.0.par_iter_mut())
            .enumerate()
            .filter(|(s, _)| !frozen.get(*s).copied().unwrap_or(false))
            .map(|(_, (set, updater))| {
                // y with MAAL on a' (eqs. 22, 27-28), then L_Q for each critic (eq. 22).
                let (critic, q_mean) = updater.critics(set, &inputs)?;
                // L_mu through a_i, the others' actions MAAL-perturbed (eq. 26).
                let actor = if update_actor {
                    updater.actor(set, &inputs)?
                } else {
                    0.0
                };
                // theta' <- tau theta + (1 - tau) theta' (eq. 24).
                updater.targets(set, inputs.tau, update_actor)?;
                Ok((critic, actor, q_mean))
            })
            .collect::<Result<_>>()?;
        self.updates += 1;
        let mean = |f: fn(&(f64, f64, f64)) -> f64| losses.iter().map(f).sum::<f64>() / losses.len() as f64;
        Ok(UpdateStats {
            critic_loss: mean(|l| l.0),
            actor_loss: update_actor.then(|| mean(|l| l.1)),
            q_mean: mean(|l| l.2),
        })
    }
}
