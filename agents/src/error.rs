//! Errors of the agents crate. Every failure is a value; nothing here panics on bad input.

use std::path::PathBuf;

use rapierworld_env::EnvError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum AgentError {
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error("invalid agent configuration: {0}")]
    Config(String),
    /// An input a policy was asked to act on or a caller passed in (an observation of the wrong size, NaN).
    #[error("{0}")]
    InvalidInput(String),
    #[error("checkpoint {path}: {reason}")]
    Checkpoint { path: PathBuf, reason: String },
    #[error("i/o error on {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("training diverged at env step {step}: {what} is not finite; the last good checkpoint is kept")]
    NonFinite { step: u64, what: String },
}

impl AgentError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AgentError::Io { path: path.into(), source }
    }
    pub fn checkpoint(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        AgentError::Checkpoint { path: path.into(), reason: reason.into() }
    }
}
