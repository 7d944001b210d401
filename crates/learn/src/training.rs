//! A training run of any algorithm, as `pursuit train` drives it: the off-policy learners
//! (MADDPG, M3DDPG, PSO-M3DDPG; `trainer.rs`) or MAPPO (`mappo_trainer.rs`), chosen by the
//! algorithm a fresh run names or a run folder records.

use crate::checkpoint::{self, Which};
use crate::config::Algorithm;
use crate::error::{LearnError, Result};
use crate::identity::RunIdentity;
use crate::logging::EpisodeRow;
use crate::mappo_trainer::MappoTrainer;
use crate::run_config::RunConfig;
use crate::trainer::{TrainSummary, Trainer};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// A learner being trained in a run folder.
pub enum Training {
    /// MADDPG, M3DDPG or PSO-M3DDPG.
    OffPolicy(Box<Trainer>),
    /// MAPPO.
    Mappo(Box<MappoTrainer>),
}

impl Training {
    /// Starts a fresh run of `algorithm` in `dir`.
    pub fn new(run: RunConfig, algorithm: Algorithm, seed: u64, dir: &Path) -> Result<Self> {
        Ok(match algorithm {
            Algorithm::Mappo => Training::Mappo(Box::new(MappoTrainer::new(run, seed, dir)?)),
            _ => Training::OffPolicy(Box::new(Trainer::new(run, algorithm, seed, dir)?)),
        })
    }

    /// Continues the run in `dir` from its last checkpoint.
    pub fn resume(dir: &Path) -> Result<Self> {
        Ok(match recorded_algorithm(dir)? {
            Algorithm::Mappo => Training::Mappo(Box::new(MappoTrainer::resume(dir)?)),
            _ => Training::OffPolicy(Box::new(Trainer::resume(dir)?)),
        })
    }

    /// Starts the run in `dir`, which has no checkpoint, again from episode 0.
    pub fn restart(dir: &Path) -> Result<Self> {
        Ok(match recorded_algorithm(dir)? {
            Algorithm::Mappo => Training::Mappo(Box::new(MappoTrainer::restart(dir)?)),
            _ => Training::OffPolicy(Box::new(Trainer::restart(dir)?)),
        })
    }

    /// Moves the learner to `device`; MAPPO's hand-written networks run on the CPU only.
    pub fn learner_to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        match self {
            Training::OffPolicy(t) => t.learner_to_device(device),
            Training::Mappo(_) if device.is_cpu() => Ok(()),
            Training::Mappo(_) => Err(LearnError::config(
                "--device",
                format!("{device:?}"),
                "mappo runs on the CPU (its networks are the hand-written CPU MLP)",
            )),
        }
    }

    /// The resolved config.
    pub fn config(&self) -> &RunConfig {
        match self {
            Training::OffPolicy(t) => t.config(),
            Training::Mappo(t) => t.config(),
        }
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        match self {
            Training::OffPolicy(t) => t.episodes_done(),
            Training::Mappo(t) => t.episodes_done(),
        }
    }

    /// Trains until `target` episodes or `stop`; a checkpoint is written at the end.
    pub fn run(
        &mut self,
        target: u64,
        stop: &AtomicBool,
        on_episode: &mut dyn FnMut(&EpisodeRow),
    ) -> Result<TrainSummary> {
        match self {
            Training::OffPolicy(t) => t.run(target, stop, on_episode),
            Training::Mappo(t) => t.run(target, stop, on_episode),
        }
    }
}

/// The algorithm the run in `dir` trains: `run.json`, or the checkpoint.
fn recorded_algorithm(dir: &Path) -> Result<Algorithm> {
    let name = match RunIdentity::read(dir) {
        Ok(identity) => identity.algorithm,
        // Runs made before run.json existed: the checkpoint knows (and names its absence).
        Err(_) => checkpoint::read_meta(dir, Which::Last)?.0.algorithm,
    };
    Algorithm::parse(&name)
        .ok_or_else(|| LearnError::checkpoint(dir, format!("unknown algorithm `{name}` in the run folder")))
}
