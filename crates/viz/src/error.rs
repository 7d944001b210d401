//! Errors of the figure code: unreadable inputs and drawing failures, each naming the file.

use std::fmt;
use std::path::PathBuf;

/// What went wrong while reading data or drawing.
#[derive(Debug)]
pub enum VizError {
    /// An input that is missing, unreadable or malformed.
    Input {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The drawing backend failed.
    Draw {
        /// The figure being drawn.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
}

impl fmt::Display for VizError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VizError::Input { path, reason } => write!(f, "cannot read {}: {reason}", path.display()),
            VizError::Draw { path, reason } => write!(f, "cannot draw {}: {reason}", path.display()),
        }
    }
}

impl std::error::Error for VizError {}

/// The figure code's result type.
pub type Result<T> = std::result::Result<T, VizError>;

pub(crate) fn input(path: impl Into<PathBuf>, reason: impl fmt::Display) -> VizError {
    VizError::Input {
        path: path.into(),
        reason: reason.to_string(),
    }
}

pub(crate) fn draw(path: impl Into<PathBuf>, reason: impl fmt::Display) -> VizError {
    VizError::Draw {
        path: path.into(),
        reason: reason.to_string(),
    }
}
