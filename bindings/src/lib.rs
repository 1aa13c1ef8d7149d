//! `rapierworld._native`: the pyo3 layer between the Rust environments and the Python package.
//!
//! Only conversion lives here (numpy arrays in and out, errors to exceptions, the GIL released
//! around batched work). The dynamics, rewards, task vectors and scripted controllers are the
//! `rapierworld-env` crate's; the Gymnasium classes are in `python/rapierworld/`.
//!
//! Every entry point runs inside `guarded`, so a Rust panic (a bug) surfaces as the package's
//! `InternalError` (a `RuntimeError`), never as pyo3's `PanicException`.

mod agents;
mod convert;
mod env;
mod errors;
mod external;
mod functions;
mod vec_env;

use pyo3::prelude::*;

use rapierworld_env::{
    FingerModel, Module, ModuleVersion, RewardMode, Task, ACT_DIM, ENV_DT, MAX_EPISODE_STEPS, MT1_TASKS, OBS_DIM,
};

use agents::{
    check_train_json, curve_metrics_json, curve_policy, fp32_peak, hasac_config_json, parse_ent_coef, sac_config_json,
    sac_step_flops, train_json, PyPolicy,
};
use env::{PyEnv, PyEnvConfig};
use errors::{_hold_gil_for_test, _panic_for_test};
use external::train_external_json;
use functions::{mt1_task_vectors_for, reach_point, rollout, scripted_action};
use vec_env::PyVecEnv;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("ACT_DIM", ACT_DIM)?;
    // the names come from the Rust enums: one source of truth
    m.add("TASKS", Task::ALL.map(Task::name))?;
    m.add("MODULES", Module::ALL.map(Module::name))?;
    m.add("REWARD_MODES", RewardMode::ALL.map(RewardMode::name))?;
    m.add("FINGER_MODELS", FingerModel::ALL.map(FingerModel::name))?;
    m.add("DEFAULT_FINGERS", FingerModel::default().name())?;
    m.add("MODULE_VERSIONS", ModuleVersion::ALL.map(ModuleVersion::name))?;
    m.add("DEFAULT_MODULE_VERSION", ModuleVersion::default().name())?;
    // the episode's length and step time (the render rate is 1 / ENV_DT), MT1's task vectors per task
    m.add("MAX_EPISODE_STEPS", MAX_EPISODE_STEPS)?;
    m.add("ENV_DT", ENV_DT)?;
    m.add("MT1_TASKS", MT1_TASKS)?;
    // training's defaults, metrics.csv's columns, the evaluation seeds and HASAC's task sequence: from the agents crate
    let defaults = pyo3::types::PyDict::new(m.py());
    defaults.set_item("eval_every", rapierworld_agents::TrainSpec::EVAL_EVERY)?;
    defaults.set_item("eval_episodes", rapierworld_agents::TrainSpec::EVAL_EPISODES)?;
    defaults.set_item("checkpoint_every", rapierworld_agents::TrainSpec::CHECKPOINT_EVERY)?;
    defaults.set_item("success_threshold", rapierworld_agents::TrainSpec::SUCCESS_THRESHOLD)?;
    m.add("TRAIN_DEFAULTS", defaults)?;
    m.add("CSV_HEADER", rapierworld_agents::CSV_HEADER)?;
    m.add("EVAL_SEED", rapierworld_agents::EVAL_SEED)?;
    m.add("HASAC_TASKS", rapierworld_agents::HasacConfig::default().tasks)?;
    // the names of a run's files (agents/src/run/files.rs), by what each holds
    use rapierworld_agents::files;
    let run_files = pyo3::types::PyDict::new(m.py());
    for (what, name) in [
        ("metrics", files::METRICS),
        ("config", files::CONFIG),
        ("summary", files::SUMMARY),
        ("evaluations", files::EVALUATIONS),
        ("checkpoint", files::SAC_CHECKPOINT),
        ("policy", files::SAC_POLICY),
        ("hasac_dir", files::HASAC_DIR),
        ("hasac_progress", files::HASAC_PROGRESS),
    ] {
        run_files.set_item(what, name)?;
    }
    m.add("RUN_FILES", run_files)?;
    // the code this module is built from (build.rs): every run.json records it
    m.add("BUILD_COMMIT", env!("RAPIERWORLD_BUILD_COMMIT"))?;
    m.add("BUILD_DIRTY", env!("RAPIERWORLD_BUILD_DIRTY"))?;
    m.add_class::<PyEnvConfig>()?;
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(mt1_task_vectors_for, m)?)?;
    m.add_function(wrap_pyfunction!(scripted_action, m)?)?;
    m.add_function(wrap_pyfunction!(reach_point, m)?)?;
    m.add_function(wrap_pyfunction!(rollout, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(_hold_gil_for_test, m)?)?;
    m.add_class::<PyPolicy>()?;
    m.add_function(wrap_pyfunction!(sac_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(parse_ent_coef, m)?)?;
    m.add_function(wrap_pyfunction!(hasac_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(train_json, m)?)?;
    m.add_function(wrap_pyfunction!(train_external_json, m)?)?;
    m.add_function(wrap_pyfunction!(curve_metrics_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_train_json, m)?)?;
    m.add_function(wrap_pyfunction!(curve_policy, m)?)?;
    m.add_function(wrap_pyfunction!(fp32_peak, m)?)?;
    m.add_function(wrap_pyfunction!(sac_step_flops, m)?)?;
    Ok(())
}
