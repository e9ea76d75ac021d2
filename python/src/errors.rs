//! Rust errors and panics as the package's typed Python exceptions.
//!
//! The exception classes live in Python (`wakesteer/_errors.py`) because they inherit from two
//! bases (`InputError(ValueError, WakesteerError)`), which PyO3's `create_exception!` cannot
//! express. A panic is caught before PyO3 sees it, so it surfaces as `InternalError` (an
//! `Exception`) and not as PyO3's `PanicException` (a `BaseException`).

use std::panic::{AssertUnwindSafe, catch_unwind};

use floris_core::FlorisError;
use pyo3::prelude::*;

/// The exception classes of `wakesteer._errors`.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// Bad input: `InputError(ValueError, WakesteerError)`.
    Input,
    /// A FLORIS option or call that is not implemented:
    /// `UnsupportedError(NotImplementedError, WakesteerError)`.
    Unsupported,
    /// A failed fit, synthesis or optimisation: `SolveError(RuntimeError, WakesteerError)`.
    Solve,
    /// A Rust panic: `InternalError(WakesteerError)`.
    Internal,
}

impl Kind {
    fn class_name(self) -> &'static str {
        match self {
            Self::Input => "InputError",
            Self::Unsupported => "UnsupportedError",
            Self::Solve => "SolveError",
            Self::Internal => "InternalError",
        }
    }
}

/// A Python exception of `kind` carrying `message`.
pub fn py_error(py: Python<'_>, kind: Kind, message: String) -> PyErr {
    let class = py
        .import("wakesteer._errors")
        .and_then(|m| m.getattr(kind.class_name()));
    match class {
        Ok(class) => PyErr::from_type(
            class.cast_into().expect("exception classes are types"),
            message,
        ),
        // Only if the pure-Python half of the package is missing.
        Err(e) => e,
    }
}

/// An error of the Rust crates, classified.
pub struct RustError {
    kind: Kind,
    message: String,
}

impl RustError {
    /// An error of `kind` with `message`.
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// The same error with its message rewritten.
    pub fn map_message(self, f: impl FnOnce(String) -> String) -> Self {
        Self {
            kind: self.kind,
            message: f(self.message),
        }
    }

    /// The Python exception.
    pub fn into_py(self, py: Python<'_>) -> PyErr {
        py_error(py, self.kind, self.message)
    }
}

impl RustError {
    /// A floris-core error (`Unsupported` is `UnsupportedError`, the rest bad input), with
    /// `message` as its text.
    pub fn from_floris_ref(e: &FlorisError, message: String) -> Self {
        let kind = match e {
            FlorisError::Unsupported { .. } => Kind::Unsupported,
            _ => Kind::Input,
        };
        Self::new(kind, message)
    }
}

impl From<FlorisError> for RustError {
    fn from(e: FlorisError) -> Self {
        Self::from_floris_ref(&e, e.to_string())
    }
}

/// Runs `work` with the GIL released, catching a panic as `InternalError` and mapping the
/// error to its Python class.
pub fn detached<T, E>(py: Python<'_>, work: impl FnOnce() -> Result<T, E> + Send) -> PyResult<T>
where
    T: Send,
    E: Into<RustError> + Send,
{
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(|| work().map_err(Into::into))));
    match outcome {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.into_py(py)),
        Err(panic) => Err(py_error(py, Kind::Internal, panic_message(&*panic))),
    }
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    let text = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into());
    format!("internal error (a Rust panic, please report it): {text}")
}
