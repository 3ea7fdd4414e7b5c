//! The exception hierarchy and the GIL release: core errors and panics become `GraspyError` >
//! `MeshError` | `HandError` | `InputError`, `Cancelled` becomes `KeyboardInterrupt`; long calls
//! wait for Ctrl-C ([`interruptible`]).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyKeyboardInterrupt, PyPermissionError};
use pyo3::prelude::*;

use pyo3::types::{PyDict, PyList, PyTuple, PyType};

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
        // A call stopped by another thread's request (see `interruptible_with_progress`).
        ErrorKind::Cancelled => PyKeyboardInterrupt::new_err(message),
    }
}

/// Runs a core call without the GIL, turning errors and panics into Python exceptions.
pub fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> graspy_core::Result<T> + Send) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => Err(panic_err(panic)),
    }
}

/// [`detached`] for a long core call: Ctrl-C stops it within milliseconds instead of when it
/// returns. See [`interruptible_with_progress`].
pub fn interruptible<T: Send>(py: Python<'_>, f: impl FnOnce() -> graspy_core::Result<T> + Send) -> PyResult<T> {
    interruptible_with_progress(py, |_| Ok(()), f)
}

/// How often the waiting thread takes the GIL to run Python's signal handlers: small against
/// the 0.5 s a Ctrl-C may take, large against the cost of taking the GIL.
const SIGNAL_POLL: Duration = Duration::from_millis(20);
/// How often `report` is called.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// Runs a long core call on a worker thread (without the GIL) while this thread waits for it,
/// taking the GIL every [`SIGNAL_POLL`] to run Python's signal handlers (and every
/// [`PROGRESS_EVERY`] to call `report`). When a handler raises (Ctrl-C's `KeyboardInterrupt`)
/// or `report` fails, the core is asked to stop ([`graspy_core::cancel::request`]), the worker
/// is joined (it returns `Cancelled` within one of its loops' steps) and that exception is
/// raised.
///
/// Why a worker thread: Python runs signal handlers only in the main thread and only while it
/// holds the GIL, so a thread busy inside the core never sees a Ctrl-C. The call holds a
/// [`graspy_core::cancel::Scope`] so that a request reaches it and is cleared after it. A call
/// cancelled by another thread's request (a `graspy bench` worker when the main thread is
/// interrupted) raises `KeyboardInterrupt` too; a result computed while a request was pending
/// is discarded rather than returned, as the request asked for none.
pub fn interruptible_with_progress<T: Send>(
    py: Python<'_>,
    mut report: impl FnMut(Python<'_>) -> PyResult<()>,
    f: impl FnOnce() -> graspy_core::Result<T> + Send,
) -> PyResult<T> {
    use graspy_core::cancel;
    let scope = cancel::Scope::enter();
    let waiter = std::thread::current();
    let (outcome, interrupted) = std::thread::scope(|s| {
        let worker = s.spawn(move || {
            let outcome = catch_unwind(AssertUnwindSafe(f));
            // Wakes the waiter at once: a short call pays no polling delay.
            waiter.unpark();
            outcome
        });
        let mut interrupted = None;
        let mut last_report = Instant::now();
        loop {
            py.detach(|| std::thread::park_timeout(SIGNAL_POLL));
            if worker.is_finished() {
                break;
            }
            if interrupted.is_none() {
                let mut polled = py.check_signals();
                if polled.is_ok() && last_report.elapsed() >= PROGRESS_EVERY {
                    last_report = Instant::now();
                    polled = report(py);
                }
                if let Err(e) = polled {
                    cancel::request();
                    interrupted = Some(e);
                }
            }
        }
        (worker.join().unwrap_or_else(Err), interrupted)
    });
    let cancelled = cancel::requested();
    drop(scope);
    if let Some(e) = interrupted {
        return Err(e);
    }
    match outcome {
        Ok(_) if cancelled => Err(PyKeyboardInterrupt::new_err("interrupted")),
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => Err(panic_err(panic)),
    }
}

fn panic_err(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown".into());
    GraspyError::new_err(format!("internal error in graspy's core: {what}"))
}

pub fn json_err(e: serde_json::Error) -> PyErr {
    GraspyError::new_err(format!("internal error serialising a result: {e}"))
}

/// A core record (any `Serialize` value) as Python objects, exactly as its JSON would read:
/// structs and maps become dicts, sequences and fixed-size arrays lists, numbers ints and
/// floats, `None` and non-finite numbers None. Through `serde_json::Value` (no text): pythonize
/// alone would make a `[f64; 3]` a tuple and keep a NaN.
pub fn to_python<'py, T: serde::Serialize + ?Sized>(py: Python<'py>, record: &T) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(record).map_err(json_err)?;
    pythonize::pythonize(py, &value).map_err(|e| GraspyError::new_err(format!("internal error converting a result: {e}")))
}

/// A core value as Python objects in its fields' order ([`to_python`] sorts a struct's keys),
/// for a value a user reads key by key (a hand as its file lists it): structs and maps become
/// dicts, sequences and fixed-size arrays lists. For values without non-finite numbers (the
/// checked hand and options).
pub fn to_python_ordered<'py, T: serde::Serialize + ?Sized>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let object = pythonize::pythonize(py, value).map_err(|e| GraspyError::new_err(format!("internal error converting a result: {e}")))?;
    lists_for_tuples(object)
}

/// pythonize makes a fixed-size array a tuple; JSON (and [`to_python`]) makes it a list.
fn lists_for_tuples(object: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    let py = object.py();
    if let Ok(tuple) = object.cast::<PyTuple>() {
        let items = tuple.iter().map(lists_for_tuples).collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    if let Ok(dict) = object.cast::<PyDict>() {
        let items: Vec<_> = dict.iter().collect();
        for (key, item) in items {
            dict.set_item(key, lists_for_tuples(item)?)?;
        }
    } else if let Ok(list) = object.cast::<PyList>() {
        for k in 0..list.len() {
            list.set_item(k, lists_for_tuples(list.get_item(k)?)?)?;
        }
    }
    Ok(object)
}

/// Asks every long core call in flight, on any thread, to stop: each raises `KeyboardInterrupt`
/// within milliseconds. For a Ctrl-C received while the main thread is not itself in a core call
/// (`graspy bench` waiting for its worker threads); a request while no call runs is dropped.
#[pyfunction]
pub fn interrupt() {
    graspy_core::cancel::request();
}
