//! Errors: the package's exception classes, the mapping of Rust errors to them, and `guarded`, which every
//! entry point runs in (a Rust panic becomes `InternalError`).

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

use rapierworld_env::panic_to_error;
use rapierworld_env::EnvError;

// The exception classes are `rapierworld.errors`'s (they subclass Gymnasium's error types and the
// fitting builtin, which a class made in Rust cannot): pyo3 imports them by name on first use.
pyo3::import_exception!(rapierworld.errors, InvalidAction);
pyo3::import_exception!(rapierworld.errors, InvalidArgument);
pyo3::import_exception!(rapierworld.errors, ResetNeeded);
pyo3::import_exception!(rapierworld.errors, EpisodeOver);
pyo3::import_exception!(rapierworld.errors, PhysicsDiverged);
pyo3::import_exception!(rapierworld.errors, InternalError);

pub(crate) fn env_err(e: EnvError) -> PyErr {
    let msg = e.to_string();
    match e {
        EnvError::ActionLength { .. } | EnvError::NonFiniteAction { .. } => InvalidAction::new_err(msg),
        EnvError::NotReset => ResetNeeded::new_err(msg),
        EnvError::EpisodeOver { .. } => EpisodeOver::new_err(msg),
        EnvError::PhysicsDiverged { .. } => PhysicsDiverged::new_err(msg),
        EnvError::Internal(_) => InternalError::new_err(msg),
        EnvError::External(_) => pyo3::exceptions::PyRuntimeError::new_err(msg),
        EnvError::UnknownTask(_)
        | EnvError::UnknownModule(_)
        | EnvError::UnknownRewardMode(_)
        | EnvError::UnknownFingerModel(..)
        | EnvError::UnknownModuleVersion(..)
        | EnvError::InvalidConfig(_)
        | EnvError::InvalidTaskVector { .. } => InvalidArgument::new_err(msg),
    }
}

/// Runs `f`, turning a panic into `InternalError` (the default hook still prints it to stderr).
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(env_err(panic_to_error(payload))),
    }
}

/// Raises a Rust panic inside the guard; the tests check that Python sees `InternalError`.
#[pyfunction]
pub(crate) fn _panic_for_test() -> PyResult<()> {
    guarded(|| panic!("deliberate panic from _panic_for_test"))
}

/// Spins for `seconds` while holding the GIL: the negative control of the tests that check that
/// long calls release it (their measurement must fail on this call).
#[pyfunction]
pub(crate) fn _hold_gil_for_test(seconds: f64) -> PyResult<()> {
    guarded(|| {
        let t = std::time::Instant::now();
        while t.elapsed().as_secs_f64() < seconds {
            std::hint::spin_loop();
        }
        Ok(())
    })
}
