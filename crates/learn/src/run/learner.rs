//! The one interface between a run and the algorithm it trains. The run (`run/core.rs`, driven
//! by `training.rs`) owns what every run folder has (seeds and random stream, counters, logs, the periodic
//! evaluation and `checkpoint/best`, the checkpoint schedule, resume, restart, the stop flag);
//! a [`Learner`] owns its networks, its data and its own logs, and knows how to collect, learn,
//! evaluate itself and lay its state out in a checkpoint.
//!
//! A learner's [`Learner::advance`] returns at every point where the run may act: after each
//! finished episode that allows it, and at the end of each unit of work (a vector step, a
//! rollout and its update, a PSO generation), where the run may also stop.

use super::checkpoint::{CheckpointMeta, TensorMap};
use super::core::LearnerMeta;
use super::core::RunCore;
use crate::error::{LearnError, Result};
use pursuit_runs::logging::EpisodeRow;
use pursuit_runs::run_config::RunConfig;
use rand_chacha::ChaCha8Rng;
use std::any::Any;
use std::path::Path;

/// What the run may do when a learner's [`Learner::advance`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pause {
    /// A due checkpoint may be written now.
    pub checkpoint: bool,
    /// A due periodic evaluation may run now.
    pub evaluate: bool,
    /// A unit of work is complete: the run may stop here.
    pub boundary: bool,
}

impl Pause {
    /// Nothing may happen: more of the unit follows.
    pub const NONE: Pause = Pause {
        checkpoint: false,
        evaluate: false,
        boundary: false,
    };
    /// After an episode inside a unit where checkpoints may fall.
    pub const EPISODE: Pause = Pause {
        checkpoint: true,
        evaluate: true,
        boundary: false,
    };
    /// After an episode inside a unit that must not be cut by a checkpoint (a PSO generation).
    pub const EVALUATE_ONLY: Pause = Pause {
        checkpoint: false,
        evaluate: true,
        boundary: false,
    };
    /// The end of a unit, without events.
    pub const BOUNDARY: Pause = Pause {
        checkpoint: false,
        evaluate: false,
        boundary: true,
    };
    /// The end of a unit, where a due checkpoint and evaluation take place.
    pub const UNIT_DONE: Pause = Pause {
        checkpoint: true,
        evaluate: true,
        boundary: true,
    };
}

/// A periodic evaluation's result.
pub(crate) struct Evaluation {
    /// Episodes flown.
    pub episodes: u64,
    /// The pursuers' capture rate (in the two-sided game, the evaders caught).
    pub capture_rate: f64,
    /// Episodes in which every evader was caught.
    pub success_rate: f64,
    /// The pursuers' mean global return.
    pub mean_return: f64,
    /// Whether a better score than any before becomes `checkpoint/best` (not in the
    /// two-sided game, where what one team gains the other loses).
    pub may_be_best: bool,
}

impl Evaluation {
    /// The evaluation of the pursuers against the manoeuvres, which may become the best.
    pub fn of(stats: &pursuit_sim::EvalStats) -> Self {
        Evaluation {
            episodes: stats.episodes as u64,
            capture_rate: stats.capture_rate,
            success_rate: stats.success_rate,
            mean_return: stats.mean_return,
            may_be_best: true,
        }
    }
}

/// An algorithm being trained in a run folder.
pub(crate) trait Learner: Any {
    /// Refuses a config this learner cannot train, before anything is written.
    fn check(run: &RunConfig) -> Result<()>
    where
        Self: Sized;

    /// A fresh learner for the run in `core` (its folder already created); `init` is the
    /// networks' random stream.
    fn fresh(core: &RunCore, init: &mut ChaCha8Rng) -> Result<Self>
    where
        Self: Sized;

    /// The learner a checkpoint holds, for the run in `core` (at the checkpoint's counters).
    fn resume(core: &RunCore, tensors: &TensorMap, meta: &CheckpointMeta, path: &Path) -> Result<Self>
    where
        Self: Sized;

    /// Collects and learns until the run may act (see the module doc); finished episodes go
    /// to `core.log_episode`, then to `on_episode`.
    fn advance(&mut self, core: &mut RunCore, on_episode: &mut dyn FnMut(&EpisodeRow)) -> Result<Pause>;

    /// The periodic evaluation: the deterministic policy on the run's fixed episodes.
    fn evaluate(&self, core: &RunCore) -> Result<Evaluation>;

    /// Adds every network and optimiser to `tensors`; returns the learner's metadata.
    fn save(&self, tensors: &mut TensorMap) -> Result<LearnerMeta>;

    /// Brings the learner's own logs to the disk (before a checkpoint).
    fn sync_logs(&self) -> Result<()> {
        Ok(())
    }

    /// Moves the networks to `device`; by default the learner runs on the CPU only.
    fn to_device(&mut self, device: &candle_core::Device) -> Result<()> {
        match device.is_cpu() {
            true => Ok(()),
            false => Err(LearnError::config(
                "--device",
                format!("{device:?}"),
                "this learner runs on the CPU (its networks are the hand-written CPU MLP)",
            )),
        }
    }

    /// The learner as `Any`, for callers that know its type (tests, diagnostics).
    fn as_any(&self) -> &dyn Any;
}
