//! `run.json`: the algorithm and seed a run folder was created with, beside its
//! `config.toml`, so that a folder with no checkpoint yet can be restarted exactly and a
//! resume can refuse a conflicting `--algo` or `--seed`.

use crate::atomic_file::write_atomically;
use crate::error::{Result, RunError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file's name inside a run folder.
pub const RUN_IDENTITY: &str = "run.json";

/// The algorithm and seed a run was created with.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// `maddpg`, `m3ddpg` or `pso-m3ddpg`.
    pub algorithm: String,
    /// The run seed.
    pub seed: u64,
}

impl RunIdentity {
    /// Writes `dir/run.json`, whole or not at all.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string(self).expect("identity serialises");
        write_atomically(&dir.join(RUN_IDENTITY), text.as_bytes())
    }

    /// Reads `dir/run.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(RUN_IDENTITY);
        let text = std::fs::read_to_string(&path).map_err(|e| RunError::io(&path, e))?;
        serde_json::from_str(&text).map_err(|e| RunError::Folder {
            path,
            reason: format!("unreadable: {e}"),
        })
    }
}
