//! Adam (Kingma and Ba, 2015) over one network's parameters, with global gradient-norm
//! clipping. Written out (rather than candle-nn's AdamW with weight decay 0, the same
//! update) so that its moments can be saved in a checkpoint and resumed exactly.

use crate::nets::network::Mlp;
use candle_core::backprop::GradStore;

/// Adam's moments and step count for one network.
#[derive(Debug, Clone)]
pub struct Adam {
    /// Learning rate.
    pub lr: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    /// Steps taken (for bias correction).
    pub t: u64,
    /// First moments, one vector per parameter tensor.
    pub m: Vec<Vec<f32>>,
    /// Second moments, one vector per parameter tensor.
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    /// Fresh moments for `net` with the usual betas (0.9, 0.999) and eps 1e-8.
    pub fn new(net: &Mlp, lr: f64) -> Self {
        let sizes: Vec<usize> = net.vars().iter().map(|v| v.elem_count()).collect();
        Self::with_sizes(&sizes, lr)
    }

    /// Fresh moments for parameter tensors of these sizes (a flat vector that is not one
    /// candle network, such as MAPPO's actor with its log standard deviations).
    pub fn with_sizes(sizes: &[usize], lr: f64) -> Self {
        let zeros: Vec<Vec<f32>> = sizes.iter().map(|&k| vec![0.0; k]).collect();
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            t: 0,
            m: zeros.clone(),
            v: zeros,
        }
    }

    /// One update of `net` from `grads`; the gradient is first scaled down to a global norm
    /// of at most `max_grad_norm` (when given). Returns the norm before clipping.
    pub fn step(
        &mut self,
        net: &Mlp,
        grads: &GradStore,
        max_grad_norm: Option<f64>,
    ) -> candle_core::Result<f64> {
        let vars = net.vars();
        let mut gs: Vec<Vec<f32>> = Vec::with_capacity(vars.len());
        for v in &vars {
            gs.push(match grads.get(v.as_tensor()) {
                Some(g) => g.flatten_all()?.to_vec1::<f32>()?,
                None => vec![0.0; v.elem_count()],
            });
        }
        let grads: Vec<f32> = gs.into_iter().flatten().collect();
        let mut params = net.flatten()?;
        let norm = self.step_flat(&mut params, &grads, max_grad_norm);
        net.unflatten(&params)?;
        Ok(norm)
    }

    /// The same update on flat vectors in `Mlp::flatten` order: `params` moves along
    /// `grads`, clipped to a global norm of at most `max_grad_norm`. Returns the norm before
    /// clipping.
    pub fn step_flat(&mut self, params: &mut [f32], grads: &[f32], max_grad_norm: Option<f64>) -> f64 {
        let total: usize = self.m.iter().map(Vec::len).sum();
        assert!(
            params.len() == total && grads.len() == total,
            "Adam over {total} parameters was given {} parameters and {} gradients",
            params.len(),
            grads.len()
        );
        let norm = grads.iter().map(|&g| (g as f64).powi(2)).sum::<f64>().sqrt();
        let scale = match max_grad_norm {
            Some(max) if norm > max && norm > 0.0 => max / norm,
            _ => 1.0,
        };
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let correction1 = 1.0 - b1.powi(self.t as i32);
        let correction2 = 1.0 - b2.powi(self.t as i32);
        let step_size = (self.lr / correction1) as f32;
        let inv_sqrt_c2 = (1.0 / correction2.sqrt()) as f32;
        let (b1, b2, eps, scale) = (b1 as f32, b2 as f32, self.eps as f32, scale as f32);
        // Tensor by tensor, over plain slices, so that the loop vectorises.
        let mut at = 0;
        for (m, v) in self.m.iter_mut().zip(self.v.iter_mut()) {
            let len = m.len();
            let (p, g) = (&mut params[at..at + len], &grads[at..at + len]);
            for i in 0..len {
                let g = g[i] * scale;
                m[i] = b1 * m[i] + (1.0 - b1) * g;
                v[i] = b2 * v[i] + (1.0 - b2) * g * g;
                p[i] -= step_size * m[i] / (v[i].sqrt() * inv_sqrt_c2 + eps);
            }
            at += len;
        }
        norm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nets::network::{matrix, OutputActivation};
    use candle_core::Device;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn adam_reduces_a_regression_loss_and_clips() {
        let dev = Device::Cpu;
        let net = Mlp::new(
            &[2, 16, 1],
            OutputActivation::Linear,
            &mut ChaCha8Rng::seed_from_u64(0),
            &dev,
        )
        .unwrap();
        let x = matrix(&[0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0], 4, 2, &dev).unwrap();
        let y = matrix(&[1.0, 1.0, 2.0, 0.0], 4, 1, &dev).unwrap();
        let loss = |net: &Mlp| {
            (net.forward(&x, true).unwrap() - &y)
                .unwrap()
                .sqr()
                .unwrap()
                .mean_all()
                .unwrap()
        };
        let mut adam = Adam::new(&net, 0.01);
        let first = loss(&net).to_scalar::<f32>().unwrap();
        for _ in 0..300 {
            let grads = loss(&net).backward().unwrap();
            adam.step(&net, &grads, Some(1.0)).unwrap();
        }
        let last = loss(&net).to_scalar::<f32>().unwrap();
        assert!(last < 0.05 * first, "loss {first} -> {last}");
        assert_eq!(adam.t, 300);
    }

    #[test]
    fn first_step_moves_each_parameter_by_about_lr() {
        // Bias-corrected Adam's first step is lr * sign(g) (for |g| >> eps), whatever the clip.
        let dev = Device::Cpu;
        let net = Mlp::new(
            &[3, 1],
            OutputActivation::Linear,
            &mut ChaCha8Rng::seed_from_u64(1),
            &dev,
        )
        .unwrap();
        let before = net.flatten().unwrap();
        let x = matrix(&[1.0, -2.0, 3.0], 1, 3, &dev).unwrap();
        let grads = net
            .forward(&x, true)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        let mut adam = Adam::new(&net, 0.1);
        let norm = adam.step(&net, &grads, Some(1e-3)).unwrap();
        assert!((norm - (1.0f64 + 4.0 + 9.0 + 1.0).sqrt()).abs() < 1e-5);
        let after = net.flatten().unwrap();
        // weight gradient = x, bias gradient = 1: every step is -0.1 * sign.
        let signs = [1.0f32, -1.0, 1.0, 1.0];
        for k in 0..4 {
            assert!((after[k] - before[k] + 0.1 * signs[k]).abs() < 1e-4, "param {k}");
        }
    }
}
