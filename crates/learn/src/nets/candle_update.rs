//! The M3DDPG update on candle's graph: autograd for every gradient, on the CPU or (with
//! `--features cuda`) a CUDA device. One of the two implementations of `backend.rs`'s
//! [`SetUpdate`]; `native_update.rs` is the other, and `tests/native_update.rs` checks that
//! they agree to float rounding.

use crate::error::Result;
use crate::nets::backend::{
    critic_state_rows, gather_own_rows, gather_rotated, maal_perturbation, AgentOrder, NetSet, SetUpdate,
    UpdateInputs, ACTION_DIM,
};
use crate::nets::network::{matrix, Mlp};
use candle_core::{Device, Tensor, Var};
use pursuit_runs::config::CriticInput;

/// One network set's update on candle, on `device`.
pub(crate) struct CandleSet {
    device: Device,
    /// The rows the critics' step built, which the actor's step reuses.
    rows: Option<Rows>,
}

/// A set's minibatch rows, built once per update.
struct Rows {
    /// x: the critic's state rows.
    x: Tensor,
    /// a: the joint actions, rotated, one row per (transition, agent).
    actions: Vec<f32>,
    /// Each row's n MAAL step sizes in the rotated agent order.
    alpha: Vec<f32>,
}

impl CandleSet {
    /// An update of a set whose networks live on `device`.
    pub(crate) fn new(device: Device) -> Self {
        CandleSet { device, rows: None }
    }
}

impl SetUpdate for CandleSet {
    fn target_actions(
        &mut self,
        set: &NetSet,
        next_state: &[f32],
        rows: usize,
        n: usize,
        next_actions: &mut [f32],
    ) -> Result<()> {
        let od = set.target_actor.widths()[0];
        let agents = &set.agents;
        let input = gather_own_rows(next_state, rows, n, od, agents);
        let out = set
            .target_actor
            .forward(&matrix(&input, rows * agents.len(), od, &self.device)?, false)?
            .flatten_all()?
            .to_vec1::<f32>()?;
        scatter_actions(&out, rows, n, agents, next_actions);
        Ok(())
    }

    fn critics(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<(f64, f64)> {
        let dev = &self.device;
        let (n, od, b) = (d.n, d.obs_dim, d.batch.size);
        let agents = set.agents.clone();
        let rows = b * agents.len();
        let (x, sd) = critic_state_rows(d.critic_input, &d.batch.state, b, n, od, &agents, d.order);
        let (x_next, _) = critic_state_rows(d.critic_input, &d.batch.next_state, b, n, od, &agents, d.order);
        let x = matrix(&x, rows, sd, dev)?;
        let x_next = matrix(&x_next, rows, sd, dev)?;
        let actions = gather_rotated(&d.batch.action, b, n, ACTION_DIM, &agents, d.order);
        let next_actions = matrix(
            &gather_rotated(d.next_actions, b, n, ACTION_DIM, &agents, d.order),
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
        // alpha in the critic's order: block k of agent i's row is agent order(i, k).
        let order = d.order;
        let alpha: Vec<f32> = (0..b)
            .flat_map(|_| {
                agents
                    .iter()
                    .flat_map(|&i| (0..n).map(move |k| d.alpha[i][order.agent_at(i, k, n)]))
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
            &alpha,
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
        self.rows = Some(Rows { x, actions, alpha });
        Ok((critic_loss.to_scalar::<f32>()? as f64, q_mean))
    }

    fn actor(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<f64> {
        let dev = &self.device;
        let (n, od, b) = (d.n, d.obs_dim, d.batch.size);
        let agents = &set.agents;
        let rows = b * agents.len();
        let Rows { x, actions, alpha } = self.rows.as_ref().expect("the critics' step comes first");
        let own_obs = gather_own_rows(&d.batch.state, b, n, od, agents);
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
            let perturbed = maal_actions(&set.critic, x, &with_mu, alpha)?;
            let others = perturbed.narrow(1, ACTION_DIM, (n - 1) * ACTION_DIM)?;
            Tensor::cat(&[&mu, &others], 1)?
        } else {
            mu.clone()
        };
        let q_pi = set.critic.forward(&Tensor::cat(&[x, &joint], 1)?, false)?;
        // The penalty acts on the pre-tanh value: it keeps the actor out of tanh's flat tails,
        // where a penalty on mu itself would have no gradient left.
        let mut actor_loss = (q_pi.mean_all()?.neg()? + pre.sqr()?.mean_all()?.affine(d.action_l2, 0.0)?)?;
        if d.action_smoothness > 0.0 {
            // Both ends carry the actor's gradient (CAPS's temporal term).
            let own_next = gather_own_rows(&d.batch.next_state, b, n, od, agents);
            let mu_next = set
                .actor
                .forward_linear(&matrix(&own_next, rows, od, dev)?, true)?
                .tanh()?;
            let smooth = (&mu - &mu_next)?.sqr()?.mean_all()?;
            actor_loss = (actor_loss + smooth.affine(d.action_smoothness, 0.0)?)?;
        }
        let grads = actor_loss.backward()?;
        set.actor_opt.step(&set.actor, &grads, d.max_grad_norm)?;
        Ok(actor_loss.to_scalar::<f32>()? as f64)
    }

    fn targets(&mut self, set: &mut NetSet, tau: f64, actor_moved: bool) -> Result<()> {
        if actor_moved {
            set.target_actor.soft_update_from(&set.actor, tau)?;
        }
        set.target_critic.soft_update_from(&set.critic, tau)?;
        if let (Some(t2), Some(c2)) = (&set.target_critic2, &set.critic2) {
            t2.soft_update_from(c2, tau)?;
        }
        self.rows = None;
        Ok(())
    }
}

/// Writes each of `agents`' action rows (`out`, rows x agents x 2) into its block of the joint
/// actions (rows x n x 2).
fn scatter_actions(out: &[f32], rows: usize, n: usize, agents: &[usize], joint: &mut [f32]) {
    for r in 0..rows {
        for (k, &i) in agents.iter().enumerate() {
            let src = (r * agents.len() + k) * ACTION_DIM;
            let dst = (r * n + i) * ACTION_DIM;
            joint[dst..dst + ACTION_DIM].copy_from_slice(&out[src..src + ACTION_DIM]);
        }
    }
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
        scatter_actions(&out, rows, n, &agents, actions);
    }
    Ok(())
}

/// Q_i(s, a) of a set's first critic for each of its agents and each of `rows` joint
/// observations and actions, built as the update builds the critic's input; one value per
/// (row, agent of the set), row-major.
#[allow(clippy::too_many_arguments)] // the update's own inputs, one by one
pub(crate) fn critic_values(
    set: &NetSet,
    critic_input: CriticInput,
    order: &AgentOrder,
    obs: &[f32],
    actions: &[f32],
    rows: usize,
    n: usize,
    device: &Device,
) -> Result<Vec<f32>> {
    let od = obs.len() / (rows * n);
    let k = rows * set.agents.len();
    let (state, sd) = critic_state_rows(critic_input, obs, rows, n, od, &set.agents, order);
    let joint = gather_rotated(actions, rows, n, ACTION_DIM, &set.agents, order);
    let x = Tensor::cat(
        &[
            &matrix(&state, k, sd, device)?,
            &matrix(&joint, k, n * ACTION_DIM, device)?,
        ],
        1,
    )?;
    Ok(set.critic.forward(&x, false)?.flatten_all()?.to_vec1::<f32>()?)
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
