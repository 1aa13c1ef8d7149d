//! The Rust agents: configs, training, curve metrics, loaded policies.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use rapierworld_env::panic_to_error;
use rapierworld_env::{EnvConfig, Module, ModuleVersion, PhysicsConfig, Task, ACT_DIM, OBS_DIM};

use crate::convert::{parse, read_f32};
use crate::errors::{env_err, guarded, InvalidArgument, PhysicsDiverged};

/// A value as JSON for Python (the configs, summaries and evaluations the agents crate defines).
pub(crate) fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

pub(crate) fn agent_err(e: rapierworld_agents::AgentError) -> PyErr {
    use rapierworld_agents::AgentError as A;
    match e {
        A::Env(e) => env_err(e),
        A::Config(m) => InvalidArgument::new_err(format!("invalid agent configuration: {m}")),
        A::InvalidInput(m) => InvalidArgument::new_err(m),
        A::Checkpoint { .. } => InvalidArgument::new_err(e.to_string()),
        A::Io { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        A::NonFinite { .. } => PhysicsDiverged::new_err(e.to_string()),
    }
}

/// The SAC configuration of a preset ("sb3" or "paper"), as JSON.
#[pyfunction]
pub(crate) fn sac_config_json(preset: &str) -> PyResult<String> {
    guarded(|| to_json(&rapierworld_agents::SacConfig::preset(preset).map_err(agent_err)?.to_json_every_field()))
}

/// stable-baselines3's `ent_coef` text (`auto`, `auto_<init>`, a number) as (learned, initial or fixed value), read
/// as the CLI's `--ent-coef` reads it.
#[pyfunction]
pub(crate) fn parse_ent_coef(text: &str) -> PyResult<(bool, f64)> {
    guarded(|| rapierworld_agents::SacConfig::parse_ent_coef(text).map_err(|m| InvalidArgument::new_err(format!("ent_coef {m}"))))
}

/// HASAC's default curriculum configuration, as JSON.
#[pyfunction]
pub(crate) fn hasac_config_json() -> PyResult<String> {
    to_json(&rapierworld_agents::HasacConfig::default())
}

/// The metrics of one learning curve (`steps` non-decreasing, `values` as many), as JSON: initial,
/// asymptotic, auc_mean, area, and with a `threshold` (a success curve) time_to_threshold (the
/// agents crate's metrics.rs, the one implementation; the comparison builds its metrics on it).
#[pyfunction]
#[pyo3(signature = (steps, values, threshold=None))]
pub(crate) fn curve_metrics_json(steps: Vec<u64>, values: Vec<f64>, threshold: Option<f64>) -> PyResult<String> {
    guarded(|| {
        if steps.len() != values.len() {
            return Err(InvalidArgument::new_err(format!("{} steps but {} values", steps.len(), values.len())));
        }
        if let Some(i) = steps.windows(2).position(|w| w[1] < w[0]) {
            return Err(InvalidArgument::new_err(format!("steps must not decrease: {} then {}", steps[i], steps[i + 1])));
        }
        let points: Vec<rapierworld_agents::Point> = steps.into_iter().zip(values).collect();
        match threshold {
            Some(t) => to_json(&rapierworld_agents::SuccessMetrics::of(&points, t)),
            None => to_json(&rapierworld_agents::CurveMetrics::of(&points)),
        }
    })
}

/// The policy whose evaluations are HASAC's curve in `phase` ("task", "module:reach", ...), with or
/// without hyper-actors (docs/reference/compare.md).
#[pyfunction]
pub(crate) fn curve_policy(phase: &str, hyper_actors: bool) -> PyResult<&'static str> {
    guarded(|| {
        let phase: rapierworld_agents::Phase = phase.parse().map_err(agent_err)?;
        Ok(rapierworld_agents::curve_policy(phase, hyper_actors).name())
    })
}

/// The calling thread's core's fp32 peak, measured for about `seconds` (the roofline of
/// `make bench-train`): (GFLOP/s, the instructions it was measured with).
#[pyfunction]
#[pyo3(signature = (seconds=0.5))]
pub(crate) fn fp32_peak(py: Python<'_>, seconds: f64) -> PyResult<(f64, &'static str)> {
    guarded(|| {
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= 60.0) {
            return Err(InvalidArgument::new_err(format!("seconds must be in (0, 60], got {seconds}")));
        }
        let peak = py.detach(|| rapierworld_agents::fp32_peak(seconds));
        Ok((peak.gflops, peak.isa))
    })
}

/// Floating-point operations of one SAC gradient step with hidden widths `net_arch` on a batch of
/// `batch` rows, for observations of `obs_dim` and actions of `act_dim` components (RapierWorld's
/// by default): the matrix products, 2 per multiply-add.
#[pyfunction]
#[pyo3(signature = (net_arch, batch, obs_dim=OBS_DIM, act_dim=ACT_DIM))]
pub(crate) fn sac_step_flops(net_arch: Vec<usize>, batch: usize, obs_dim: usize, act_dim: usize) -> PyResult<f64> {
    guarded(|| {
        if net_arch.is_empty() || net_arch.contains(&0) || batch == 0 || obs_dim == 0 || act_dim == 0 {
            return Err(InvalidArgument::new_err(format!(
                "net_arch needs at least one positive width, batch, obs_dim and act_dim positive values \
                 (got {net_arch:?}, {batch}, {obs_dim}, {act_dim})"
            )));
        }
        Ok(rapierworld_agents::sac_step_flops(rapierworld_agents::Dims { obs: obs_dim, act: act_dim }, &net_arch, batch))
    })
}

/// Checks a JSON `TrainSpec` as `train_json` would before its first step (config, budgets on the
/// evaluation grid, names), without training; raises what `train_json` would raise.
#[pyfunction]
pub(crate) fn check_train_json(spec: &str) -> PyResult<()> {
    guarded(|| {
        let spec: rapierworld_agents::TrainSpec =
            serde_json::from_str(spec).map_err(|e| InvalidArgument::new_err(format!("invalid training spec: {e}")))?;
        rapierworld_agents::plan(&spec).map(|_| ()).map_err(agent_err)
    })
}

/// Trains an agent from a JSON `TrainSpec` (see `rapierworld.agents.train`), with the GIL released.
/// Returns summary.json's content.
#[pyfunction]
pub(crate) fn train_json(py: Python<'_>, spec: &str) -> PyResult<String> {
    guarded(|| {
        let spec: rapierworld_agents::TrainSpec =
            serde_json::from_str(spec).map_err(|e| InvalidArgument::new_err(format!("invalid training spec: {e}")))?;
        let summary = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| rapierworld_agents::train(&spec))))
            .map_err(|p| env_err(panic_to_error(p)))?
            .map_err(agent_err)?;
        to_json(&summary)
    })
}

/// A trained policy loaded from a checkpoint.
#[pyclass(module = "rapierworld._native", name = "Policy")]
pub(crate) struct PyPolicy {
    policy: std::sync::Mutex<Box<dyn rapierworld_agents::Policy>>,
    header: String,
    /// The physics the networks trained on (their header's finger model): `evaluate_json`'s env.
    physics: PhysicsConfig,
    /// The module version of `evaluate_json`'s module envs (the header's: `Header::module_version`).
    module_version: ModuleVersion,
    obs: Vec<f32>,
}

#[pymethods]
impl PyPolicy {
    #[new]
    #[pyo3(signature = (path, seed=0))]
    fn new(path: std::path::PathBuf, seed: u64) -> PyResult<Self> {
        guarded(|| {
            let (policy, header) = rapierworld_agents::load_policy(&path, seed).map_err(agent_err)?;
            let physics = PhysicsConfig::with_fingers(header.finger_model().map_err(agent_err)?);
            let module_version = header.module_version().map_err(agent_err)?;
            let header = to_json(&header)?;
            let obs = Vec::with_capacity(policy.dims().obs);
            Ok(Self { policy: std::sync::Mutex::new(policy), header, physics, module_version, obs })
        })
    }

    /// The checkpoint's JSON header.
    #[getter]
    fn header_json(&self) -> &str {
        &self.header
    }

    /// The action in [-1, 1] per component for one observation (39 floats for RapierWorld's tasks; the
    /// header's `dims` otherwise): tanh(μ) if deterministic, else a sample.
    #[pyo3(signature = (obs, deterministic=true))]
    fn act<'py>(&mut self, py: Python<'py>, obs: &Bound<'py, PyAny>, deterministic: bool) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guarded(|| {
            let mut p = self.policy.lock().unwrap_or_else(|e| e.into_inner());
            read_f32(obs, &[p.dims().obs], "obs", &mut self.obs)?;
            let action = rapierworld_agents::act_checked(p.as_mut(), &self.obs, deterministic).map_err(agent_err)?;
            Ok(PyArray1::from_slice(py, &action))
        })
    }

    /// Deterministic evaluation on a task (module None = the whole task); returns JSON.
    #[pyo3(signature = (task, module=None, episodes=10))]
    fn evaluate_json(&mut self, py: Python<'_>, task: &str, module: Option<&str>, episodes: usize) -> PyResult<String> {
        guarded(|| {
            // the env as training evaluates on it: EnvConfig's defaults (Meta-World's reward and horizon) on the
            // physics (and module definition) the networks trained on
            let module = module.map(parse::<Module>).transpose()?;
            let config = EnvConfig::for_task(parse::<Task>(task)?)
                .module(module)
                .module_version(self.module_version)
                .physics(self.physics);
            let mut env = config.build().map_err(env_err)?;
            let policy = &self.policy;
            let r = py
                .detach(|| {
                    let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
                    rapierworld_agents::evaluate(&mut env, p.as_mut(), episodes, rapierworld_agents::EVAL_SEED)
                })
                .map_err(agent_err)?;
            to_json(&r)
        })
    }
}
