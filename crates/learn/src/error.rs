//! Typed errors of the learners: bad training settings, unreadable or mismatched
//! checkpoints and logs, and failures of the tensor library or the simulator.

use std::fmt;
use std::path::PathBuf;

/// Everything that can go wrong while training, evaluating or loading.
#[derive(Debug)]
pub enum LearnError {
    /// A `[train]` or `[pso]` value outside what the learner accepts.
    Config {
        /// Dotted key, e.g. `train.batch_size`.
        key: String,
        /// The value as written.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
    /// The training sections did not parse or named an unknown key.
    Parse(String),
    /// A checkpoint that cannot be used.
    Checkpoint {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A file could not be read or written.
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The tensor library failed.
    Tensor(candle_core::Error),
    /// The simulator refused something.
    Sim(pursuit_sim::SimError),
    /// The scenario config is invalid.
    Scenario(pursuit_sim::ConfigError),
    /// An episode could not be played to its end (a refused action, for example NaN).
    Episode(String),
    /// A run folder's config or log (`pursuit-runs`).
    Run(pursuit_runs::RunError),
    /// An evaluation stopped (`pursuit_sim::evaluate`).
    Evaluation(pursuit_sim::EvalError),
    /// A trained policy does not fit the scenario it was asked to fly.
    Mismatch(String),
    /// A request that conflicts with the run folder it names (a resume's `--algo` or
    /// `--seed`, a resume of a folder without a checkpoint).
    Request(String),
    /// A figure or the report page could not be read or drawn (`pursuit-viz`).
    Figures(pursuit_viz::VizError),
    /// A `--device` that cannot be used.
    Device {
        /// The name as given.
        name: String,
        /// Why not.
        reason: String,
    },
}

impl LearnError {
    pub(crate) fn config(key: &str, value: impl fmt::Display, reason: &str) -> Self {
        LearnError::Config {
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    pub(crate) fn checkpoint(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        LearnError::Checkpoint {
            path: path.into(),
            reason: reason.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        LearnError::Io {
            path: path.into(),
            source,
        }
    }
}

impl fmt::Display for LearnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LearnError::Config { key, value, reason } => {
                write!(f, "invalid training config: `{key}` = {value}: {reason}")
            }
            LearnError::Parse(msg) => write!(f, "invalid training config: {msg}"),
            LearnError::Checkpoint { path, reason } => {
                write!(f, "cannot use checkpoint {}: {reason}", path.display())
            }
            // The cause is in the message too (callers that print only the message lose
            // nothing) and is the `source()` for callers that walk the chain.
            LearnError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            LearnError::Tensor(e) => write!(f, "tensor error: {e}"),
            LearnError::Sim(e) => write!(f, "{e}"),
            LearnError::Scenario(e) => write!(f, "{e}"),
            LearnError::Episode(e) => write!(f, "episode stopped: {e}"),
            LearnError::Run(e) => write!(f, "{e}"),
            LearnError::Figures(e) => write!(f, "{e}"),
            LearnError::Evaluation(e) => write!(f, "{e}"),
            LearnError::Mismatch(why) => write!(f, "{why}"),
            LearnError::Request(why) => write!(f, "{why}"),
            LearnError::Device { name, reason } => write!(f, "--device {name}: {reason}"),
        }
    }
}

impl std::error::Error for LearnError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LearnError::Io { source, .. } => Some(source),
            LearnError::Tensor(e) => Some(e),
            // Run, Sim and Scenario display their inner error itself (they are transparent).
            LearnError::Run(e) => e.source(),
            _ => None,
        }
    }
}

impl From<candle_core::Error> for LearnError {
    fn from(e: candle_core::Error) -> Self {
        LearnError::Tensor(e)
    }
}

impl From<pursuit_sim::SimError> for LearnError {
    fn from(e: pursuit_sim::SimError) -> Self {
        LearnError::Sim(e)
    }
}

impl From<pursuit_viz::VizError> for LearnError {
    fn from(e: pursuit_viz::VizError) -> Self {
        LearnError::Figures(e)
    }
}

impl From<pursuit_runs::RunError> for LearnError {
    fn from(e: pursuit_runs::RunError) -> Self {
        LearnError::Run(e)
    }
}

impl From<pursuit_sim::EvalError> for LearnError {
    fn from(e: pursuit_sim::EvalError) -> Self {
        LearnError::Evaluation(e)
    }
}

impl From<pursuit_sim::ConfigError> for LearnError {
    fn from(e: pursuit_sim::ConfigError) -> Self {
        LearnError::Scenario(e)
    }
}

/// The learners' result type.
pub type Result<T> = std::result::Result<T, LearnError>;
