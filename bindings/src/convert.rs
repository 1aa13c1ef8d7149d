//! Conversions between numpy arrays and Rust slices, and of step infos to Python dicts.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

use rapierworld_env::{EnvError, StepInfo};

use crate::errors::{env_err, InvalidAction};

pub(crate) static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// Copies `obj` (a float32 numpy array on the fast path; any array-like otherwise) into `out`,
/// checking that its shape is exactly `shape`.
pub(crate) fn read_f32(obj: &Bound<'_, PyAny>, shape: &[usize], what: &str, out: &mut Vec<f32>) -> PyResult<()> {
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

pub(crate) fn parse<T: std::str::FromStr<Err = EnvError>>(s: &str) -> PyResult<T> {
    s.parse::<T>().map_err(env_err)
}

/// Meta-World's info fields and the module fields, as Python floats (and the active module's name).
pub(crate) fn info_dict<'py>(py: Python<'py>, i: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (key, value) in info_fields(py, i) {
        d.set_item(key, value)?;
    }
    d.set_item(intern!(py, "active_module"), i.active_module.name())?;
    Ok(d)
}

/// The float fields of the info dict, in a fixed order.
pub(crate) fn info_fields<'py>(py: Python<'py>, i: &StepInfo) -> [(&'py Bound<'py, pyo3::types::PyString>, f64); 11] {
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

pub(crate) fn image<'py>(py: Python<'py>, img: rapierworld_env::Image) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
    let (h, w) = (img.height, img.width);
    PyArray1::from_vec(py, img.rgb).reshape(vec![h, w, 3])
}

pub(crate) fn f32_rows<'py>(py: Python<'py>, data: &[f32], cols: usize) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    PyArray1::from_slice(py, data).reshape(vec![data.len() / cols, cols])
}

/// (low, high) of an observation space.
pub(crate) type Bounds<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);
