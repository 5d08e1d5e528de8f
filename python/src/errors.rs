//! Rust errors as Python exceptions. Every fallible binding maps its crate's error through one
//! of these functions, so the exception always carries the Rust error's own message.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;

create_exception!(
    _core,
    Error,
    PyValueError,
    "An error of the mujoban Rust core (bad configuration, level, action or seed); the \
     message is the Rust error's."
);

/// A `mujoban.Error` with `message`.
pub fn error(message: impl Into<String>) -> PyErr {
    Error::new_err(message.into())
}

/// An error of a Rust crate (`levels`, `sim`, `render`), with its chain of sources.
pub fn rust(e: impl std::error::Error) -> PyErr {
    error(with_sources(&e))
}

/// The error's message followed by its chain of sources (`a: b: c`), skipping a source whose
/// text the message already contains.
fn with_sources(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let text = s.to_string();
        if !message.contains(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
        source = s.source();
    }
    message
}
