//! A run's trained actor read straight from its checkpoint, without the learners: the
//! tensors `learner.net{s}.actor.l{k}.weight` (input x output, row-major) and `.bias` of
//! `networks.safetensors` (docs/training.md, "Checkpoints"), flown as the toolkit's actor is:
//! ReLU hidden layers, a tanh output, each layer `x W + b`, an observation shorter than the
//! input zero-padded (the joint layout's). Python's `pursuit.league.run_team` reads actors
//! through this, so that the formats have one reader. Its f32 sums run in another order
//! than the learners' matrix kernel, so its actions match theirs to rounding, not bit for bit.

use crate::checkpoint::{read_meta, Which, NETWORKS};
use crate::error::{Result, RunError};
use std::path::Path;

/// One dense layer: `weight[i * outputs + o]`, `bias[o]`.
#[derive(Debug, Clone, PartialEq)]
struct Layer {
    inputs: usize,
    outputs: usize,
    weight: Vec<f32>,
    bias: Vec<f32>,
}

/// A trained actor: observations in, actions in [-1, 1] out.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorWeights {
    layers: Vec<Layer>,
}

impl ActorWeights {
    /// The actor of network set `net` in the run `run`'s `which` checkpoint.
    pub fn read(run: &Path, net: usize, which: Which) -> Result<Self> {
        let (meta, dir) = read_meta(run, which)?;
        if net >= meta.nets {
            return Err(RunError::checkpoint(
                &dir,
                format!("it has {} network set(s); set {net} was asked for", meta.nets),
            ));
        }
        let path = dir.join(NETWORKS);
        let bytes = std::fs::read(&path).map_err(|e| RunError::io(&path, e))?;
        let file = safetensors::SafeTensors::deserialize(&bytes).map_err(|e| {
            RunError::checkpoint(&path, format!("truncated or corrupt safetensors file: {e}"))
        })?;
        let prefix = format!("learner.net{net}.actor");
        let mut layers = Vec::new();
        while let Ok(weight) = file.tensor(&format!("{prefix}.l{}.weight", layers.len())) {
            let k = layers.len();
            let bias = file.tensor(&format!("{prefix}.l{k}.bias")).map_err(|_| {
                RunError::checkpoint(&path, format!("tensor `{prefix}.l{k}.bias` is missing"))
            })?;
            let (shape, bias_shape) = (weight.shape().to_vec(), bias.shape().to_vec());
            // The learners keep a bias as a (1, out) row.
            if shape.len() != 2 || (bias_shape != [shape[1]] && bias_shape != [1, shape[1]]) {
                return Err(RunError::checkpoint(
                    &path,
                    format!("layer `{prefix}.l{k}` has weight {shape:?} and bias {bias_shape:?}"),
                ));
            }
            let layer = Layer {
                inputs: shape[0],
                outputs: shape[1],
                weight: floats(&path, &format!("{prefix}.l{k}.weight"), &weight)?,
                bias: floats(&path, &format!("{prefix}.l{k}.bias"), &bias)?,
            };
            if let Some(last) = layers.last().map(|l: &Layer| l.outputs) {
                if last != layer.inputs {
                    return Err(RunError::checkpoint(
                        &path,
                        format!(
                            "layer {k} reads {} numbers, layer {} gives {last}",
                            layer.inputs,
                            k - 1
                        ),
                    ));
                }
            }
            layers.push(layer);
        }
        if layers.is_empty() {
            return Err(RunError::checkpoint(&path, format!("it has no `{prefix}`")));
        }
        Ok(ActorWeights { layers })
    }

    /// Numbers per observation row the actor reads.
    pub fn input_width(&self) -> usize {
        self.layers[0].inputs
    }

    /// Numbers per action row.
    pub fn output_width(&self) -> usize {
        self.layers.last().expect("an actor has a layer").outputs
    }

    /// The actions of `rows` observations of `width` numbers each (row-major, `width` at most
    /// [`ActorWeights::input_width`]; shorter rows are zero-padded).
    pub fn act(
        &self,
        observations: &[f32],
        rows: usize,
        width: usize,
    ) -> std::result::Result<Vec<f32>, String> {
        let input = self.input_width();
        if width > input || observations.len() != rows * width {
            return Err(format!(
                "observations of {} numbers as {rows} rows of {width}: expected rows of at most {input}",
                observations.len()
            ));
        }
        if let Some(k) = observations.iter().position(|x| !x.is_finite()) {
            return Err(format!("observation number {k} is {}", observations[k]));
        }
        let mut out = Vec::with_capacity(rows * self.output_width());
        let mut x = vec![0.0f32; input];
        for row in observations.chunks(width.max(1)).take(rows) {
            x.iter_mut().for_each(|v| *v = 0.0);
            x[..row.len()].copy_from_slice(row);
            let mut current = x.clone();
            for (k, layer) in self.layers.iter().enumerate() {
                let mut next = layer.bias.clone();
                for (i, &xi) in current.iter().enumerate() {
                    let weights = &layer.weight[i * layer.outputs..(i + 1) * layer.outputs];
                    for (n, &w) in next.iter_mut().zip(weights) {
                        *n += xi * w;
                    }
                }
                if k + 1 < self.layers.len() {
                    next.iter_mut().for_each(|v| *v = v.max(0.0));
                }
                current = next;
            }
            out.extend(current.iter().map(|v| v.tanh()));
        }
        Ok(out)
    }
}

/// A tensor's numbers as f32 (the checkpoints hold f32 only).
fn floats(path: &Path, name: &str, view: &safetensors::tensor::TensorView<'_>) -> Result<Vec<f32>> {
    if view.dtype() != safetensors::Dtype::F32 {
        return Err(RunError::checkpoint(
            path,
            format!("tensor `{name}` is {:?}, not F32", view.dtype()),
        ));
    }
    Ok(view
        .data()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2-3-2 actor written as a checkpoint would hold it.
    fn write_actor(dir: &Path) {
        let w0: Vec<f32> = vec![1.0, -1.0, 0.5, 0.0, 2.0, -0.5];
        let b0: Vec<f32> = vec![0.0, 0.5, -1.0];
        let w1: Vec<f32> = vec![0.25, -0.5, 1.0, 0.0, -1.0, 2.0];
        let b1: Vec<f32> = vec![0.1, -0.1];
        let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let data = [bytes(&w0), bytes(&b0), bytes(&w1), bytes(&b1)];
        let shapes = [vec![2, 3], vec![1, 3], vec![3, 2], vec![2]];
        let names = ["l0.weight", "l0.bias", "l1.weight", "l1.bias"];
        let views: Vec<(String, safetensors::tensor::TensorView<'_>)> = names
            .iter()
            .zip(&shapes)
            .zip(&data)
            .map(|((n, s), d)| {
                let view =
                    safetensors::tensor::TensorView::new(safetensors::Dtype::F32, s.clone(), d).unwrap();
                (format!("learner.net0.actor.{n}"), view)
            })
            .collect();
        let checkpoint = dir.join("checkpoint");
        std::fs::create_dir_all(&checkpoint).unwrap();
        safetensors::serialize_to_file(views, None, &checkpoint.join(NETWORKS)).unwrap();
        let meta = serde_json::json!({
            "format_version": crate::checkpoint::FORMAT_VERSION, "algorithm": "maddpg", "episode": 1,
            "env_steps": 1, "wall_s": 0.0, "seed": 1, "config": "", "agents": 1, "nets": 1,
            "updates": 0, "actor_widths": [2, 3, 2], "critic_widths": [], "adam_steps": [],
            "rng": {"seed": "00".repeat(32), "stream": 0, "word_pos": "0"}
        });
        std::fs::write(checkpoint.join("meta.json"), meta.to_string()).unwrap();
    }

    #[test]
    fn the_actor_flies_as_computed_by_hand() {
        let dir = tempfile::tempdir().unwrap();
        write_actor(dir.path());
        let actor = ActorWeights::read(dir.path(), 0, Which::Last).unwrap();
        assert_eq!((actor.input_width(), actor.output_width()), (2, 2));
        // x = (1, 2): hidden = relu(1*(1,-1,.5) + 2*(0,2,-.5) + (0,.5,-1)) = relu(1, 3.5, -1.5)
        // = (1, 3.5, 0); out = (1*.25 + 3.5*1 + .1, 1*-.5 + 0 + -.1) = (3.85, -0.6), then tanh.
        let a = actor.act(&[1.0, 2.0], 1, 2).unwrap();
        assert!(
            (a[0] - 3.85f32.tanh()).abs() < 1e-6 && (a[1] - (-0.6f32).tanh()).abs() < 1e-6,
            "{a:?}"
        );
        // A shorter row is zero-padded: x = (1, 0).
        let padded = actor.act(&[1.0], 1, 1).unwrap();
        assert_eq!(padded, actor.act(&[1.0, 0.0], 1, 2).unwrap());
        assert!(actor
            .act(&[1.0, 2.0, 3.0], 1, 3)
            .unwrap_err()
            .contains("at most 2"));
        assert!(actor.act(&[f32::NAN, 0.0], 1, 2).unwrap_err().contains("NaN"));
        let err = ActorWeights::read(dir.path(), 1, Which::Last)
            .unwrap_err()
            .to_string();
        assert!(err.contains("1 network set(s)"), "{err}");
    }
}
