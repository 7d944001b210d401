//! Checkpoints' tensors: every network and optimiser state of a learner in
//! `networks.safetensors`, written and read through candle, inside the checkpoint folders whose
//! layout and `meta.json` are `pursuit_runs::checkpoint`'s (swapped in by renames, so that a
//! kill at any moment leaves the last good checkpoint readable).
//!
//! Which tensors a learner writes is its own layout, stated beside it in `learners/`. Every
//! learner keeps its actors under `learner.net{s}.actor` ([`take_actors`]), so evaluation reads
//! any run the same way.

use crate::error::{LearnError, Result};
use crate::nets::adam::Adam;
use crate::nets::network::Mlp;
use candle_core::{Device, Tensor};
pub use pursuit_runs::checkpoint::{
    default_which, has_best, CheckpointMeta, RngState, Which, BEST, FORMAT_VERSION, HISTORY,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Tensors of a checkpoint by name.
pub type TensorMap = HashMap<String, Tensor>;

/// Adds a network's parameters under `prefix.`.
pub fn put_network(map: &mut TensorMap, prefix: &str, net: &Mlp) -> Result<()> {
    for (name, var) in net.var_names().into_iter().zip(net.vars()) {
        map.insert(format!("{prefix}.{name}"), var.as_tensor().copy()?);
    }
    Ok(())
}

/// Loads a network's parameters from `prefix.`, checking every shape.
pub fn take_network(map: &TensorMap, prefix: &str, net: &Mlp, path: &Path) -> Result<()> {
    for (name, var) in net.var_names().into_iter().zip(net.vars()) {
        let key = format!("{prefix}.{name}");
        let t = map
            .get(&key)
            .ok_or_else(|| LearnError::checkpoint(path, format!("tensor `{key}` is missing")))?;
        if t.dims() != var.dims() {
            return Err(LearnError::checkpoint(
                path,
                format!(
                    "tensor `{key}` has shape {:?}, the config needs {:?}",
                    t.dims(),
                    var.dims()
                ),
            ));
        }
        var.set(&t.to_device(var.device())?)?;
    }
    Ok(())
}

pub(crate) fn put_adam(map: &mut TensorMap, prefix: &str, adam: &Adam) -> Result<()> {
    for (k, (m, v)) in adam.m.iter().zip(&adam.v).enumerate() {
        map.insert(
            format!("{prefix}.m{k}"),
            Tensor::from_slice(m, m.len(), &Device::Cpu)?,
        );
        map.insert(
            format!("{prefix}.v{k}"),
            Tensor::from_slice(v, v.len(), &Device::Cpu)?,
        );
    }
    Ok(())
}

pub(crate) fn take_adam(
    map: &TensorMap,
    prefix: &str,
    adam: &mut Adam,
    steps: u64,
    path: &Path,
) -> Result<()> {
    for k in 0..adam.m.len() {
        for (which, store) in [("m", &mut adam.m[k]), ("v", &mut adam.v[k])] {
            let key = format!("{prefix}.{which}{k}");
            let t = map
                .get(&key)
                .ok_or_else(|| LearnError::checkpoint(path, format!("tensor `{key}` is missing")))?;
            let values = t.flatten_all()?.to_vec1::<f32>()?;
            if values.len() != store.len() {
                return Err(LearnError::checkpoint(
                    path,
                    format!(
                        "tensor `{key}` has {} values, expected {}",
                        values.len(),
                        store.len()
                    ),
                ));
            }
            *store = values;
        }
    }
    adam.t = steps;
    Ok(())
}

/// The distinct actors only (one per network set), as the evaluation needs them; `prefix`
/// is `learner` or `swarm.best`.
pub fn take_actors(map: &TensorMap, prefix: &str, actors: &[Mlp], path: &Path) -> Result<()> {
    for (s, actor) in actors.iter().enumerate() {
        take_network(map, &format!("{prefix}.net{s}.actor"), actor, path)?;
    }
    Ok(())
}

/// Writes `tensors` and `meta` as the run's checkpoint, replacing the previous one only
/// once the new one is complete and keeping the newest `keep` (`pursuit_runs::checkpoint::save`).
pub fn save(run: &Path, tensors: &TensorMap, meta: &CheckpointMeta, keep: u64) -> Result<()> {
    pursuit_runs::checkpoint::save(run, meta, keep, |path| write_networks(tensors, path))
}

/// Writes `tensors` and `meta` as `checkpoint/best/` (the best periodic evaluation so far).
pub fn save_best(run: &Path, tensors: &TensorMap, meta: &CheckpointMeta) -> Result<()> {
    pursuit_runs::checkpoint::save_best(run, meta, |path| write_networks(tensors, path))
}

fn write_networks(tensors: &TensorMap, path: &Path) -> Result<()> {
    candle_core::safetensors::save(tensors, path)
        .map_err(|e| LearnError::checkpoint(path, format!("cannot write the networks (disk full?): {e}")))
}

/// Reads the run's last good checkpoint; a missing, truncated or unreadable one is an error
/// naming the file.
pub fn load(run: &Path) -> Result<(TensorMap, CheckpointMeta, PathBuf)> {
    load_which(run, Which::Last)
}

/// Reads the run's last or best checkpoint (`pursuit_runs::checkpoint::find` says where it is
/// looked for).
pub fn load_which(run: &Path, which: Which) -> Result<(TensorMap, CheckpointMeta, PathBuf)> {
    let (meta, dir) = read_meta(run, which)?;
    let networks = dir.join(pursuit_runs::checkpoint::NETWORKS);
    let tensors = candle_core::safetensors::load(&networks, &Device::Cpu).map_err(|e| {
        LearnError::checkpoint(&networks, format!("truncated or corrupt safetensors file: {e}"))
    })?;
    Ok((tensors, meta, dir))
}

/// The metadata of the run's last or best checkpoint, and its folder, without its tensors.
pub fn read_meta(run: &Path, which: Which) -> Result<(CheckpointMeta, PathBuf)> {
    Ok(pursuit_runs::checkpoint::read_meta(run, which)?)
}
