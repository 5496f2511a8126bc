//! Sweep files (docs/sweeps.md) and their task lists, read with the messages of `granlift
//! sweep plan`: the Python side's `granlift.sweep.plan`. Running the tasks into a sweep
//! directory and merging it are the `granlift` binary's (the directory layout, claims and
//! the merged table live there); `granlift.sweep.run` and `merge` call it.

use crate::ConfigError;
use granlift_sweep::Sweep;
use pyo3::prelude::*;
use serde_json::json;
use std::path::PathBuf;

/// The grid points and tasks of the sweep file `path` (TOML, or JSON by the extension
/// `.json`), as JSON text: `{"points": [{grid, index, name, params, tasks}], "tasks":
/// [{id, name, grid, point, point_name, member, seed, params, config}]}`.
#[pyfunction]
pub fn sweep_tasks(path: PathBuf) -> PyResult<String> {
    let text = std::fs::read_to_string(&path).map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!(
            "cannot read sweep file {}: {e}",
            path.display()
        ))
    })?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let sweep = Sweep::parse(&text, is_json).map_err(|e| {
        ConfigError::new_err(format!(
            "in sweep file {}: {}",
            path.display(),
            crate::chain(&e)
        ))
    })?;
    let points: Vec<_> = sweep
        .points()
        .map(|(g, p)| {
            json!({
                "grid": g.name, "index": p.index, "name": p.name,
                "params": p.params.iter().map(|(k, v)| json!([k, v])).collect::<Vec<_>>(),
                "tasks": p.tasks,
            })
        })
        .collect();
    let tasks = serde_json::to_value(sweep.tasks())
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(json!({ "points": points, "tasks": tasks }).to_string())
}
