//! The entry point of training: [`train`] runs what a [`TrainSpec`] asks for.

use std::path::Path;

use crate::config::Algorithm;
use crate::error::AgentError;
use crate::hasac::curriculum;
use crate::nn::Dims;
use crate::run::files::RUN_FILES;
use crate::run::{execute, Envs, RunPlan};
use crate::spec::{Summary, TrainSpec};

/// Trains an agent as `spec` says and writes `metrics.csv`, `summary.json`, `config.json` and the
/// checkpoints into `spec.out`. Returns the summary.
pub fn train(spec: &TrainSpec) -> Result<Summary, AgentError> {
    spec.validate()?;
    run_into(spec, || plan(spec))
}

/// Trains SAC on the env `envs` builds for `spec.task` (its name; any env with box spaces of sizes
/// `dims`, e.g. a Gymnasium env through the Python bindings): the run `spec` asks for, with the same
/// files, evaluation, checkpoints and resume as [`train`] on a RapierWorld task. `spec.fingers` is not applied (the
/// env is built by its caller): it names the env's finger model where the env is one of RapierWorld's Gymnasium envs
/// (the Python `SAC` sets it), recorded in every checkpoint's header so that an evaluation or a resume meets the same
/// physics; None for any other env ([`TrainSpec::new`] names RapierWorld's default model, so clear it then).
pub fn train_on(spec: &TrainSpec, envs: Envs, dims: Dims) -> Result<Summary, AgentError> {
    spec.validate()?;
    if spec.agent != Algorithm::Sac || spec.module.is_some() || spec.elite.is_some() {
        return Err(AgentError::Config(
            "an external env trains SAC on the whole env: HASAC, modules and the elite buffer need RapierWorld's tasks".into(),
        ));
    }
    if dims.obs == 0 || dims.act == 0 {
        return Err(AgentError::Config(format!("the env's spaces must not be empty (got {dims:?})")));
    }
    run_into(spec, || RunPlan::single_on(spec, &spec.task, None, envs, dims))
}

/// Executes the plan `make_plan` returns into `spec.out`: refuses an `out` holding a run unless told to resume or
/// overwrite, and leaves no empty directory behind a failure.
fn run_into(spec: &TrainSpec, make_plan: impl FnOnce() -> Result<RunPlan, AgentError> + Send) -> Result<Summary, AgentError> {
    let held = run_files(&spec.out);
    if !held.is_empty() && !spec.resume {
        if !spec.overwrite {
            return Err(AgentError::Config(format!(
                "{} already holds a run ({}): pass --resume (Python: resume=True) to continue it, or --overwrite \
                 (overwrite=True) to replace it; nothing was changed",
                spec.out.display(),
                held.iter().map(|p| p.file_name().unwrap_or_default().to_string_lossy()).collect::<Vec<_>>().join(", ")
            )));
        }
        for path in &held {
            let removed = if path.is_dir() { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) };
            removed.map_err(|e| AgentError::io(path, e))?;
        }
    }
    let created = !spec.out.exists();
    std::fs::create_dir_all(&spec.out).map_err(|e| AgentError::io(&spec.out, e))?;
    // The run executes on a thread of rayon's pool, so the learner's two-thread splits are local
    // joins: called from outside the pool, every join would go through rayon's global injector
    // queue, which allocates a block every 63 jobs and wakes a sleeping worker each time.
    let result = on_pool(|| execute(&make_plan()?, spec));
    if result.is_err() && created {
        remove_if_empty(&spec.out);
    }
    result
}

/// The run `spec` asks for, checked and planned, without training: SAC's one phase or HASAC's
/// curriculum. Everything `train` refuses before its first step it refuses here (a study checks
/// each of its runs with it before it starts any).
pub fn plan(spec: &TrainSpec) -> Result<RunPlan, AgentError> {
    spec.validate()?;
    match spec.agent {
        Algorithm::Sac => RunPlan::single(spec),
        Algorithm::Hasac => curriculum(spec),
    }
}

/// The run files present in `dir`.
fn run_files(dir: &Path) -> Vec<std::path::PathBuf> {
    RUN_FILES.iter().map(|f| dir.join(f)).filter(|p| p.exists()).collect()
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

/// Runs `f` on a thread of rayon's global pool (the caller waits), or in place if already on one.
pub fn on_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        let mut out = None;
        rayon::scope(|_| out = Some(f()));
        out.expect("the scope ran its closure")
    }
}
