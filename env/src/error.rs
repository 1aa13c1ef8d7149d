//! Errors returned by the environments. Every failure is a value: nothing in this crate panics on
//! bad input, so the Python bindings can turn each variant into a `ValueError`/`RuntimeError`.

use thiserror::Error;

/// Everything that can go wrong when building, resetting or stepping an environment.
///
/// Whenever one of these is returned from [`crate::Env::step`] because of bad input
/// (wrong length, non-finite values, wrong episode phase), the environment state is unchanged.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnvError {
    /// The action did not have exactly 4 components.
    #[error("action must have {expected} components (dx, dy, dz, gripper), got {got}")]
    ActionLength { expected: usize, got: usize },
    /// An action component was NaN or infinite.
    #[error("action component {index} is not finite ({value}); actions must be finite numbers")]
    NonFiniteAction { index: usize, value: f32 },
    /// `step` was called before the first `reset` (or after a physics failure).
    #[error("step() called before reset(): call reset() to start an episode")]
    NotReset,
    /// `step` was called after the episode reached its horizon or terminated.
    #[error("the episode is over ({reason}); call reset() before stepping again")]
    EpisodeOver { reason: String },
    /// The physics state became non-finite. The episode is abandoned; call `reset`.
    #[error("physics diverged at env step {step}: non-finite state in {what}; call reset()")]
    PhysicsDiverged { step: u32, what: &'static str },
    /// A task name that is not one of the four tasks.
    #[error("unknown task '{0}': expected one of drawer-open, drawer-close, window-open, window-close (optionally with the Meta-World suffix -v3)")]
    UnknownTask(String),
    /// A module name that is not "reach" or "pull-lever".
    #[error("unknown module '{0}': expected 'reach' or 'pull-lever'")]
    UnknownModule(String),
    /// A reward mode that is not "metaworld" or "modular".
    #[error("unknown reward mode '{0}': expected 'metaworld' or 'modular'")]
    UnknownRewardMode(String),
    /// A finger model that is not one of `FingerModel::ALL`'s names: the name given, and the names there are.
    #[error("unknown finger model '{0}': expected one of {1}")]
    UnknownFingerModel(String, String),
    /// A module version that is not one of `ModuleVersion::ALL`'s names: the name given, and the names there are.
    #[error("unknown module version '{0}': expected one of {1}")]
    UnknownModuleVersion(String, String),
    /// An inconsistent or out-of-range configuration.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// A task vector outside the task's sampling box.
    #[error("invalid task vector {vector:?}: must be finite and inside [{low:?}, {high:?}]")]
    InvalidTaskVector { vector: [f64; 3], low: [f64; 3], high: [f64; 3] },
    /// An env outside this crate (a Gymnasium env driven through the Python bindings) failed: its
    /// exception or the check it broke, in words.
    #[error("the env failed: {0}")]
    External(String),
    /// A bug inside the crate (a caught panic). The environment it happened in is abandoned; call `reset`.
    #[error("internal error (a bug, please report it): {0}; call reset()")]
    Internal(String),
}

/// Turns a caught panic payload into an [`EnvError::Internal`].
pub fn panic_to_error(payload: Box<dyn std::any::Any + Send>) -> EnvError {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic with a non-string payload".into());
    EnvError::Internal(msg)
}
