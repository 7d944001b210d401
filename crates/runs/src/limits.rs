//! The bounds every training setting is checked against, and the range check that names a
//! setting and its value; shared by the `[train]`, `[pso]` and `[mappo]` sections.

use crate::error::{Result, RunError};

/// Most transitions a replay buffer holds.
pub const MAX_BUFFER_CAPACITY: u64 = 10_000_000;
/// Largest minibatch.
pub const MAX_BATCH_SIZE: u64 = 65_536;
/// Most hidden layers.
pub const MAX_HIDDEN_LAYERS: usize = 8;
/// Most units in one hidden layer.
pub const MAX_HIDDEN_WIDTH: usize = 4096;
/// Most environments stepped together while collecting.
pub const MAX_ENVS: u64 = 4096;
/// Most training episodes in one run.
pub const MAX_EPISODES: u64 = 100_000_000;

/// A finite `v` in (lo, hi] (`lo_open`) or [lo, hi], else an error naming `key` and `v`.
pub(crate) fn in_range(key: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<()> {
    let ok = v.is_finite() && v <= hi && if lo_open { v > lo } else { v >= lo };
    if ok {
        Ok(())
    } else {
        let open = if lo_open { "(" } else { "[" };
        Err(RunError::config(
            key,
            v,
            &format!("must be a finite number in {open}{lo}, {hi}]"),
        ))
    }
}
