//! The vector environment (`rapierworld._native.VecEnv`), wrapped by `rapierworld.vector.RapierWorldVectorEnv`.

use numpy::{PyArray1, PyArrayDyn};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rapierworld_env::{Env as _, EnvConfig, EnvError, Module, VecEnv, ACT_DIM, OBS_DIM};

use crate::convert::{f32_rows, image, info_fields, read_f32, Bounds};
use crate::env::PyEnvConfig;
use crate::errors::{env_err, guarded};

/// N RapierWorld environments stepped on Rust threads with the GIL released.
/// Use `rapierworld.RapierWorldVectorEnv` (a `gymnasium.vector.VectorEnv`) instead.
#[pyclass(module = "rapierworld._native", name = "VecEnv")]
pub(crate) struct PyVecEnv {
    venv: VecEnv,
    config: EnvConfig,
    actions: Vec<f32>,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (config, num_envs, num_threads=0))]
    fn new(config: &PyEnvConfig, num_envs: usize, num_threads: usize) -> PyResult<Self> {
        guarded(|| {
            let config = config.0.clone();
            let venv = VecEnv::new(config.clone(), num_envs, num_threads).map_err(env_err)?;
            Ok(Self { venv, config, actions: Vec::with_capacity(num_envs * ACT_DIM) })
        })
    }

    /// (low, high) of one sub-env's observation space, float32 arrays of length 39 (from sub-env 0:
    /// every sub-env has the same configuration).
    fn observation_bounds<'py>(&mut self, py: Python<'py>) -> PyResult<Bounds<'py>> {
        guarded(|| {
            let s = self.venv.with_env(0, |e| e.observation_space().clone()).map_err(env_err)?;
            Ok((PyArray1::from_slice(py, &s.low), PyArray1::from_slice(py, &s.high)))
        })
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.config.task.name()
    }

    #[getter]
    fn module(&self) -> Option<&'static str> {
        self.config.module.map(Module::name)
    }

    /// The finger model's name (one of `FingerModel::ALL`'s).
    #[getter]
    fn fingers(&self) -> &'static str {
        self.config.physics.fingers.name()
    }

    /// The module version's name ("v1", "v2" or "v3").
    #[getter]
    fn module_version(&self) -> &'static str {
        self.config.module_version.name()
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.venv.num_envs()
    }

    #[getter]
    fn num_threads(&self) -> usize {
        self.venv.num_threads()
    }

    /// Resets sub-env i with `seeds[i]` (None continues its generator). Returns obs (N × 39).
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<Option<u64>>) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        guarded(|| {
            let venv = &mut self.venv;
            let obs = py.detach(|| venv.reset_each(&seeds).map(|o| o.to_vec())).map_err(env_err)?;
            f32_rows(py, &obs, OBS_DIM)
        })
    }

    /// One step of every sub-env with next-step autoreset: (obs N×39, rewards, terminated,
    /// truncated, info values, reset). `info values` maps each info key to an array over the
    /// sub-envs (`active_module` to their module names); `reset[i]` says sub-env i was being reset
    /// this step, so its values mean nothing. The Gymnasium info dict with its `_key` masks is built
    /// from these in Python (`rapierworld.vector`).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArrayDyn<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
        Bound<'py, PyArray1<bool>>,
    )> {
        guarded(|| {
            let n = self.venv.num_envs();
            read_f32(actions, &[n, ACT_DIM], "actions", &mut self.actions)?;
            let (venv, actions) = (&mut self.venv, &self.actions);
            py.detach(|| venv.step(actions).map(|_| ())).map_err(env_err)?;
            let out = self.venv.last_step();
            let values = PyDict::new(py);
            let keys = info_fields(py, &out.infos[0]).map(|(k, _)| k.clone());
            for (j, key) in keys.iter().enumerate() {
                values.set_item(key, PyArray1::from_iter(py, out.infos.iter().map(|i| info_fields(py, i)[j].1)))?;
            }
            let modules: Vec<&str> = out.infos.iter().map(|i| i.active_module.name()).collect();
            values.set_item(intern!(py, "active_module"), modules)?;
            Ok((
                f32_rows(py, &out.obs, OBS_DIM)?,
                PyArray1::from_slice(py, &out.rewards),
                PyArray1::from_slice(py, &out.terminated),
                PyArray1::from_slice(py, &out.truncated),
                values,
                PyArray1::from_slice(py, &out.reset),
            ))
        })
    }

    /// Renders sub-env `index` (height × width × 3, uint8).
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        guarded(|| {
            let venv = &mut self.venv;
            let img = py
                .detach(|| {
                    venv.with_env(index, |e| {
                        if e.scene().is_none() {
                            return Err(EnvError::NotReset);
                        }
                        e.render(width, height)
                    })?
                })
                .map_err(env_err)?;
            image(py, img)
        })
    }

    /// Fixes the task vector of sub-env `index` for its later resets (None: sample per reset).
    #[pyo3(signature = (index, vector))]
    fn set_task_vector(&mut self, index: usize, vector: Option<[f64; 3]>) -> PyResult<()> {
        guarded(|| self.venv.with_env(index, |e| e.set_task_vector(vector)).and_then(|r| r).map_err(env_err))
    }

    /// Env steps taken in the current episode of every sub-env.
    fn elapsed_steps(&mut self) -> Vec<u32> {
        self.venv.elapsed_steps()
    }
}
