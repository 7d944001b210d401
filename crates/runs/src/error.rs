//! Errors of the run folder's formats: a bad training setting, an unparseable config, an
//! unreadable or malformed file, an invalid scenario.

use std::fmt;
use std::path::PathBuf;

/// What can go wrong reading or writing a run folder's config and logs.
#[derive(Debug)]
pub enum RunError {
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
    /// A file could not be read or written, or a line of it is malformed.
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A run folder's own file says something unusable (e.g. `run.json`).
    Folder {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A checkpoint that cannot be used (missing, of another format version, unreadable).
    Checkpoint {
        /// The checkpoint's folder or file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The scenario config is invalid.
    Scenario(pursuit_sim::ConfigError),
}

impl RunError {
    /// A `Config` error for `key`.
    pub fn config(key: &str, value: impl fmt::Display, reason: &str) -> Self {
        RunError::Config {
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A `Checkpoint` error on `path`.
    pub fn checkpoint(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        RunError::Checkpoint {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// An `Io` error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RunError::Io {
            path: path.into(),
            source,
        }
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Config { key, value, reason } => {
                write!(f, "invalid training config: `{key}` = {value}: {reason}")
            }
            RunError::Parse(msg) => write!(f, "invalid training config: {msg}"),
            // The cause is in the message (callers printing only it lose nothing) and is the
            // `source()` for callers that walk the chain.
            RunError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            RunError::Folder { path, reason } => write!(f, "{}: {reason}", path.display()),
            RunError::Checkpoint { path, reason } => {
                write!(f, "cannot use checkpoint {}: {reason}", path.display())
            }
            RunError::Scenario(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunError::Io { source, .. } => Some(source),
            RunError::Scenario(e) => Some(e),
            _ => None,
        }
    }
}

impl From<pursuit_sim::ConfigError> for RunError {
    fn from(e: pursuit_sim::ConfigError) -> Self {
        RunError::Scenario(e)
    }
}

/// The run formats' result type.
pub type Result<T> = std::result::Result<T, RunError>;
