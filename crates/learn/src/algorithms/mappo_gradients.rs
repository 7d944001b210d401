//! MAPPO's gradient steps (docs/model.md §7b, eqs. M5-M8), apart from the rollout and the
//! update loop of `mappo.rs`: the actor's Adam step on PPO's clipped surrogate with the
//! entropy bonus and the annealed anchor to the clone, and the value function's step on the
//! squared error to the GAE returns, each with its gradient written out by hand.

use super::*;

impl Mappo {
    /// One Adam step of the actor on the clipped surrogate (and the anchor) over the rows
    /// `chunk`; returns the surrogate, the anchor term, approximate KL, clipped fraction and
    /// entropy.
    pub(super) fn actor_step(
        &mut self,
        rollout: &Rollout,
        advantages: &[f32],
        chunk: &[usize],
    ) -> (f64, f64, f64, f64, f64) {
        let (loss, anchor, kl, clipped) = self.actor_gradient(rollout, advantages, chunk);
        let p = self.actor_shape.parameter_count();
        self.actor_opt
            .step_flat(&mut self.actor, &self.grads, self.max_grad_norm);
        for s in &mut self.actor[p..] {
            *s = s.clamp(LOG_STD_RANGE.0, LOG_STD_RANGE.1);
        }
        (loss, anchor, kl, clipped, self.entropy())
    }

    /// The anchor term over the rows whose input and forward pass are on the actor's tape
    /// (weight included; 0 when it is off), with its gradient with respect to the actor's
    /// pre-tanh outputs added to `d_out`.
    pub(super) fn add_anchor(&mut self, rows: usize, d_out: &mut [f32]) -> f64 {
        let weight = self.anchor_weight();
        let Some(anchor) = self.anchor.as_ref().filter(|_| weight > 0.0) else {
            return 0.0;
        };
        let obs_dim = self.obs_dim;
        self.anchor_tape
            .input_mut(rows, obs_dim)
            .copy_from_slice(self.actor_tape.input(rows, obs_dim));
        self.actor_shape.forward(anchor, &mut self.anchor_tape);
        let inv = weight / rows as f64;
        let mut loss = 0.0;
        let pairs = self.actor_tape.output().iter().zip(self.anchor_tape.output());
        for (d, (&z, &t)) in d_out.iter_mut().zip(pairs) {
            let (mean, target) = ((z as f64).tanh(), (t as f64).tanh());
            let diff = mean - target;
            loss += 0.5 * diff * diff * inv;
            *d += (inv * diff * (1.0 - mean * mean)) as f32;
        }
        loss
    }

    /// The clipped surrogate and the anchor term over the rows `chunk` (returned with the
    /// approximate KL and the clipped fraction) and, in `self.grads`, the gradient of the
    /// actor's objective: the surrogate plus the anchor minus `entropy` times the policy's
    /// entropy.
    pub(super) fn actor_gradient(
        &mut self,
        rollout: &Rollout,
        advantages: &[f32],
        chunk: &[usize],
    ) -> (f64, f64, f64, f64) {
        let (obs_dim, rows) = (self.obs_dim, chunk.len());
        let input = self.actor_tape.input_mut(rows, obs_dim);
        for (dst, &r) in input.chunks_exact_mut(obs_dim).zip(chunk) {
            dst.copy_from_slice(&rollout.obs[r * obs_dim..(r + 1) * obs_dim]);
        }
        let p = self.actor_shape.parameter_count();
        self.actor_shape.forward(&self.actor[..p], &mut self.actor_tape);
        let log_std: Vec<f64> = self.actor[p..].iter().map(|&s| s as f64).collect();
        let clip = self.cfg.clip;
        let inv = 1.0 / rows as f64;
        let mut d_out = std::mem::take(&mut self.scratch);
        d_out.clear();
        d_out.resize(rows * ACTION_DIM, 0.0);
        let mut d_log_std = [0.0f64; ACTION_DIM];
        let (mut loss, mut kl, mut clipped) = (0.0, 0.0, 0.0);
        for (j, &r) in chunk.iter().enumerate() {
            let z = &self.actor_tape.output()[j * ACTION_DIM..(j + 1) * ACTION_DIM];
            let a = &rollout.actions[r * ACTION_DIM..(r + 1) * ACTION_DIM];
            let mut log_prob = 0.0;
            let mut means = [0.0f64; ACTION_DIM];
            for d in 0..ACTION_DIM {
                means[d] = (z[d] as f64).tanh();
                let u = (a[d] as f64 - means[d]) / log_std[d].exp();
                log_prob += -0.5 * u * u - log_std[d] - HALF_LN_TAU;
            }
            let log_ratio = log_prob - rollout.log_probs[r] as f64;
            let ratio = log_ratio.exp();
            let adv = advantages[r] as f64;
            let unclipped = ratio * adv;
            let bounded = ratio.clamp(1.0 - clip, 1.0 + clip) * adv;
            loss -= unclipped.min(bounded) * inv;
            kl += ((ratio - 1.0) - log_ratio) * inv;
            if (ratio - 1.0).abs() > clip {
                clipped += inv;
            }
            // d loss / d log_prob: -A ratio where the unclipped term is the smaller, else 0.
            if unclipped <= bounded {
                let g = -adv * ratio * inv;
                for d in 0..ACTION_DIM {
                    let var = (2.0 * log_std[d]).exp();
                    let diff = a[d] as f64 - means[d];
                    let d_mean = g * diff / var;
                    d_out[j * ACTION_DIM + d] = (d_mean * (1.0 - means[d] * means[d])) as f32;
                    d_log_std[d] += g * (diff * diff / var - 1.0);
                }
            }
        }
        let anchor = self.add_anchor(rows, &mut d_out);
        let mut grads = std::mem::take(&mut self.grads);
        grads.resize(self.actor.len(), 0.0);
        self.actor_shape.backward(
            &self.actor[..p],
            &mut self.actor_tape,
            &d_out,
            Some(&mut grads[..p]),
            None,
        );
        // The entropy bonus: the Gaussian's entropy grows by one nat per unit of log std.
        for d in 0..ACTION_DIM {
            grads[p + d] = (d_log_std[d] - self.cfg.entropy) as f32;
        }
        self.grads = grads;
        self.scratch = d_out;
        (loss, anchor, kl, clipped)
    }

    /// One Adam step of the value function on half the squared error to the returns over the
    /// rows `chunk`; returns the loss.
    pub(super) fn value_step(&mut self, rollout: &Rollout, chunk: &[usize]) -> f64 {
        let loss = self.value_gradient(rollout, chunk);
        self.value_opt
            .step_flat(&mut self.value, &self.value_grads, self.max_grad_norm);
        loss
    }

    /// Half the squared error to the returns over the rows `chunk`, and its gradient in
    /// `self.value_grads`.
    pub(super) fn value_gradient(&mut self, rollout: &Rollout, chunk: &[usize]) -> f64 {
        let (n, obs_dim, rows) = (self.n, self.obs_dim, chunk.len());
        let width = self.value_shape.input();
        let input = self.value_tape.input_mut(rows, width);
        for (dst, &r) in input.chunks_exact_mut(width).zip(chunk) {
            let (env_row, i) = (r / n, r % n);
            let env_obs = &rollout.obs[env_row * n * obs_dim..(env_row + 1) * n * obs_dim];
            value_input_of(env_obs, i, n, obs_dim, self.cfg.value_input, dst);
        }
        self.value_shape.forward(&self.value, &mut self.value_tape);
        let inv = 1.0 / rows as f64;
        let mut loss = 0.0;
        let mut d_out = std::mem::take(&mut self.scratch);
        d_out.clear();
        for (&v, &r) in self.value_tape.output().iter().zip(chunk) {
            let err = v as f64 - rollout.returns[r] as f64;
            loss += 0.5 * err * err * inv;
            d_out.push((err * inv) as f32);
        }
        let mut grads = std::mem::take(&mut self.value_grads);
        grads.resize(self.value.len(), 0.0);
        self.value_shape
            .backward(&self.value, &mut self.value_tape, &d_out, Some(&mut grads), None);
        self.value_grads = grads;
        self.scratch = d_out;
        loss
    }
}
