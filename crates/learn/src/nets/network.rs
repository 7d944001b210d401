//! Fully connected networks on candle: the actor o_i -> tanh-bounded (a_v, a_alpha) and the
//! centralised critic (global state, all actions) -> Q_i (docs/model.md §7). Four layers by default
//! (input, two hidden of 64, output). Parameters are candle `Var`s, initialised from a
//! seeded ChaCha8 stream so that a run is reproducible from its seed.

use candle_core::{DType, Device, Tensor, Var};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// What the output layer applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputActivation {
    /// tanh: actions in [-1, 1].
    Tanh,
    /// none: a Q-value.
    Linear,
}

/// One dense layer y = x W + b, W stored (in, out) so that no transpose is needed.
#[derive(Debug, Clone)]
pub struct Dense {
    /// Weights, (in, out).
    pub weight: Var,
    /// Bias, (1, out).
    pub bias: Var,
}

/// A multilayer perceptron with ReLU hidden layers.
#[derive(Debug, Clone)]
pub struct Mlp {
    layers: Vec<Dense>,
    output: OutputActivation,
}

/// Scale of the output layer's initial weights: small, so that initial actions sit near 0
/// and initial Q-values near 0 (the DDPG convention of Lillicrap et al., 2016).
const OUTPUT_INIT_SCALE: f64 = 3e-3;

impl Mlp {
    /// A network with the given layer widths (`[input, hidden.., output]`), hidden layers
    /// initialised uniform in +-1/sqrt(fan_in).
    pub fn new(
        widths: &[usize],
        output: OutputActivation,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> candle_core::Result<Self> {
        assert!(widths.len() >= 2, "a network needs an input and an output width");
        let mut layers = Vec::with_capacity(widths.len() - 1);
        for (k, pair) in widths.windows(2).enumerate() {
            let (fan_in, fan_out) = (pair[0], pair[1]);
            let last = k + 2 == widths.len();
            let bound = if last {
                OUTPUT_INIT_SCALE
            } else {
                1.0 / (fan_in as f64).sqrt()
            };
            let mut draw = |count: usize| -> Vec<f32> {
                (0..count)
                    .map(|_| rng.random_range(-bound..=bound) as f32)
                    .collect()
            };
            let weight = Tensor::from_vec(draw(fan_in * fan_out), (fan_in, fan_out), device)?;
            let bias = Tensor::from_vec(draw(fan_out), (1, fan_out), device)?;
            layers.push(Dense {
                weight: Var::from_tensor(&weight)?,
                bias: Var::from_tensor(&bias)?,
            });
        }
        Ok(Mlp { layers, output })
    }

    /// Forward pass; with `track = false` no gradient flows into this network's parameters
    /// (used for target networks and for a critic that only differentiates its inputs).
    pub fn forward(&self, x: &Tensor, track: bool) -> candle_core::Result<Tensor> {
        let h = self.forward_linear(x, track)?;
        match self.output {
            OutputActivation::Tanh => h.tanh(),
            OutputActivation::Linear => Ok(h),
        }
    }

    /// The output layer's value before its activation (the actor's pre-tanh action).
    pub fn forward_linear(&self, x: &Tensor, track: bool) -> candle_core::Result<Tensor> {
        let mut h = x.clone();
        let last = self.layers.len() - 1;
        // The bias enters as ones (rows x 1) times b: its gradient is then a matrix product
        // instead of candle's much slower reduction over the batch of a broadcast add.
        let ones = Tensor::ones((x.dims()[0], 1), x.dtype(), x.device())?;
        for (k, layer) in self.layers.iter().enumerate() {
            let (w, b) = if track {
                (layer.weight.as_tensor().clone(), layer.bias.as_tensor().clone())
            } else {
                (layer.weight.as_tensor().detach(), layer.bias.as_tensor().detach())
            };
            h = (h.matmul(&w)? + ones.matmul(&b)?)?;
            if k < last {
                h = h.relu()?;
            }
        }
        Ok(h)
    }

    /// The parameters in a fixed order: layer by layer, weight then bias.
    pub fn vars(&self) -> Vec<&Var> {
        self.layers.iter().flat_map(|l| [&l.weight, &l.bias]).collect()
    }

    /// Names matching `vars()`, e.g. `l0.weight`.
    pub fn var_names(&self) -> Vec<String> {
        (0..self.layers.len())
            .flat_map(|k| [format!("l{k}.weight"), format!("l{k}.bias")])
            .collect()
    }

    /// Layer widths `[input, hidden.., output]`.
    pub fn widths(&self) -> Vec<usize> {
        let mut w = vec![self.layers[0].weight.dims()[0]];
        w.extend(self.layers.iter().map(|l| l.weight.dims()[1]));
        w
    }

    /// Total number of parameters.
    pub fn parameter_count(&self) -> usize {
        self.vars().iter().map(|v| v.elem_count()).sum()
    }

    /// All parameters flattened into one vector, in `vars()` order.
    pub fn flatten(&self) -> candle_core::Result<Vec<f32>> {
        let mut out = Vec::with_capacity(self.parameter_count());
        for v in self.vars() {
            out.extend(v.as_tensor().flatten_all()?.to_vec1::<f32>()?);
        }
        Ok(out)
    }

    /// Sets all parameters from a flat vector produced by `flatten` (exact round trip).
    pub fn unflatten(&self, flat: &[f32]) -> candle_core::Result<()> {
        assert_eq!(
            flat.len(),
            self.parameter_count(),
            "flat parameter vector has the wrong length"
        );
        let mut offset = 0;
        for v in self.vars() {
            let count = v.elem_count();
            let t = Tensor::from_slice(&flat[offset..offset + count], v.shape(), v.device())?;
            v.set(&t)?;
            offset += count;
        }
        Ok(())
    }

    /// Copies every parameter of `other` (same widths) into this network.
    pub fn copy_from(&self, other: &Mlp) -> candle_core::Result<()> {
        for (mine, theirs) in self.vars().into_iter().zip(other.vars()) {
            mine.set(&theirs.as_tensor().copy()?)?;
        }
        Ok(())
    }

    /// Soft target update theta' <- tau theta + (1 - tau) theta' (eq. 24), `self` the target.
    pub fn soft_update_from(&self, online: &Mlp, tau: f64) -> candle_core::Result<()> {
        for (target, source) in self.vars().into_iter().zip(online.vars()) {
            let mixed = ((source.as_tensor() * tau)? + (target.as_tensor() * (1.0 - tau))?)?;
            target.set(&mixed)?;
        }
        Ok(())
    }

    /// A deep copy with its own parameters.
    pub fn deep_clone(&self) -> candle_core::Result<Mlp> {
        let layers = self
            .layers
            .iter()
            .map(|l| {
                Ok(Dense {
                    weight: Var::from_tensor(&l.weight.as_tensor().copy()?)?,
                    bias: Var::from_tensor(&l.bias.as_tensor().copy()?)?,
                })
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Mlp {
            layers,
            output: self.output,
        })
    }

    /// A copy of this network with its parameters on `device`.
    pub fn to_device(&self, device: &Device) -> candle_core::Result<Mlp> {
        let layers = self
            .layers
            .iter()
            .map(|l| {
                Ok(Dense {
                    weight: Var::from_tensor(&l.weight.as_tensor().to_device(device)?)?,
                    bias: Var::from_tensor(&l.bias.as_tensor().to_device(device)?)?,
                })
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Mlp {
            layers,
            output: self.output,
        })
    }

    /// Mean and (population) variance over all weights and biases (the paper's Fig. 15).
    pub fn weight_stats(&self) -> candle_core::Result<(f64, f64)> {
        Ok(mean_and_variance(&self.flatten()?))
    }
}

/// Mean and population variance of a network's flat parameters (`Mlp::flatten`'s order).
pub fn mean_and_variance(flat: &[f32]) -> (f64, f64) {
    let n = flat.len() as f64;
    let mean = flat.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = flat.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n;
    (mean, var)
}

/// A (rows, cols) f32 tensor from a row-major slice.
pub fn matrix(data: &[f32], rows: usize, cols: usize, device: &Device) -> candle_core::Result<Tensor> {
    Tensor::from_slice(data, (rows, cols), device)
}

/// The f32 dtype every network uses.
pub const DTYPE: DType = DType::F32;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn net(seed: u64) -> Mlp {
        Mlp::new(
            &[5, 8, 8, 2],
            OutputActivation::Tanh,
            &mut ChaCha8Rng::seed_from_u64(seed),
            &Device::Cpu,
        )
        .unwrap()
    }

    #[test]
    fn same_seed_same_weights_and_outputs_in_range() {
        let (a, b) = (net(1), net(1));
        assert_eq!(a.flatten().unwrap(), b.flatten().unwrap());
        assert_ne!(a.flatten().unwrap(), net(2).flatten().unwrap());
        let x = matrix(&[10.0; 15], 3, 5, &Device::Cpu).unwrap();
        let y = a.forward(&x, false).unwrap().to_vec2::<f32>().unwrap();
        assert!(y.iter().flatten().all(|v| v.abs() <= 1.0));
        assert_eq!(a.widths(), vec![5, 8, 8, 2]);
        assert_eq!(a.parameter_count(), 5 * 8 + 8 + 8 * 8 + 8 + 8 * 2 + 2);
    }

    #[test]
    fn flatten_unflatten_round_trip_is_exact() {
        let (a, b) = (net(3), net(4));
        let flat = a.flatten().unwrap();
        b.unflatten(&flat).unwrap();
        assert_eq!(b.flatten().unwrap(), flat);
    }

    #[test]
    fn soft_update_mixes_by_tau() {
        let (online, target) = (net(5), net(6));
        let (p, t0) = (online.flatten().unwrap(), target.flatten().unwrap());
        target.soft_update_from(&online, 0.25).unwrap();
        let t1 = target.flatten().unwrap();
        for k in 0..p.len() {
            let expect = 0.25 * p[k] as f64 + 0.75 * t0[k] as f64;
            assert!((t1[k] as f64 - expect).abs() < 1e-6, "param {k}");
        }
        target.soft_update_from(&online, 1.0).unwrap();
        assert_eq!(target.flatten().unwrap(), p);
    }

    #[test]
    fn weight_stats_match_a_direct_computation() {
        let a = net(7);
        let flat = a.flatten().unwrap();
        let (mean, var) = a.weight_stats().unwrap();
        let m = flat.iter().map(|&x| x as f64).sum::<f64>() / flat.len() as f64;
        assert!((mean - m).abs() < 1e-12);
        assert!(var > 0.0);
    }
}
