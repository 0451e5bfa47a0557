//! `safetrack._safetrack`: the Python face of safetrack, a thin layer over the same Rust
//! code the CLI runs. The pure-Python package `safetrack` (python/safetrack/) re-exports
//! it and defines the exception classes raised here (`errors.py`).
//!
//! - `model.rs`: `Model`, the dynamics, one state or N states per call (numpy in and out).
//! - `simulation.rs`: `Scenario`, `Simulation` (the loop), `compare`.
//! - `sweep.rs`: `sweep`, `sweep_cases`, `run_case`, `sweep_columns` (crates/sweep).
//! - `arrays.rs`: numpy arrays in (shape and dtype checks), out.
//!
//! No Rust panic is meant to reach Python: every input is checked before it reaches a
//! function that asserts on it, and the calls that compute (the dynamics, a run, a sweep
//! case) catch one and raise `InternalError` instead of `PanicException`.

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

mod arrays;
mod engine;
mod model;
mod simulation;
mod sweep;

/// The exception classes of `safetrack.errors`, imported once.
fn error_class<'py>(py: Python<'py>, name: &'static str) -> PyResult<Bound<'py, PyType>> {
    static MODULE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    let module = MODULE.get_or_try_init(py, || py.import("safetrack.errors").map(Bound::unbind))?;
    Ok(module.bind(py).getattr(name)?.cast_into::<PyType>()?)
}

/// A Python exception of class `safetrack.errors.NAME` with this one-line message.
pub(crate) fn error(py: Python<'_>, class: &'static str, message: impl Into<String>) -> PyErr {
    match error_class(py, class) {
        Ok(cls) => PyErr::from_type(cls, message.into()),
        Err(e) => e,
    }
}

/// A `dynamics::ModelError` as `ModelError`, or `MissingModelFile` (also a
/// `FileNotFoundError`) when the file is not there. The message is the CLI's line.
pub(crate) fn model_error(py: Python<'_>, e: &dynamics::ModelError) -> PyErr {
    let missing =
        e.io.as_ref()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::NotFound);
    let class = if missing {
        "MissingModelFile"
    } else {
        "ModelError"
    };
    error(py, class, e.to_string())
}

/// A caught Rust panic as `InternalError`: a bug, never Python's `PanicException`.
pub(crate) fn panic_error(py: Python<'_>, payload: &(dyn std::any::Any + Send)) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    error(
        py,
        "InternalError",
        format!("internal error (a bug in safetrack, please report it): {what}"),
    )
}

/// Runs `f`, a panic turned into `InternalError`, never Python's `PanicException`.
pub(crate) fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> T) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|p| panic_error(py, p.as_ref()))
}

#[pymodule]
fn _safetrack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyModel>()?;
    m.add_class::<simulation::PyScenario>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_function(wrap_pyfunction!(simulation::compare, m)?)?;
    m.add_function(wrap_pyfunction!(model::builtin_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_cases, m)?)?;
    m.add_class::<sweep::SweepCases>()?;
    m.add_class::<sweep::SweepCasesIter>()?;
    m.add_function(wrap_pyfunction!(sweep::run_case, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_columns, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
