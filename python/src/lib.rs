//! `granlift._granlift`: the compiled half of the `granlift` Python package (docs/python.md).
//!
//! A thin layer over the library crates, in one module per thing it wraps: [`config`] (the run
//! file: `granlift_runfile::RunFile`), [`sim`] (the engine's `Simulation`, its summary, tables,
//! checkpoints), [`observe`] (Python observers fed batched numpy arrays), [`view`] (zero-copy
//! views of the grains), [`theory`] (the dilute-stream theory and the head-on collision) and
//! [`sweep`] (sweep files and their task lists). The Pythonic surface — progress bars,
//! observer protocols, pandas — is `python/granlift/__init__.py`, over these primitives. No
//! physics here: every number comes from the library crates, so the same configuration gives
//! the same bits from Python as from the `granlift` binary.
//!
//! Errors: a configuration or input error is `granlift.ConfigError` (a `ValueError`) with the
//! message the `granlift` binary prints after `granlift: error: ` (the error chain joined by
//! `: `); a panic inside the engine is caught ([`sim`]) and raised as `RuntimeError`, the
//! simulation then refusing further use, so that nothing aborts the interpreter.

use pyo3::create_exception;
use pyo3::prelude::*;

pub mod config;
pub mod observe;
pub mod sim;
pub mod sweep;
pub mod theory;
pub mod view;

create_exception!(
    granlift,
    ConfigError,
    pyo3::exceptions::PyValueError,
    "A configuration, sweep file or checkpoint is rejected; the message is the `granlift` binary's."
);

/// An error and its causes as the `granlift` binary prints them (anyhow's `{:#}`): joined by
/// `: `.
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// A `ConfigError` with the message of `e` (its chain).
pub fn config_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    ConfigError::new_err(chain(e))
}

/// The engine's error as a Python exception: the configuration's, placement and checkpoint
/// errors are `ConfigError` (bad input), a non-finite state `FloatingPointError`.
pub fn engine_error(e: granlift_engine::EngineError) -> PyErr {
    use granlift_engine::EngineError as E;
    match e {
        E::NonFinite { .. } => pyo3::exceptions::PyFloatingPointError::new_err(chain(&e)),
        other => config_error(&other),
    }
}

/// The module `granlift._granlift`.
#[pymodule]
fn _granlift(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ConfigError", m.py().get_type::<ConfigError>())?;
    m.add("CHECKPOINT_VERSION", granlift_engine::CHECKPOINT_VERSION)?;
    m.add("RADIUS", granlift_engine::RADIUS)?;
    m.add("MASS", granlift_engine::MASS)?;
    m.add("INERTIA", granlift_engine::INERTIA)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<config::Config>()?;
    m.add_class::<sim::Simulation>()?;
    m.add_class::<view::View>()?;
    m.add_function(wrap_pyfunction!(config::read_config_document, m)?)?;
    m.add_function(wrap_pyfunction!(config::small_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(theory::theory, m)?)?;
    m.add_function(wrap_pyfunction!(theory::collide, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_tasks, m)?)?;
    Ok(())
}
