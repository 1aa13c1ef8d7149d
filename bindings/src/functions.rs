//! Module functions: MT1 task vectors, scripted actions, rollouts.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use rapierworld_env::mt1_task_vectors;
use rapierworld_env::{reach_point as module_reach_point, scripted_policy, Module, ModuleVersion, Task};
use rapierworld_env::{ACT_DIM, MAX_EPISODE_STEPS, OBS_DIM};

use crate::convert::{f32_rows, parse, read_f32};
use crate::env::PyEnvConfig;
use crate::errors::{env_err, guarded, InvalidAction, InvalidArgument};

/// Meta-World's 50 MT1 task vectors for `task` and constructor seed `seed` (50 × 3, float64),
/// bit-identical to `gymnasium.make("Meta-World/MT1", env_name=..., seed=seed)`.
#[pyfunction]
pub(crate) fn mt1_task_vectors_for<'py>(py: Python<'py>, task: &str, seed: u32) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guarded(|| {
        let v: Vec<f64> = mt1_task_vectors(parse::<Task>(task)?, seed).into_iter().flatten().collect();
        PyArray1::from_vec(py, v).reshape(vec![50, 3])
    })
}

/// The scripted controller's action for an observation (Meta-World's policy; the reach
/// controller for the "reach" module of `module_version`). Raw, unclipped, as Meta-World's policies return it.
#[pyfunction]
#[pyo3(signature = (task, obs, module=None, module_version=None))]
pub(crate) fn scripted_action<'py>(
    py: Python<'py>,
    task: &str,
    obs: &Bound<'py, PyAny>,
    module: Option<&str>,
    module_version: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let task = parse::<Task>(task)?;
        let module = module.map(parse::<Module>).transpose()?;
        let version = module_version.map(parse::<ModuleVersion>).transpose()?.unwrap_or_default();
        let mut o = Vec::with_capacity(OBS_DIM);
        read_f32(obs, &[OBS_DIM], "obs", &mut o)?;
        Ok(PyArray1::from_slice(py, &scripted_policy(task, module, version, &o)))
    })
}

/// The reach module's target r for `task` with the object point `obj` (obs 4-6; float64 (3,)) in module version
/// `module_version` (None: the default): where a successful reach ends (docs/design/rewards.md, "Modules").
/// Diagnostics measure the hand's offset from it.
#[pyfunction]
#[pyo3(signature = (task, obj, module_version=None))]
pub(crate) fn reach_point<'py>(
    py: Python<'py>,
    task: &str,
    obj: &Bound<'py, PyAny>,
    module_version: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded(|| {
        let task = parse::<Task>(task)?;
        let version = module_version.map(parse::<ModuleVersion>).transpose()?.unwrap_or_default();
        let mut o = Vec::with_capacity(3);
        read_f32(obj, &[3], "obj", &mut o)?;
        if !o.iter().all(|x| x.is_finite()) {
            return Err(InvalidArgument::new_err(format!("obj must be finite, got {o:?}")));
        }
        let r = module_reach_point(task, version, [o[0] as f64, o[1] as f64, o[2] as f64]);
        Ok(PyArray1::from_slice(py, &r))
    })
}

/// Runs a whole action sequence (T × 4) in Rust from `reset(seed)`, with the GIL released.
/// Returns (obs (T+1) × 39, rewards T, terminated T, truncated T). For checking that the Python
/// classes reproduce the Rust trajectory, and as the no-Python-overhead speed reference.
#[pyfunction]
#[pyo3(signature = (task, seed, actions, module=None, reward_mode="metaworld", horizon=MAX_EPISODE_STEPS))]
#[allow(clippy::type_complexity)]
pub(crate) fn rollout<'py>(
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
        let config = PyEnvConfig::new(task, module, Some(reward_mode), None, Some(horizon), None, None, None)?.0;
        let mut env = config.build().map_err(env_err)?;
        let r = py.detach(|| rapierworld_env::rollout(&mut env, seed, &acts)).map_err(env_err)?;
        Ok((
            f32_rows(py, &r.obs, OBS_DIM)?,
            PyArray1::from_vec(py, r.rewards),
            PyArray1::from_vec(py, r.terminated),
            PyArray1::from_vec(py, r.truncated),
        ))
    })
}
