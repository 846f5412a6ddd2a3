//! dsm errors and Rust panics as Python exceptions.
//!
//! A [`DsmError`] becomes `ValueError` (bad argument, shape, non-finite
//! value), `RuntimeError` (a numerical method failed, or a call out of
//! order), `MemoryError` (out of memory) or `SystemError` (an internal error),
//! with dsm's message and a `status` attribute carrying the stable numeric
//! code of `dsm::Status`. Every call into the library runs through [`run`],
//! which releases the interpreter and turns a panic into `SystemError`, so
//! no panic reaches Python.

use std::panic::{catch_unwind, AssertUnwindSafe};

use dsm::{DsmError, Status};
use pyo3::exceptions::{
    PyFileNotFoundError, PyMemoryError, PyOSError, PyPermissionError, PyRuntimeError,
    PySystemError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;

/// The Python exception for a dsm error, with `status` set to its code.
pub fn to_py(e: DsmError) -> PyErr {
    let err = match e.status {
        Status::InvalidArgument | Status::ShapeMismatch | Status::NonFinite => {
            PyValueError::new_err(e.message)
        }
        Status::OutOfMemory => PyMemoryError::new_err(e.message),
        Status::Io => match e.io_cause().map(std::io::Error::kind) {
            Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(e.message),
            Some(std::io::ErrorKind::PermissionDenied) => PyPermissionError::new_err(e.message),
            _ => PyOSError::new_err(e.message),
        },
        Status::Internal => PySystemError::new_err(e.message),
        _ => PyRuntimeError::new_err(e.message),
    };
    with_status(err, e.status)
}

/// `err` with its `status` attribute set to `status`'s code.
fn with_status(err: PyErr, status: Status) -> PyErr {
    Python::attach(|py| {
        // setting an attribute on a fresh exception instance cannot fail in practice;
        // if it does, the exception is still raised without it
        let _ = err.value(py).setattr("status", status.code());
    });
    err
}

/// Runs `f` with the interpreter released (other Python threads run
/// meanwhile); a dsm error becomes its exception, a panic `SystemError`.
pub fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: Send + FnOnce() -> dsm::Result<T>,
    T: Send,
{
    let out = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match out {
        Ok(r) => r.map_err(to_py),
        Err(payload) => Err(panic_error(payload)),
    }
}

/// `SystemError` for a caught panic, with its message.
pub fn panic_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    to_py(DsmError::new(
        Status::Internal,
        format!("dsm internal error (a Rust panic; please report it): {what}"),
    ))
}

/// `ValueError` with `message` (status: invalid argument).
pub fn value_error(message: impl Into<String>) -> PyErr {
    to_py(DsmError::invalid(message.into()))
}

/// `ValueError` for an array of the wrong shape (status: shape mismatch).
pub fn shape_error(message: impl Into<String>) -> PyErr {
    to_py(DsmError::shape(message.into()))
}

/// `TypeError` for an array of the wrong kind (status: invalid argument).
pub fn type_error(message: impl Into<String>) -> PyErr {
    with_status(
        PyTypeError::new_err(message.into()),
        Status::InvalidArgument,
    )
}
