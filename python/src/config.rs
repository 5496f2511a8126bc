//! The run file (`granlift_runfile::RunFile`: the engine's configuration and the output
//! switches, docs/config.md) as `granlift._granlift.Config`, and the reading of a config file
//! with the messages of `granlift run --config`.
//!
//! A `Config` is always validated: it is built from a JSON document (the Python side turns a
//! dict, keyword overrides in the dotted names of docs/config.md, or a file's document into
//! one), read by the run file's own reader and checked by the engine's `Config::validate`, so
//! that the errors are the binary's, naming the key as docs/config.md spells it.

use crate::config_error;
use granlift_runfile::RunFile;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A validated run file.
#[pyclass(module = "granlift._granlift", frozen)]
#[derive(Clone)]
pub struct Config {
    /// The run file.
    pub file: RunFile,
}

#[pymethods]
impl Config {
    /// Reads and validates a run file given as a JSON document (text).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let file = RunFile::from_json_str(text).map_err(|e| config_error(&e))?;
        file.validate().map_err(|e| config_error(&e))?;
        Ok(Self { file })
    }

    /// The document tree (JSON text): every key, defaults included.
    fn to_json(&self) -> String {
        self.file.to_value().to_string()
    }

    /// The document tree with the defaults that depend on other keys filled in, as
    /// `summary.json` records it (JSON text).
    fn resolved_json(&self) -> String {
        self.file.resolved().to_value().to_string()
    }

    /// The sanity checks before a run (docs/model.md, "Sanity checks"): `(severity, code,
    /// message)` with severity `"warning"` or `"unphysical"`, as the binary prints them.
    fn sanity(&self) -> Vec<(String, String, String)> {
        findings(&granlift_engine::sanity::before(&self.file.engine))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.file == other.file
    }
}

/// Findings as `(severity, code, message)`, the severity named as the binary names it.
pub fn findings(f: &[granlift_engine::sanity::Finding]) -> Vec<(String, String, String)> {
    use granlift_engine::sanity::Severity;
    f.iter()
        .map(|f| {
            let what = match f.severity {
                Severity::Warning => "warning",
                Severity::Error => "unphysical",
            };
            (what.to_string(), f.code.clone(), f.message.clone())
        })
        .collect()
}

/// The document of the config file `path` as JSON text: TOML, or JSON by the extension
/// `.json` (any case), with the messages of `granlift run --config` (`OSError` when it cannot
/// be read, `ConfigError` when it does not parse).
#[pyfunction]
pub fn read_config_document(path: PathBuf) -> PyResult<String> {
    let text = std::fs::read_to_string(&path).map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("cannot read config {}: {e}", path.display()))
    })?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let doc: serde_json::Value = if is_json {
        serde_json::from_str(&text).map_err(|e| {
            crate::ConfigError::new_err(format!("config {} is not valid JSON: {e}", path.display()))
        })?
    } else {
        let t: toml::Value = toml::from_str(&text).map_err(|e| {
            crate::ConfigError::new_err(format!("config {} is not valid TOML: {e}", path.display()))
        })?;
        granlift_runfile::toml_tree(t).map_err(|e| config_error(&e))?
    };
    Ok(doc.to_string())
}

/// The engine's `Config::small()` (300 grains, 1200 steps) as a run file's document (JSON
/// text).
#[pyfunction]
pub fn small_config_json() -> String {
    RunFile::new(granlift_engine::Config::small())
        .to_value()
        .to_string()
}
