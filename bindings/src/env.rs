//! One environment (`rapierworld._native.Env`), wrapped by `rapierworld.RapierWorldEnv`.

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rapierworld_env::ACT_DIM;
use rapierworld_env::{Env as _, EnvConfig, FingerModel, Module, ModuleVersion, PhysicsConfig, RapierWorldEnv, RewardMode, Task};

use crate::convert::{image, info_dict, parse, read_f32, Bounds};
use crate::errors::{env_err, guarded, ResetNeeded};

/// A checked env configuration: the one argument list of `Env` and `VecEnv`. The task is positional, every setting
/// a keyword with the env crate's default (`EnvConfig::for_task`) where it is left out.
#[pyclass(module = "rapierworld._native", name = "EnvConfig", frozen)]
pub(crate) struct PyEnvConfig(pub(crate) EnvConfig);

#[pymethods]
impl PyEnvConfig {
    #[new]
    #[pyo3(signature = (task, *, module=None, reward_mode=None, terminate_on_success=None, horizon=None,
                        goal_observable=None, fingers=None, module_version=None))]
    #[allow(clippy::too_many_arguments)] // keyword arguments, one per env setting, as the Python classes take them
    pub(crate) fn new(
        task: &str,
        module: Option<&str>,
        reward_mode: Option<&str>,
        terminate_on_success: Option<bool>,
        horizon: Option<u32>,
        goal_observable: Option<bool>,
        fingers: Option<&str>,
        module_version: Option<&str>,
    ) -> PyResult<Self> {
        guarded(|| {
            let mut config = EnvConfig::for_task(parse::<Task>(task)?).module(module.map(parse::<Module>).transpose()?);
            if let Some(mode) = reward_mode {
                config = config.reward_mode(parse::<RewardMode>(mode)?);
            }
            if let Some(terminate) = terminate_on_success {
                config = config.terminate_on_success(terminate);
            }
            if let Some(horizon) = horizon {
                config = config.horizon(horizon);
            }
            if let Some(goal) = goal_observable {
                config = config.goal_observable(goal);
            }
            if let Some(fingers) = fingers {
                config = config.physics(PhysicsConfig::with_fingers(parse::<FingerModel>(fingers)?));
            }
            if let Some(version) = module_version {
                config = config.module_version(parse::<ModuleVersion>(version)?);
            }
            config.validate().map_err(env_err)?;
            Ok(Self(config))
        })
    }
}

/// One RapierWorld environment (Rust). Use `rapierworld.RapierWorldEnv` (a `gymnasium.Env`) instead.
#[pyclass(module = "rapierworld._native", name = "Env")]
pub(crate) struct PyEnv {
    env: RapierWorldEnv,
    action: Vec<f32>,
}

#[pymethods]
impl PyEnv {
    #[new]
    fn new(config: &PyEnvConfig) -> PyResult<Self> {
        guarded(|| Ok(Self { env: config.0.clone().build().map_err(env_err)?, action: Vec::with_capacity(ACT_DIM) }))
    }

    /// Starts an episode; `seed` reseeds the env's generator, None continues it. Returns the observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guarded(|| {
            let obs = self.env.reset(seed).map_err(env_err)?;
            Ok(PyArray1::from_slice(py, &obs))
        })
    }

    /// One env step: (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        guarded(|| {
            read_f32(action, &[ACT_DIM], "action", &mut self.action)?;
            // the env crate catches a panic and ends the episode (its state is not trusted)
            let step = self.env.step_guarded(&self.action).map_err(env_err)?;
            Ok((PyArray1::from_slice(py, &step.obs), step.reward, step.terminated, step.truncated, info_dict(py, &step.info)?))
        })
    }

    /// (low, high) of the observation space, float32 arrays of length 39.
    fn observation_bounds<'py>(&self, py: Python<'py>) -> Bounds<'py> {
        let s = self.env.observation_space();
        (PyArray1::from_slice(py, &s.low), PyArray1::from_slice(py, &s.high))
    }

    /// An RGB image (height × width × 3, uint8) of the current state from the default camera.
    fn render<'py>(&self, py: Python<'py>, width: usize, height: usize) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        guarded(|| {
            if self.env.scene().is_none() {
                return Err(ResetNeeded::new_err("render() called before reset(): nothing to draw yet"));
            }
            let img = py.detach(|| self.env.render(width, height)).map_err(env_err)?;
            image(py, img)
        })
    }

    /// Fixes the task vector used by later resets (None: sample one per reset).
    #[pyo3(signature = (vector))]
    fn set_task_vector(&mut self, vector: Option<[f64; 3]>) -> PyResult<()> {
        guarded(|| self.env.set_task_vector(vector).map_err(env_err))
    }

    /// The current episode's task vector (None before the first reset).
    #[getter]
    fn task_vector(&self) -> Option<[f64; 3]> {
        self.env.task_vector()
    }

    /// The current episode's target position (None before the first reset).
    #[getter]
    fn target(&self) -> Option<[f64; 3]> {
        self.env.target()
    }

    /// Sets the episode length (env steps before truncation), for the episodes that follow.
    fn set_horizon(&mut self, horizon: u32) -> PyResult<()> {
        guarded(|| self.env.set_horizon(horizon).map_err(env_err))
    }

    /// Env steps taken in the current episode.
    #[getter]
    fn elapsed_steps(&self) -> u32 {
        self.env.elapsed_steps()
    }

    #[getter]
    fn horizon(&self) -> u32 {
        self.env.horizon()
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.env.config().task.name()
    }

    #[getter]
    fn module(&self) -> Option<&'static str> {
        self.env.config().module.map(Module::name)
    }

    /// The finger model's name (one of `FingerModel::ALL`'s: "kinematic", "contact-driven", "compliant",
    /// "kinematic-claws", "compliant-claws").
    #[getter]
    fn fingers(&self) -> &'static str {
        self.env.config().physics.fingers.name()
    }

    /// The module version's name ("v1", "v2" or "v3"; only module envs differ between them).
    #[getter]
    fn module_version(&self) -> &'static str {
        self.env.config().module_version.name()
    }
}
