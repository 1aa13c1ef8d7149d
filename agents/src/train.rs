//! The entry point of training: [`train`] runs what a [`TrainSpec`] asks for.

use std::path::Path;

use crate::config::Algorithm;
use crate::error::AgentError;
use crate::runner::on_pool;
use crate::spec::{Summary, TrainSpec};

/// Trains an agent as `spec` says and writes `metrics.csv`, `summary.json`, `config.json` and the
/// checkpoints into `spec.out`. Returns the summary.
pub fn train(spec: &TrainSpec) -> Result<Summary, AgentError> {
    spec.validate()?;
    let created = !spec.out.exists();
    std::fs::create_dir_all(&spec.out).map_err(|e| AgentError::io(&spec.out, e))?;
    // The run executes on a thread of rayon's pool, so the learner's two-thread splits are local
    // joins: called from outside the pool, every join would go through rayon's global injector
    // queue, which allocates a block every 63 jobs and wakes a sleeping worker each time.
    let result = on_pool(|| match spec.agent {
        Algorithm::Sac => crate::sac::train_sac(spec),
        Algorithm::Hasac => crate::hasac::train_hasac(spec),
    });
    if result.is_err() && created {
        remove_if_empty(&spec.out);
    }
    result
}

/// A failed run leaves no empty output directory behind when it created it: a tree of empty
/// directories is removed; a directory that existed before, or that holds any file, is kept.
fn remove_if_empty(dir: &Path) {
    fn holds_files(dir: &Path) -> bool {
        match std::fs::read_dir(dir) {
            Ok(entries) => entries.flatten().any(|e| !e.path().is_dir() || holds_files(&e.path())),
            Err(_) => true,
        }
    }
    if !holds_files(dir) {
        let _ = std::fs::remove_dir_all(dir);
    }
}
