//! Any Gymnasium env as a Rust [`Env`], so the Rust agents train on it (`rapierworld.agents.SAC`).
//!
//! The Python side (`rapierworld.external_env.BoxEnvAdapter`) flattens observations, rescales actions to the
//! env's bounds and checks every value; this side calls its `reset` and `step`, holding the GIL only
//! for those calls: training runs with the GIL released (`train_external_json`), and each env step
//! takes it back for as long as the Python env steps.
//!
//! A Python exception raised by the env is kept (the run's [`Failure`]) and raised to the caller of
//! `learn` as it was, after the run stopped; the Rust side sees an `EnvError::External` naming it.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use rapierworld_agents::{ActionBounds, AgentError, Dims, EnvSource, Envs, Purpose, TrainSpec};
use rapierworld_env::{panic_to_error, BoxSpace, Env, EnvError, Module, Obs, Step, StepInfo};

use crate::agents::{agent_err, to_json};
use crate::errors::{env_err, guarded, InvalidArgument};

/// The first Python exception an env of a run raised, kept for the caller.
type Failure = Arc<Mutex<Option<PyErr>>>;

/// One Python `BoxEnvAdapter` as an [`Env`].
struct PyBoxEnv {
    adapter: Py<PyAny>,
    observation_space: BoxSpace,
    action_space: BoxSpace,
    horizon: u32,
    failure: Failure,
}

impl PyBoxEnv {
    fn new(py: Python<'_>, adapter: &Py<PyAny>, failure: Failure) -> PyResult<Self> {
        let a = adapter.bind(py);
        let (low, high): (Vec<f32>, Vec<f32>) = (a.getattr("obs_low")?.extract()?, a.getattr("obs_high")?.extract()?);
        let act_dim: usize = a.getattr("act_dim")?.extract()?;
        Ok(Self {
            adapter: adapter.clone_ref(py),
            observation_space: BoxSpace { low, high },
            // the agent acts in [-1, 1]; the adapter rescales to the env's bounds
            action_space: BoxSpace { low: vec![-1.0; act_dim], high: vec![1.0; act_dim] },
            horizon: a.getattr("horizon")?.extract()?,
            failure,
        })
    }

    /// The env's exception as an `EnvError` for the run; the exception itself is kept for the caller.
    fn failed(&self, py: Python<'_>, e: PyErr) -> EnvError {
        let what = e.value(py).repr().map(|r| r.to_string()).unwrap_or_else(|_| e.to_string());
        let mut slot = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
        EnvError::External(format!("it raised {what}"))
    }
}

impl Env for PyBoxEnv {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        Python::attach(|py| {
            let r = self.adapter.bind(py).call_method1("reset", (seed,));
            let obs = r.and_then(|o| Ok(o.extract::<PyReadonlyArray1<'_, f32>>()?.as_slice()?.to_vec()));
            obs.map_err(|e| self.failed(py, e))
        })
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        Python::attach(|py| {
            let a = PyArray1::from_slice(py, action);
            let out = self.adapter.bind(py).call_method1("step", (a,)).and_then(|r| {
                let (obs, reward, terminated, truncated, success): (PyReadonlyArray1<'_, f32>, f64, bool, bool, f64) =
                    r.extract()?;
                Ok((obs.as_slice()?.to_vec(), reward, terminated, truncated, success))
            });
            let (obs, reward, terminated, truncated, success) = out.map_err(|e| self.failed(py, e))?;
            let info = StepInfo { success, task_success: success, unscaled_reward: reward, ..StepInfo::BLANK };
            Ok(Step { obs, reward, terminated, truncated, info })
        })
    }

    fn horizon(&self) -> u32 {
        self.horizon
    }
}

/// A run's envs: the training env and the evaluation env (two adapters), for the one phase of a SAC run.
struct PySource {
    train: Py<PyAny>,
    eval: Py<PyAny>,
    failure: Failure,
    /// The env's action bounds where they are not [-1, 1] (the adapter rescales to them).
    bounds: Option<ActionBounds>,
}

impl EnvSource for PySource {
    fn build(&self, _task: &str, module: Option<Module>, purpose: Purpose) -> Result<Box<dyn Env>, AgentError> {
        if module.is_some() {
            return Err(AgentError::Config("an external env has no modules".into()));
        }
        let adapter = match purpose {
            Purpose::Train => &self.train,
            Purpose::Evaluate => &self.eval,
        };
        Python::attach(|py| PyBoxEnv::new(py, adapter, self.failure.clone()).map(|e| Box::new(e) as Box<dyn Env>))
            .map_err(|e| AgentError::Config(format!("the env adapter is unusable: {e}")))
    }

    fn action_bounds(&self) -> Option<ActionBounds> {
        self.bounds.clone()
    }
}

/// Trains SAC from a JSON `TrainSpec` on a Gymnasium env (`train_env`, evaluated on `eval_env`: two
/// `BoxEnvAdapter`s), with the GIL released except while an env steps. Returns summary.json's content.
/// An exception the env raised is raised as it was; the run's last checkpoint is intact and resumable.
#[pyfunction]
pub(crate) fn train_external_json(py: Python<'_>, spec: &str, train_env: Py<PyAny>, eval_env: Py<PyAny>) -> PyResult<String> {
    guarded(|| {
        let spec: TrainSpec =
            serde_json::from_str(spec).map_err(|e| InvalidArgument::new_err(format!("invalid training spec: {e}")))?;
        let t = train_env.bind(py);
        let dims = Dims { obs: t.getattr("obs_dim")?.extract()?, act: t.getattr("act_dim")?.extract()? };
        let name: String = t.getattr("name")?.extract()?;
        let (low, high): (Vec<f64>, Vec<f64>) = (t.getattr("action_low")?.extract()?, t.getattr("action_high")?.extract()?);
        let unit = low.iter().all(|l| *l == -1.0) && high.iter().all(|h| *h == 1.0);
        let bounds = (!unit).then_some(ActionBounds { low, high });
        let failure: Failure = Arc::default();
        let source = PySource { train: train_env, eval: eval_env, failure: failure.clone(), bounds };
        let envs = Envs::external(&name, Arc::new(source));
        let result = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| rapierworld_agents::train_on(&spec, envs, dims))))
            .map_err(|p| env_err(panic_to_error(p)))?;
        if let Some(e) = failure.lock().unwrap_or_else(|p| p.into_inner()).take() {
            return Err(e); // the env's own exception, as it was raised
        }
        to_json(&result.map_err(agent_err)?)
    })
}
