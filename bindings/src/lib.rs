//! `rapierworld._native`: the pyo3 layer between the Rust environments and the Python package.
//!
//! Only conversion lives here (numpy arrays in and out, errors to exceptions, the GIL released
//! around batched work). The dynamics, rewards, task vectors and scripted controllers are the
//! `rapierworld-env` crate's; the Gymnasium classes are in `python/rapierworld/`.
//!
//! Every entry point runs inside `guarded`, so a Rust panic (a bug) surfaces as the package's
//! `InternalError` (a `RuntimeError`), never as pyo3's `PanicException`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;
use pyo3::{intern, IntoPyObjectExt};

use rapierworld_env::mt1_task_vectors;
use rapierworld_env::panic_to_error;
use rapierworld_env::{
    scripted_policy, Env as _, EnvConfig, EnvError, Module, RapierWorldEnv, RewardMode, StepInfo, Task, VecEnv, ACT_DIM, OBS_DIM,
};

// ---------------------------------------------------------------------------------------------
// Errors

// The exception classes are `rapierworld.errors`'s (they subclass Gymnasium's error types and the
// fitting builtin, which a class made in Rust cannot): pyo3 imports them by name on first use.
pyo3::import_exception!(rapierworld.errors, InvalidAction);
pyo3::import_exception!(rapierworld.errors, InvalidArgument);
pyo3::import_exception!(rapierworld.errors, ResetNeeded);
pyo3::import_exception!(rapierworld.errors, EpisodeOver);
pyo3::import_exception!(rapierworld.errors, PhysicsDiverged);
pyo3::import_exception!(rapierworld.errors, InternalError);

fn env_err(e: EnvError) -> PyErr {
    let msg = e.to_string();
    match e {
        EnvError::ActionLength { .. } | EnvError::NonFiniteAction { .. } => InvalidAction::new_err(msg),
        EnvError::NotReset => ResetNeeded::new_err(msg),
        EnvError::EpisodeOver { .. } => EpisodeOver::new_err(msg),
        EnvError::PhysicsDiverged { .. } => PhysicsDiverged::new_err(msg),
        EnvError::Internal(_) => InternalError::new_err(msg),
        EnvError::UnknownTask(_)
        | EnvError::UnknownModule(_)
        | EnvError::UnknownRewardMode(_)
        | EnvError::InvalidConfig(_)
        | EnvError::InvalidTaskVector { .. } => InvalidArgument::new_err(msg),
    }
}

/// Runs `f`, turning a panic into `InternalError` (the default hook still prints it to stderr).
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(env_err(panic_to_error(payload))),
    }
}

/// Raises a Rust panic inside the guard; the tests check that Python sees `InternalError`.
#[pyfunction]
fn _panic_for_test() -> PyResult<()> {
    guarded(|| panic!("deliberate panic from _panic_for_test"))
}

/// Spins for `seconds` while holding the GIL: the negative control of the tests that check that
/// long calls release it (their measurement must fail on this call).
#[pyfunction]
fn _hold_gil_for_test(seconds: f64) -> PyResult<()> {
    guarded(|| {
        let t = std::time::Instant::now();
        while t.elapsed().as_secs_f64() < seconds {
            std::hint::spin_loop();
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------
// Conversions

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// Copies `obj` (a float32 numpy array on the fast path; any array-like otherwise) into `out`,
/// checking that its shape is exactly `shape`.
fn read_f32(obj: &Bound<'_, PyAny>, shape: &[usize], what: &str, out: &mut Vec<f32>) -> PyResult<()> {
    let py = obj.py();
    let array: PyReadonlyArrayDyn<'_, f32> = match obj.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        Ok(a) => a,
        Err(_) => {
            let asarray = ASARRAY
                .get_or_try_init(py, || -> PyResult<Py<PyAny>> { Ok(py.import("numpy")?.getattr("asarray")?.unbind()) })?;
            let converted = asarray
                .bind(py)
                .call((obj, intern!(py, "float32")), None)
                .map_err(|e| InvalidAction::new_err(format!("{what} must be an array of numbers: {e}")))?;
            converted.cast_into::<PyArrayDyn<f32>>()?.readonly()
        }
    };
    if array.shape() != shape {
        return Err(InvalidAction::new_err(format!("{what} must have shape {shape:?}, got shape {:?}", array.shape())));
    }
    out.clear();
    match array.as_slice() {
        Ok(s) => out.extend_from_slice(s),
        Err(_) => out.extend(array.as_array().iter().copied()),
    }
    Ok(())
}

fn parse<T: std::str::FromStr<Err = EnvError>>(s: &str) -> PyResult<T> {
    s.parse::<T>().map_err(env_err)
}

fn make_config(
    task: &str,
    module: Option<&str>,
    reward_mode: &str,
    terminate_on_success: bool,
    horizon: u32,
    goal_observable: bool,
) -> PyResult<EnvConfig> {
    let module = module.map(parse::<Module>).transpose()?;
    let config = EnvConfig::for_task(parse::<Task>(task)?)
        .module(module)
        .reward_mode(parse::<RewardMode>(reward_mode)?)
        .terminate_on_success(terminate_on_success)
        .horizon(horizon)
        .goal_observable(goal_observable);
    config.validate().map_err(env_err)?;
    Ok(config)
}

/// Meta-World's info fields and the module fields, as Python floats (and the active module's name).
fn info_dict<'py>(py: Python<'py>, i: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (key, value) in info_fields(py, i) {
        d.set_item(key, value)?;
    }
    d.set_item(intern!(py, "active_module"), i.active_module.name())?;
    Ok(d)
}

/// The float fields of the info dict, in a fixed order.
fn info_fields<'py>(py: Python<'py>, i: &StepInfo) -> [(&'py Bound<'py, pyo3::types::PyString>, f64); 11] {
    [
        (intern!(py, "success"), i.success),
        (intern!(py, "near_object"), i.near_object),
        (intern!(py, "grasp_success"), i.grasp_success),
        (intern!(py, "grasp_reward"), i.grasp_reward),
        (intern!(py, "in_place_reward"), i.in_place_reward),
        (intern!(py, "obj_to_target"), i.obj_to_target),
        (intern!(py, "unscaled_reward"), i.unscaled_reward),
        (intern!(py, "task_success"), i.task_success),
        (intern!(py, "reach_reward"), i.reach_reward),
        (intern!(py, "pull_reward"), i.pull_reward),
        (intern!(py, "reach_success"), i.reach_success),
    ]
}

fn image<'py>(py: Python<'py>, img: rapierworld_env::Image) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
    let (h, w) = (img.height, img.width);
    PyArray1::from_vec(py, img.rgb).reshape(vec![h, w, 3])
}

fn f32_rows<'py>(py: Python<'py>, data: &[f32], cols: usize) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    PyArray1::from_slice(py, data).reshape(vec![data.len() / cols, cols])
}

/// (low, high) of an observation space.
type Bounds<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);

// ---------------------------------------------------------------------------------------------
// Single environment

/// One RapierWorld environment (Rust). Use `rapierworld.RapierWorldEnv` (a `gymnasium.Env`) instead.
#[pyclass(module = "rapierworld._native", name = "Env")]
struct PyEnv {
    env: RapierWorldEnv,
    action: Vec<f32>,
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (task, module=None, reward_mode="metaworld", terminate_on_success=false, horizon=500, goal_observable=true))]
    fn new(
        task: &str,
        module: Option<&str>,
        reward_mode: &str,
        terminate_on_success: bool,
        horizon: u32,
        goal_observable: bool,
    ) -> PyResult<Self> {
        guarded(|| {
            let config = make_config(task, module, reward_mode, terminate_on_success, horizon, goal_observable)?;
            Ok(Self { env: config.build().map_err(env_err)?, action: Vec::with_capacity(ACT_DIM) })
        })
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
}

// ---------------------------------------------------------------------------------------------
// Vector environment

/// N RapierWorld environments stepped on Rust threads with the GIL released.
/// Use `rapierworld.RapierWorldVectorEnv` (a `gymnasium.vector.VectorEnv`) instead.
#[pyclass(module = "rapierworld._native", name = "VecEnv")]
struct PyVecEnv {
    venv: VecEnv,
    config: EnvConfig,
    actions: Vec<f32>,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (num_envs, task, module=None, reward_mode="metaworld", terminate_on_success=false, horizon=500, goal_observable=true, num_threads=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        task: &str,
        module: Option<&str>,
        reward_mode: &str,
        terminate_on_success: bool,
        horizon: u32,
        goal_observable: bool,
        num_threads: usize,
    ) -> PyResult<Self> {
        guarded(|| {
            let config = make_config(task, module, reward_mode, terminate_on_success, horizon, goal_observable)?;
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

    /// One step of every sub-env with next-step autoreset:
    /// (obs N×39, rewards, terminated, truncated, infos, reset mask). `infos` follows Gymnasium's
    /// vector convention: each key maps to an array, with a boolean `_key` array telling which
    /// sub-envs have the key (the sub-envs being reset this step have none). It is empty when
    /// every sub-env was reset.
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
    )> {
        guarded(|| {
            let n = self.venv.num_envs();
            read_f32(actions, &[n, ACT_DIM], "actions", &mut self.actions)?;
            let (venv, actions) = (&mut self.venv, &self.actions);
            py.detach(|| venv.step(actions).map(|_| ())).map_err(env_err)?;
            let out = self.venv.last_step();
            let infos = PyDict::new(py);
            let mask: Vec<bool> = out.reset.iter().map(|r| !r).collect();
            if mask.iter().any(|m| *m) {
                let keys = info_fields(py, &out.infos[0]).map(|(k, _)| k.clone());
                for (j, key) in keys.iter().enumerate() {
                    let values = PyArray1::from_iter(py, out.infos.iter().map(|i| info_fields(py, i)[j].1));
                    infos.set_item(key, values)?;
                    infos.set_item(format!("_{}", key.to_str()?), PyArray1::from_slice(py, &mask))?;
                }
                let none = py.None();
                let modules: Vec<Py<PyAny>> = out
                    .infos
                    .iter()
                    .zip(&mask)
                    .map(|(i, m)| if *m { i.active_module.name().into_py_any(py) } else { Ok(none.clone_ref(py)) })
                    .collect::<PyResult<_>>()?;
                infos.set_item(intern!(py, "active_module"), PyArray1::from_vec(py, modules))?;
                infos.set_item(intern!(py, "_active_module"), PyArray1::from_slice(py, &mask))?;
            }
            Ok((
                f32_rows(py, &out.obs, OBS_DIM)?,
                PyArray1::from_slice(py, &out.rewards),
                PyArray1::from_slice(py, &out.terminated),
                PyArray1::from_slice(py, &out.truncated),
                infos,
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

// ---------------------------------------------------------------------------------------------
// Functions

/// Meta-World's 50 MT1 task vectors for `task` and constructor seed `seed` (50 × 3, float64),
/// bit-identical to `gymnasium.make("Meta-World/MT1", env_name=..., seed=seed)`.
#[pyfunction]
fn mt1_task_vectors_for<'py>(py: Python<'py>, task: &str, seed: u32) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guarded(|| {
        let v: Vec<f64> = mt1_task_vectors(parse::<Task>(task)?, seed).into_iter().flatten().collect();
        PyArray1::from_vec(py, v).reshape(vec![50, 3])
    })
}

/// The scripted controller's action for an observation (Meta-World's policy; the reach
/// controller for the "reach" module). Raw, unclipped, as Meta-World's policies return it.
#[pyfunction]
#[pyo3(signature = (task, obs, module=None))]
fn scripted_action<'py>(
    py: Python<'py>,
    task: &str,
    obs: &Bound<'py, PyAny>,
    module: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let task = parse::<Task>(task)?;
        let module = module.map(parse::<Module>).transpose()?;
        let mut o = Vec::with_capacity(OBS_DIM);
        read_f32(obs, &[OBS_DIM], "obs", &mut o)?;
        Ok(PyArray1::from_slice(py, &scripted_policy(task, module, &o)))
    })
}

/// Runs a whole action sequence (T × 4) in Rust from `reset(seed)`, with the GIL released.
/// Returns (obs (T+1) × 39, rewards T, terminated T, truncated T). For checking that the Python
/// classes reproduce the Rust trajectory, and as the no-Python-overhead speed reference.
#[pyfunction]
#[pyo3(signature = (task, seed, actions, module=None, reward_mode="metaworld", horizon=500))]
#[allow(clippy::type_complexity)]
fn rollout<'py>(
    py: Python<'py>,
    task: &str,
    seed: u64,
    actions: PyReadonlyArrayDyn<'py, f32>,
    module: Option<&str>,
    reward_mode: &str,
    horizon: u32,
) -> PyResult<(Bound<'py, PyArrayDyn<f32>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>)> {
    guarded(|| {
        let shape = actions.shape().to_vec();
        if shape.len() != 2 || shape[1] != ACT_DIM {
            return Err(InvalidAction::new_err(format!("actions must have shape (T, 4), got {shape:?}")));
        }
        let acts: Vec<f32> = actions.as_array().iter().copied().collect();
        let mut env = make_config(task, module, reward_mode, false, horizon, true)?.build().map_err(env_err)?;
        let r = py.detach(|| rapierworld_env::rollout(&mut env, seed, &acts)).map_err(env_err)?;
        Ok((
            f32_rows(py, &r.obs, OBS_DIM)?,
            PyArray1::from_vec(py, r.rewards),
            PyArray1::from_vec(py, r.terminated),
            PyArray1::from_vec(py, r.truncated),
        ))
    })
}

// ---------------------------------------------------------------------------------------------
// Agents

fn agent_err(e: rapierworld_agents::AgentError) -> PyErr {
    use rapierworld_agents::AgentError as A;
    match e {
        A::Env(e) => env_err(e),
        A::Config(m) => InvalidArgument::new_err(format!("invalid agent configuration: {m}")),
        A::Checkpoint { .. } => InvalidArgument::new_err(e.to_string()),
        A::Io { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        A::NonFinite { .. } => PhysicsDiverged::new_err(e.to_string()),
    }
}

/// The SAC configuration of a preset ("sb3" or "paper"), as JSON.
#[pyfunction]
fn sac_config_json(preset: &str) -> PyResult<String> {
    guarded(|| {
        let c = rapierworld_agents::SacConfig::preset(preset).map_err(agent_err)?;
        serde_json::to_string(&c).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })
}

/// HASAC's default curriculum configuration, as JSON.
#[pyfunction]
fn hasac_config_json() -> PyResult<String> {
    serde_json::to_string(&rapierworld_agents::HasacConfig::default()).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The metrics of one learning curve (`steps` non-decreasing, `values` as many), as JSON: initial,
/// asymptotic, auc_mean, area, and with a `threshold` (a success curve) time_to_threshold (the
/// agents crate's metrics.rs, the one implementation; the comparison builds its metrics on it).
#[pyfunction]
#[pyo3(signature = (steps, values, threshold=None))]
fn curve_metrics_json(steps: Vec<u64>, values: Vec<f64>, threshold: Option<f64>) -> PyResult<String> {
    guarded(|| {
        if steps.len() != values.len() {
            return Err(InvalidArgument::new_err(format!("{} steps but {} values", steps.len(), values.len())));
        }
        if let Some(i) = steps.windows(2).position(|w| w[1] < w[0]) {
            return Err(InvalidArgument::new_err(format!("steps must not decrease: {} then {}", steps[i], steps[i + 1])));
        }
        let points: Vec<rapierworld_agents::Point> = steps.into_iter().zip(values).collect();
        match threshold {
            Some(t) => serde_json::to_string(&rapierworld_agents::SuccessMetrics::of(&points, t)),
            None => serde_json::to_string(&rapierworld_agents::CurveMetrics::of(&points)),
        }
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })
}

/// The policy whose evaluations are HASAC's curve in `phase` ("task", "module:reach", ...), with or
/// without hyper-actors (docs/compare.md).
#[pyfunction]
fn curve_policy(phase: &str, hyper_actors: bool) -> PyResult<&'static str> {
    guarded(|| {
        let phase: rapierworld_agents::Phase = phase.parse().map_err(agent_err)?;
        Ok(rapierworld_agents::curve_policy(phase, hyper_actors).name())
    })
}

/// Trains an agent from a JSON `TrainSpec` (see `rapierworld.agents.train`), with the GIL released.
/// Returns summary.json's content.
#[pyfunction]
fn train_json(py: Python<'_>, spec: &str) -> PyResult<String> {
    guarded(|| {
        let spec: rapierworld_agents::TrainSpec =
            serde_json::from_str(spec).map_err(|e| InvalidArgument::new_err(format!("invalid training spec: {e}")))?;
        let summary = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| rapierworld_agents::train(&spec))))
            .map_err(|p| env_err(panic_to_error(p)))?
            .map_err(agent_err)?;
        serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })
}

/// A trained policy loaded from a checkpoint.
#[pyclass(module = "rapierworld._native", name = "Policy")]
struct PyPolicy {
    policy: std::sync::Mutex<Box<dyn rapierworld_agents::Policy>>,
    header: String,
    obs: Vec<f32>,
}

#[pymethods]
impl PyPolicy {
    #[new]
    #[pyo3(signature = (path, seed=0))]
    fn new(path: std::path::PathBuf, seed: u64) -> PyResult<Self> {
        guarded(|| {
            let (policy, header) = rapierworld_agents::load_policy(&path, seed).map_err(agent_err)?;
            let header = serde_json::to_string(&header).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok(Self { policy: std::sync::Mutex::new(policy), header, obs: Vec::with_capacity(OBS_DIM) })
        })
    }

    /// The checkpoint's JSON header.
    #[getter]
    fn header_json(&self) -> &str {
        &self.header
    }

    /// The action for one observation (39 floats): tanh(μ) if deterministic, else a sample.
    #[pyo3(signature = (obs, deterministic=true))]
    fn act<'py>(&mut self, py: Python<'py>, obs: &Bound<'py, PyAny>, deterministic: bool) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guarded(|| {
            read_f32(obs, &[OBS_DIM], "obs", &mut self.obs)?;
            if let Some(i) = self.obs.iter().position(|x| !x.is_finite()) {
                return Err(InvalidArgument::new_err(format!("obs component {i} is not finite")));
            }
            let mut p = self.policy.lock().unwrap_or_else(|e| e.into_inner());
            Ok(PyArray1::from_slice(py, &p.act(&self.obs, deterministic)))
        })
    }

    /// Deterministic evaluation on a task (module None = the whole task); returns JSON.
    #[pyo3(signature = (task, module=None, episodes=10))]
    fn evaluate_json(&mut self, py: Python<'_>, task: &str, module: Option<&str>, episodes: usize) -> PyResult<String> {
        guarded(|| {
            let mut env = make_config(task, module, "metaworld", false, 500, true)?.build().map_err(env_err)?;
            let policy = &self.policy;
            let r = py
                .detach(|| {
                    let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
                    rapierworld_agents::evaluate(&mut env, p.as_mut(), episodes, rapierworld_agents::EVAL_SEED)
                })
                .map_err(agent_err)?;
            serde_json::to_string(&r).map_err(|e| PyRuntimeError::new_err(e.to_string()))
        })
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("ACT_DIM", ACT_DIM)?;
    // the names come from the Rust enums: one source of truth
    m.add("TASKS", Task::ALL.map(Task::name))?;
    m.add("MODULES", Module::ALL.map(Module::name))?;
    m.add("REWARD_MODES", RewardMode::ALL.map(RewardMode::name))?;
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
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(mt1_task_vectors_for, m)?)?;
    m.add_function(wrap_pyfunction!(scripted_action, m)?)?;
    m.add_function(wrap_pyfunction!(rollout, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(_hold_gil_for_test, m)?)?;
    m.add_class::<PyPolicy>()?;
    m.add_function(wrap_pyfunction!(sac_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(hasac_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(train_json, m)?)?;
    m.add_function(wrap_pyfunction!(curve_metrics_json, m)?)?;
    m.add_function(wrap_pyfunction!(curve_policy, m)?)?;
    Ok(())
}
