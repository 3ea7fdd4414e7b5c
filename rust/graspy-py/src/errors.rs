//! The exception hierarchy and the GIL release: core errors and panics become `GraspyError` >
//! `MeshError` | `HandError` | `InputError`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyPermissionError};
use pyo3::prelude::*;

use pyo3::types::{PyDict, PyTuple, PyType};

use graspy_core::{Error, ErrorKind, IoCause};

create_exception!(graspy._core, GraspyError, PyException, "Base class of every graspy error.");
create_exception!(graspy._core, MeshError, GraspyError, "A mesh file is missing, unreadable, malformed or unusable.");
create_exception!(graspy._core, HandError, GraspyError, "A hand preset name or hand file is invalid.");
create_exception!(graspy._core, InputError, GraspyError, "An argument is out of range or malformed.");

/// `MeshFileNotFoundError(MeshError, FileNotFoundError)` and
/// `MeshPermissionError(MeshError, PermissionError)`: made at import time, as a class with two
/// bases (which `create_exception!` cannot make), and kept for [`to_py_err`].
static MESH_FILE_ERRORS: pyo3::sync::PyOnceLock<(Py<PyType>, Py<PyType>)> = pyo3::sync::PyOnceLock::new();

/// The two classes of [`MESH_FILE_ERRORS`], made on first use.
pub fn mesh_file_errors(py: Python<'_>) -> PyResult<&(Py<PyType>, Py<PyType>)> {
    MESH_FILE_ERRORS.get_or_try_init(py, || {
        let make = |name: &str, os_error: Bound<'_, PyType>, doc: &str| -> PyResult<Py<PyType>> {
            let namespace = PyDict::new(py);
            namespace.set_item("__module__", "graspy._core")?;
            namespace.set_item("__doc__", doc)?;
            let bases = PyTuple::new(py, [py.get_type::<MeshError>(), os_error])?;
            Ok(py.get_type::<PyType>().call1((name, bases, namespace))?.cast_into::<PyType>()?.unbind())
        };
        Ok((
            make("MeshFileNotFoundError", py.get_type::<PyFileNotFoundError>(), "A mesh file does not exist.")?,
            make("MeshPermissionError", py.get_type::<PyPermissionError>(), "A mesh file may not be read.")?,
        ))
    })
}

pub fn to_py_err(e: Error) -> PyErr {
    let message = e.to_string();
    if let Some(cause @ (IoCause::NotFound | IoCause::PermissionDenied)) = e.io_cause() {
        return Python::attach(|py| match mesh_file_errors(py) {
            Ok((not_found, denied)) => {
                let class = if cause == IoCause::NotFound { not_found } else { denied };
                PyErr::from_type(class.bind(py).clone(), message)
            }
            Err(err) => err,
        });
    }
    match e.kind() {
        ErrorKind::Mesh => MeshError::new_err(message),
        ErrorKind::Hand => HandError::new_err(message),
        ErrorKind::Input => InputError::new_err(message),
    }
}

/// Runs a core call without the GIL, turning errors and panics into Python exceptions.
pub fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> graspy_core::Result<T> + Send) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(GraspyError::new_err(format!("internal error in graspy's core: {what}")))
        }
    }
}

/// [`detached`] for a long core call that reports progress: the call runs on a worker thread
/// while this one, every 100 ms and without the GIL in between, calls `report()` and checks
/// for signals (Ctrl-C sets `cancel` so the worker stops early, then the signal's exception is
/// raised).
pub fn detached_with_progress<T: Send>(
    py: Python<'_>,
    cancel: &std::sync::atomic::AtomicBool,
    mut report: impl FnMut(Python<'_>) -> PyResult<()>,
    f: impl FnOnce() -> graspy_core::Result<T> + Send,
) -> PyResult<T> {
    use std::sync::atomic::Ordering;
    let (outcome, interrupted) = std::thread::scope(|scope| {
        let worker = scope.spawn(move || catch_unwind(AssertUnwindSafe(f)));
        let mut interrupted = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
            if interrupted.is_none() {
                if let Err(e) = py.check_signals().and_then(|_| report(py)) {
                    cancel.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
        }
        (worker.join().unwrap_or_else(Err), interrupted)
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    match outcome {
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(GraspyError::new_err(format!("internal error in graspy's core: {what}")))
        }
    }
}

pub fn json_err(e: serde_json::Error) -> PyErr {
    GraspyError::new_err(format!("internal error serialising a result: {e}"))
}
