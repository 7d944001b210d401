//! `pursuit-runs`: what a run folder holds, typed once for the trainer (`pursuit-learn`),
//! the figures (`pursuit-viz`) and the binary, with no ML dependency:
//!
//! * [`config`]: the `[train]` and `[pso]` settings and the algorithm names;
//! * [`run_config`]: the resolved preset (`config.toml`), with `--set` overrides;
//! * [`logging`]: `episodes.jsonl`/`.csv`, `generations.jsonl`, `evals.jsonl`, written so
//!   that a kill loses nothing before the last checkpoint;
//! * [`actor_file`]: a run's trained actor read from its checkpoint, for Python;
//! * [`checkpoint`]: the checkpoint folders' layout and `meta.json`;
//! * [`identity`]: `run.json`, the algorithm and seed a run was created with;
//! * [`crossplay_file`]: `pursuit crossplay`'s table;
//! * [`league_file`]: `pursuit league`'s state and iteration log;
//! * [`folder_kind`]: what a folder holds, so that no command writes into another's;
//! * [`atomic_file`]: every output written whole or not at all;
//! * [`printed`]: JSON for people and tables, floats rounded to 10 significant digits.

#![deny(missing_docs)]

pub mod actor_file;
pub mod atomic_file;
pub mod checkpoint;
pub mod config;
pub mod crossplay_file;
pub mod error;
pub mod eval_file;
pub mod folder_kind;
pub mod identity;
pub mod league_file;
mod limits;
pub mod logging;
mod mappo_config;
pub mod printed;
mod pso_config;
pub mod run_config;

pub use config::{Algorithm, MappoConfig, PsoConfig, TrainConfig};
pub use error::{Result, RunError};
pub use identity::RunIdentity;
pub use run_config::RunConfig;
