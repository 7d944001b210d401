//! The M3DDPG update written out on `cpu_mlp`'s hand-written networks, one of the two
//! implementations of `backend.rs`'s [`SetUpdate`] (`train.update_backend = "native"`, the
//! CPU default; `candle_update.rs` is the other). Same equations, same order, same random
//! draws; the numbers agree with the candle path to float rounding (`tests/native_update.rs`
//! checks it):
//!
//! ```text
//! y    = R + d min_k Q'_k(x', a'*),  a'* = a' - alpha g/|g|, g = dQ'_1/da'   (eqs. 22, 27-28)
//! L_Q  = mean (Q(x, a) - y)^2, for Q and its twin                           (eq. 22)
//! L_mu = -mean Q(x, a^*) + l2 mean u^2, a^* = (mu, a_others - alpha g/|g|)  (eq. 26)
//!        + s mean (mu(o) - mu(o'))^2                          (CAPS, when s > 0)
//! theta' <- tau theta + (1 - tau) theta'                                    (eq. 24)
//! ```
//!
//! A minibatch is cut into chunks of `CHUNK_TRANSITIONS` joint transitions. Each chunk's
//! forward and backward passes run on their own, in parallel when rayon has threads, and the
//! chunks' gradients are summed in chunk order, so the result does not depend on the number
//! of threads. The candle networks stay the record of the parameters: they are read at the
//! start of an update and written back at its end, so checkpoints, PSO and acting see no
//! difference.

use crate::error::Result;
use crate::nets::backend::{
    gather_own_rows_into, gather_rotated_into, maal_perturbation_into, NetSet, SetUpdate, UpdateInputs,
    ACTION_DIM,
};
use crate::nets::cpu_mlp::{MlpShape, Tape};
use crate::nets::network::Mlp;
use pursuit_runs::config::CriticInput;
use rayon::prelude::*;

/// Joint transitions per chunk (4 pursuers: 256 network rows).
const CHUNK_TRANSITIONS: usize = 64;

/// One network set's native update: its buffers, kept between updates.
#[derive(Debug, Clone, Default)]
pub(crate) struct NativeSet {
    chunks: Vec<Chunk>,
    params: Params,
    grads: Vec<f32>,
}

#[derive(Debug, Clone, Default)]
struct Params {
    actor: Vec<f32>,
    critic: Vec<f32>,
    critic2: Vec<f32>,
    target_actor: Vec<f32>,
    target_critic: Vec<f32>,
    target_critic2: Vec<f32>,
}

/// One chunk's inputs, tapes and partial gradients.
#[derive(Debug, Clone, Default)]
struct Chunk {
    x: Vec<f32>,
    x_next: Vec<f32>,
    actions: Vec<f32>,
    next_actions: Vec<f32>,
    reward: Vec<f32>,
    discount: Vec<f32>,
    alpha: Vec<f32>,
    y: Vec<f32>,
    own: Vec<f32>,
    own_next: Vec<f32>,
    mu: Vec<f32>,
    d_out: Vec<f32>,
    d_input: Vec<f32>,
    eps: Vec<f32>,
    critic_tape: Tape,
    critic2_tape: Tape,
    actor_tape: Tape,
    grad_critic: Vec<f32>,
    grad_critic2: Vec<f32>,
    grad_actor: Vec<f32>,
    loss_sum: f64,
    q_sum: f64,
    q_pi_sum: f64,
    pre_sq_sum: f64,
    smooth_sum: f64,
}

impl SetUpdate for NativeSet {
    fn target_actions(
        &mut self,
        set: &NetSet,
        next_state: &[f32],
        rows: usize,
        n: usize,
        next_actions: &mut [f32],
    ) -> Result<()> {
        // The first step of an update: read the parameters out of the candle networks.
        load_params(set, self)?;
        target_actions(set, self, next_state, rows, n, next_actions);
        Ok(())
    }

    fn critics(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<(f64, f64)> {
        Ok(critics(set, self, d))
    }

    fn actor(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<f64> {
        Ok(actor(set, self, d))
    }

    fn targets(&mut self, set: &mut NetSet, tau: f64, actor_moved: bool) -> Result<()> {
        let p = &mut self.params;
        if actor_moved {
            soft_update(&mut p.target_actor, &p.actor, tau);
            set.actor.unflatten(&p.actor)?;
            set.target_actor.unflatten(&p.target_actor)?;
        }
        soft_update(&mut p.target_critic, &p.critic, tau);
        set.critic.unflatten(&p.critic)?;
        set.target_critic.unflatten(&p.target_critic)?;
        if let (Some(c2), Some(t2)) = (&set.critic2, &set.target_critic2) {
            soft_update(&mut p.target_critic2, &p.critic2, tau);
            c2.unflatten(&p.critic2)?;
            t2.unflatten(&p.target_critic2)?;
        }
        Ok(())
    }
}

/// Reads a set's networks out of candle, at the start of an update.
fn load_params(set: &NetSet, work: &mut NativeSet) -> Result<()> {
    let p = &mut work.params;
    p.actor = set.actor.flatten()?;
    p.critic = set.critic.flatten()?;
    p.target_actor = set.target_actor.flatten()?;
    p.target_critic = set.target_critic.flatten()?;
    if let (Some(c2), Some(t2)) = (&set.critic2, &set.target_critic2) {
        p.critic2 = c2.flatten()?;
        p.target_critic2 = t2.flatten()?;
    }
    Ok(())
}

/// a'_j = mu'(o'_j) for this set's agents (eq. 23), written into `next_actions`
/// (rows x n x 2), chunk by chunk in parallel; `load_params` first.
fn target_actions(
    set: &NetSet,
    work: &mut NativeSet,
    next_state: &[f32],
    rows: usize,
    n: usize,
    next_actions: &mut [f32],
) {
    let shape = shape_of(&set.target_actor);
    let od = shape.input();
    let agents = &set.agents;
    let chunk_count = rows.div_ceil(CHUNK_TRANSITIONS).max(1);
    work.chunks.resize_with(chunk_count, Chunk::default);
    let params = &work.params.target_actor;
    next_actions[..rows * n * ACTION_DIM]
        .par_chunks_mut(CHUNK_TRANSITIONS * n * ACTION_DIM)
        .zip(work.chunks.par_iter_mut())
        .enumerate()
        .for_each(|(c, (out, ch))| {
            let t0 = c * CHUNK_TRANSITIONS;
            let cb = CHUNK_TRANSITIONS.min(rows - t0);
            gather_own_rows_into(&next_state[t0 * n * od..], cb, n, od, agents, &mut ch.own);
            ch.actor_tape
                .input_mut(cb * agents.len(), od)
                .copy_from_slice(&ch.own);
            shape.forward(params, &mut ch.actor_tape);
            let actions = ch.actor_tape.output();
            for r in 0..cb {
                for (k, &i) in agents.iter().enumerate() {
                    let src = (r * agents.len() + k) * ACTION_DIM;
                    let dst = (r * n + i) * ACTION_DIM;
                    for a in 0..ACTION_DIM {
                        out[dst + a] = actions[src + a].tanh();
                    }
                }
            }
        });
}

/// The shapes of a set's networks.
fn shape_of(net: &Mlp) -> MlpShape {
    MlpShape::new(&net.widths())
}

/// The critics' step of one network set (eqs. 22, 27-28) on the parameters `load_params`
/// read; returns the first critic's mean loss and mean Q.
fn critics(set: &mut NetSet, work: &mut NativeSet, d: &UpdateInputs<'_>) -> (f64, f64) {
    let (n, od, b) = (d.n, d.obs_dim, d.batch.size);
    let agents = set.agents.clone();
    let na = agents.len();
    let total_rows = (b * na) as f64;
    let critic_shape = shape_of(&set.critic);
    let twin = set.critic2.is_some();
    let state_width = match d.critic_input {
        CriticInput::Global => n * od,
        CriticInput::Own => od,
    };
    let joint_width = n * ACTION_DIM;
    let maal = d.alpha.iter().flatten().any(|&a| a != 0.0);

    let chunk_count = b.div_ceil(CHUNK_TRANSITIONS).max(1);
    work.chunks.resize_with(chunk_count, Chunk::default);
    let params = &work.params;

    // Critics: targets, losses and gradients per chunk (eqs. 22, 27-28).
    work.chunks.par_iter_mut().enumerate().for_each(|(c, ch)| {
        let t0 = c * CHUNK_TRANSITIONS;
        let cb = CHUNK_TRANSITIONS.min(b - t0);
        let rows = cb * na;
        let state = |joint: &[f32], out: &mut Vec<f32>| match d.critic_input {
            CriticInput::Global => {
                gather_rotated_into(&joint[t0 * n * od..], cb, n, od, &agents, d.order, out)
            }
            CriticInput::Own => gather_own_rows_into(&joint[t0 * n * od..], cb, n, od, &agents, out),
        };
        state(&d.batch.state, &mut ch.x);
        state(&d.batch.next_state, &mut ch.x_next);
        let ja = t0 * joint_width;
        gather_rotated_into(
            &d.batch.action[ja..],
            cb,
            n,
            ACTION_DIM,
            &agents,
            d.order,
            &mut ch.actions,
        );
        gather_rotated_into(
            &d.next_actions[ja..],
            cb,
            n,
            ACTION_DIM,
            &agents,
            d.order,
            &mut ch.next_actions,
        );
        ch.reward.clear();
        ch.discount.clear();
        ch.alpha.clear();
        for r in t0..t0 + cb {
            for &i in &agents {
                ch.reward.push(d.batch.reward[r * n + i]);
                ch.discount.push(d.batch.discount[r]);
                ch.alpha
                    .extend((0..n).map(|k| d.alpha[i][d.order.agent_at(i, k, n)]));
            }
        }

        // a'* = a' + eps' along the first target critic's gradient (eq. 27).
        if maal {
            let dims = (rows, state_width, joint_width, n);
            maal_step(ch, &critic_shape, &params.target_critic, Moment::Next, dims);
        }
        // y = R + d min_k Q'_k(x', a'*) (eqs. 22, 28).
        fill_input(
            &mut ch.critic_tape,
            rows,
            &ch.x_next,
            &ch.next_actions,
            state_width,
            joint_width,
        );
        critic_shape.forward(&params.target_critic, &mut ch.critic_tape);
        ch.y.clear();
        ch.y.extend_from_slice(ch.critic_tape.output());
        if twin {
            fill_input(
                &mut ch.critic2_tape,
                rows,
                &ch.x_next,
                &ch.next_actions,
                state_width,
                joint_width,
            );
            critic_shape.forward(&params.target_critic2, &mut ch.critic2_tape);
            for (y, &q2) in ch.y.iter_mut().zip(ch.critic2_tape.output()) {
                *y = y.min(q2);
            }
        }
        for ((y, &r), &disc) in ch.y.iter_mut().zip(&ch.reward).zip(&ch.discount) {
            *y = r + *y * disc;
        }

        // L_Q for the critic and its twin on the same input (eq. 22).
        let dims = (rows, state_width, joint_width);
        let (loss_sum, q_sum) = critic_step(ch, &critic_shape, &params.critic, Twin::First, dims, total_rows);
        ch.loss_sum = loss_sum;
        ch.q_sum = q_sum;
        if twin {
            critic_step(ch, &critic_shape, &params.critic2, Twin::Second, dims, total_rows);
        }
    });
    let critic_loss = work.chunks.iter().map(|c| c.loss_sum).sum::<f64>() / total_rows;
    let q_mean = work.chunks.iter().map(|c| c.q_sum).sum::<f64>() / total_rows;
    sum_chunks(&work.chunks, |c| &c.grad_critic, &mut work.grads);
    set.critic_opt
        .step_flat(&mut work.params.critic, &work.grads, d.max_grad_norm);
    if let Some(opt) = &mut set.critic2_opt {
        sum_chunks(&work.chunks, |c| &c.grad_critic2, &mut work.grads);
        opt.step_flat(&mut work.params.critic2, &work.grads, d.max_grad_norm);
    }
    (critic_loss, q_mean)
}

/// The actor's step of one network set (eq. 26), after `critics` on the same minibatch (it
/// reuses the chunks' state rows and joint actions); returns L_mu.
fn actor(set: &mut NetSet, work: &mut NativeSet, d: &UpdateInputs<'_>) -> f64 {
    let (n, od, b) = (d.n, d.obs_dim, d.batch.size);
    let agents = set.agents.clone();
    let na = agents.len();
    let total_rows = (b * na) as f64;
    let actor_shape = shape_of(&set.actor);
    let critic_shape = shape_of(&set.critic);
    let state_width = match d.critic_input {
        CriticInput::Global => n * od,
        CriticInput::Own => od,
    };
    let joint_width = n * ACTION_DIM;
    let maal = d.alpha.iter().flatten().any(|&a| a != 0.0);
    {
        let params = &work.params;
        let l2_scale = (d.action_l2 * 2.0 / (total_rows * ACTION_DIM as f64)) as f32;
        let smooth = d.action_smoothness > 0.0;
        let smooth_scale = (d.action_smoothness * 2.0 / (total_rows * ACTION_DIM as f64)) as f32;
        // Actor: ascend Q through a_i, the others' actions perturbed by MAAL along the just
        // updated critic (eq. 26).
        work.chunks.par_iter_mut().enumerate().for_each(|(c, ch)| {
            let t0 = c * CHUNK_TRANSITIONS;
            let cb = CHUNK_TRANSITIONS.min(b - t0);
            let rows = cb * na;
            gather_own_rows_into(&d.batch.state[t0 * n * od..], cb, n, od, &agents, &mut ch.own);
            if smooth {
                // mu(o') rides in the same pass, as rows after mu(o)'s.
                gather_own_rows_into(
                    &d.batch.next_state[t0 * n * od..],
                    cb,
                    n,
                    od,
                    &agents,
                    &mut ch.own_next,
                );
                let input = ch.actor_tape.input_mut(2 * rows, od);
                input[..rows * od].copy_from_slice(&ch.own);
                input[rows * od..].copy_from_slice(&ch.own_next);
            } else {
                ch.actor_tape.input_mut(rows, od).copy_from_slice(&ch.own);
            }
            actor_shape.forward(&params.actor, &mut ch.actor_tape);
            ch.mu.clear();
            ch.mu.extend(
                ch.actor_tape.output()[..rows * ACTION_DIM]
                    .iter()
                    .map(|u| u.tanh()),
            );
            for r in 0..rows {
                let at = r * joint_width;
                ch.actions[at..at + ACTION_DIM].copy_from_slice(&ch.mu[r * ACTION_DIM..(r + 1) * ACTION_DIM]);
            }
            if maal && n > 1 {
                let dims = (rows, state_width, joint_width, n);
                maal_step(ch, &critic_shape, &params.critic, Moment::Now, dims);
                // eps_i = 0 for the agent itself; keep its block exactly mu.
                for r in 0..rows {
                    let at = r * joint_width;
                    ch.actions[at..at + ACTION_DIM]
                        .copy_from_slice(&ch.mu[r * ACTION_DIM..(r + 1) * ACTION_DIM]);
                }
            }
            fill_input(
                &mut ch.critic_tape,
                rows,
                &ch.x,
                &ch.actions,
                state_width,
                joint_width,
            );
            critic_shape.forward(&params.critic, &mut ch.critic_tape);
            ch.q_pi_sum = ch.critic_tape.output().iter().map(|&q| q as f64).sum();
            ch.d_out.clear();
            ch.d_out.resize(rows, (-1.0 / total_rows) as f32);
            // Only the own action's columns: dL/dmu.
            let own_action = state_width..state_width + ACTION_DIM;
            critic_shape.backward(
                &params.critic,
                &mut ch.critic_tape,
                &ch.d_out,
                None,
                Some((&mut ch.d_input, own_action)),
            );
            // dL/du = dL/dmu (1 - mu^2) + l2 2 u / (rows 2).
            ch.d_out.clear();
            ch.pre_sq_sum = 0.0;
            for r in 0..rows {
                for k in 0..ACTION_DIM {
                    let u = ch.actor_tape.output()[r * ACTION_DIM + k];
                    let mu = ch.mu[r * ACTION_DIM + k];
                    let d_mu = ch.d_input[r * ACTION_DIM + k];
                    ch.pre_sq_sum += (u as f64).powi(2);
                    ch.d_out.push(d_mu * (1.0 - mu * mu) + l2_scale * u);
                }
            }
            // + s 2 (mu - mu') / (rows 2), through tanh at both ends.
            ch.smooth_sum = 0.0;
            if smooth {
                let at = rows * ACTION_DIM;
                for j in 0..at {
                    let mu = ch.mu[j];
                    let mu_next = ch.actor_tape.output()[at + j].tanh();
                    let diff = mu - mu_next;
                    ch.smooth_sum += (diff as f64).powi(2);
                    ch.d_out[j] += smooth_scale * diff * (1.0 - mu * mu);
                    ch.d_out.push(-smooth_scale * diff * (1.0 - mu_next * mu_next));
                }
            }
            ch.grad_actor.resize(actor_shape.parameter_count(), 0.0);
            actor_shape.backward(
                &params.actor,
                &mut ch.actor_tape,
                &ch.d_out,
                Some(&mut ch.grad_actor),
                None,
            );
        });
        let q_pi = work.chunks.iter().map(|c| c.q_pi_sum).sum::<f64>() / total_rows;
        let pre_sq = work.chunks.iter().map(|c| c.pre_sq_sum).sum::<f64>() / (total_rows * ACTION_DIM as f64);
        let smooth_mean =
            work.chunks.iter().map(|c| c.smooth_sum).sum::<f64>() / (total_rows * ACTION_DIM as f64);
        let actor_loss = -q_pi + d.action_l2 * pre_sq + d.action_smoothness * smooth_mean;
        sum_chunks(&work.chunks, |c| &c.grad_actor, &mut work.grads);
        set.actor_opt
            .step_flat(&mut work.params.actor, &work.grads, d.max_grad_norm);
        actor_loss
    }
}

/// Which of the two critics a step trains.
#[derive(Clone, Copy)]
enum Twin {
    First,
    Second,
}

/// The gradient of L_Q = mean (Q(x, a) - y)^2 over all `total_rows` rows of the minibatch,
/// this chunk's part, into the chunk's gradient of that critic. `dims` is (rows, state width,
/// joint width). Returns this chunk's sums of (Q - y)^2 and of Q.
fn critic_step(
    ch: &mut Chunk,
    critic: &MlpShape,
    params: &[f32],
    which: Twin,
    (rows, sw, jw): (usize, usize, usize),
    total_rows: f64,
) -> (f64, f64) {
    let (tape, grad) = match which {
        Twin::First => (&mut ch.critic_tape, &mut ch.grad_critic),
        Twin::Second => (&mut ch.critic2_tape, &mut ch.grad_critic2),
    };
    fill_input(tape, rows, &ch.x, &ch.actions, sw, jw);
    critic.forward(params, tape);
    // dL_Q/dQ = 2 (Q - y) / rows.
    let scale = (2.0 / total_rows) as f32;
    let (mut loss_sum, mut q_sum) = (0.0, 0.0);
    ch.d_out.clear();
    for (&q, &y) in tape.output().iter().zip(&ch.y) {
        let diff = q - y;
        q_sum += q as f64;
        loss_sum += (diff as f64).powi(2);
        ch.d_out.push(diff * scale);
    }
    grad.resize(critic.parameter_count(), 0.0);
    critic.backward(params, tape, &ch.d_out, Some(grad), None);
    (loss_sum, q_sum)
}

/// Which state and joint action of a chunk a MAAL step perturbs.
#[derive(Clone, Copy)]
enum Moment {
    /// (x, a): the actor's objective (eq. 26).
    Now,
    /// (x', a'): the critic target (eq. 27).
    Next,
}

/// One MAAL step on a chunk's joint actions (eqs. 25-27): a_j <- a_j - alpha_j g_j / |g_j|
/// with g = dQ/da at (state, a) for the critic `params`, summed over rows. `dims` is
/// (rows, state width, joint width, n).
fn maal_step(
    ch: &mut Chunk,
    critic: &MlpShape,
    params: &[f32],
    moment: Moment,
    (rows, sw, jw, n): (usize, usize, usize, usize),
) {
    let (state, joint) = match moment {
        Moment::Now => (&ch.x, &mut ch.actions),
        Moment::Next => (&ch.x_next, &mut ch.next_actions),
    };
    fill_input(&mut ch.critic_tape, rows, state, joint, sw, jw);
    critic.forward(params, &mut ch.critic_tape);
    ch.d_out.clear();
    ch.d_out.resize(rows, 1.0);
    let actions = sw..sw + jw;
    critic.backward(
        params,
        &mut ch.critic_tape,
        &ch.d_out,
        None,
        Some((&mut ch.d_input, actions)),
    );
    perturb(joint, &ch.d_input, &ch.alpha, rows, jw, n, &mut ch.eps);
}

/// Writes rows of [state | joint action] into a tape's input.
fn fill_input(tape: &mut Tape, rows: usize, state: &[f32], joint: &[f32], sw: usize, jw: usize) {
    let input = tape.input_mut(rows, sw + jw);
    for r in 0..rows {
        let row = &mut input[r * (sw + jw)..(r + 1) * (sw + jw)];
        row[..sw].copy_from_slice(&state[r * sw..(r + 1) * sw]);
        row[sw..].copy_from_slice(&joint[r * jw..(r + 1) * jw]);
    }
}

/// a_j += -alpha_j g_j / |g_j| per row (eq. 27), `d_action` the gradient with respect to the
/// joint action (rows x jw).
fn perturb(
    joint: &mut [f32],
    d_action: &[f32],
    alpha: &[f32],
    rows: usize,
    jw: usize,
    n: usize,
    eps: &mut Vec<f32>,
) {
    for r in 0..rows {
        let g = &d_action[r * jw..(r + 1) * jw];
        maal_perturbation_into(g, &alpha[r * n..(r + 1) * n], eps);
        for (a, e) in joint[r * jw..(r + 1) * jw].iter_mut().zip(eps.iter()) {
            *a += e;
        }
    }
}

/// out = the sum of every chunk's gradient, in chunk order.
fn sum_chunks(chunks: &[Chunk], grad: impl Fn(&Chunk) -> &Vec<f32>, out: &mut Vec<f32>) {
    out.clear();
    out.extend_from_slice(grad(&chunks[0]));
    for c in &chunks[1..] {
        for (o, g) in out.iter_mut().zip(grad(c)) {
            *o += g;
        }
    }
}

/// theta' <- tau theta + (1 - tau) theta' (eq. 24), rounded as candle rounds it.
fn soft_update(target: &mut [f32], online: &[f32], tau: f64) {
    let (tau, keep) = (tau as f32, (1.0 - tau) as f32);
    for (t, &s) in target.iter_mut().zip(online) {
        *t = s * tau + *t * keep;
    }
}
