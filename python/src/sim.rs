//! `granlift._granlift.Simulation`: the engine's `Simulation` with the run file's output
//! switches, stepped in chunks with the GIL released.
//!
//! **Chunks.** `Simulation.advance` takes up to `max_steps` steps of the configured run
//! (thermalisation, then measurement, as `granlift run` takes them) or until `seconds` of
//! wall time have passed, with the GIL released; the Python side calls it in a loop, drawing
//! progress and letting Python handle a Ctrl-C between chunks, where the state is a whole
//! step's (a `KeyboardInterrupt` leaves a simulation that continues bit for bit). The engine
//! is a pure function of its configuration however its run is cut (tested against the binary).
//!
//! **Panics.** A panic inside the engine is caught at the chunk: the simulation is dropped
//! (its state may be half-updated) and a `RuntimeError` raised; every later call on it raises
//! too. Nothing unwinds into Python or aborts the interpreter.
//!
//! **Checkpoints.** `Simulation.save_bytes` writes a run directory's `checkpoint.bin`
//! (`granlift_runfile::RunCheckpoint`: the engine's checkpoint, the stepping time, the output
//! switches), so `granlift run --resume DIR` continues a run saved as `DIR/checkpoint.bin`;
//! `Simulation.from_bytes` reads that and the engine's bare checkpoint (docs/outputs.md,
//! "Checkpoints").

use crate::config::{findings, Config};
use crate::observe::{Bridge, Spec};
use crate::{engine_error, ConfigError};
use granlift_engine::{Every, Observer, Simulation as Engine};
use granlift_geom::Obstacle as _;
use granlift_runfile::{OutputConfig, RunCheckpoint, RunFile};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A simulation and what the engine does not know of its run.
#[pyclass(module = "granlift._granlift")]
pub struct Simulation {
    /// The engine's simulation; `None` after a panic.
    sim: Option<Engine>,
    /// The run file's output switches (summary.json's `config.output`).
    output: OutputConfig,
    /// Stepping time so far, in seconds (checkpointed).
    wall: f64,
    /// The frames a run of the binary had written when its checkpoint was restored here
    /// (`checkpoint.bin`'s frame position), written back by `save` so that
    /// `granlift run --resume` appends to them instead of starting them again; the steps
    /// taken here write no frames.
    frames: Option<(Vec<(f64, String)>, u64)>,
    /// Open views and the arrays they lent ([`crate::view`]).
    pub(crate) views: Arc<AtomicUsize>,
}

/// The error of a simulation lost to a panic.
fn poisoned() -> PyErr {
    PyRuntimeError::new_err(
        "this simulation was lost to an internal error (a panic in the engine, reported above); restore it from a checkpoint",
    )
}

impl Simulation {
    /// The engine's simulation.
    pub(crate) fn engine(&self) -> PyResult<&Engine> {
        self.sim.as_ref().ok_or_else(poisoned)
    }

    /// The engine's simulation, to change it: refused while a view's arrays are alive.
    fn engine_mut(&mut self) -> PyResult<&mut Engine> {
        if self.views.load(Ordering::SeqCst) > 0 {
            return Err(PyRuntimeError::new_err(
                "the simulation cannot step while a view is open or arrays taken from one are still referenced: leave the `with sim.view()` block and drop those arrays (numpy.array(a) copies one)",
            ));
        }
        self.sim.as_mut().ok_or_else(poisoned)
    }

    fn of(sim: Engine, output: OutputConfig, wall: f64) -> Self {
        Self {
            sim: Some(sim),
            output,
            wall,
            frames: None,
            views: Arc::new(AtomicUsize::new(0)),
        }
    }
}

/// An observer's `on_step` as a hook of the engine's run.
type StepHook<'a> = Box<dyn FnMut(&Engine) -> bool + 'a>;

/// Whether the configured run of `sim` has steps left.
fn in_run(sim: &Engine) -> bool {
    let r = &sim.config().run;
    sim.steps() < r.thermal_steps || sim.measurements().steps < r.measure_steps
}

/// Runs `f`, turning a panic into `Err(message)`.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into())
    })
}

#[pymethods]
impl Simulation {
    /// Places the grains of `config` (refused past a hard sanity limit unless
    /// `allow_unphysical`).
    #[new]
    #[pyo3(signature = (config, allow_unphysical = false))]
    fn new(py: Python<'_>, config: &Config, allow_unphysical: bool) -> PyResult<Self> {
        let before = granlift_engine::sanity::before(&config.file.engine);
        if !granlift_engine::sanity::valid(&before) && !allow_unphysical {
            let why: Vec<String> = findings(&before)
                .into_iter()
                .filter(|f| f.0 == "unphysical")
                .map(|(_, code, msg)| format!("{code}: {msg}"))
                .collect();
            return Err(ConfigError::new_err(format!(
                "the configuration is past a hard sanity limit (docs/model.md, \"Sanity checks\"); allow_unphysical=True runs it anyway: {}",
                why.join("; ")
            )));
        }
        let engine = config.file.engine.clone();
        let sim = py
            .detach(|| guarded(|| Engine::new(engine)))
            .map_err(|m| PyRuntimeError::new_err(format!("internal error: {m}")))?
            .map_err(engine_error)?;
        Ok(Self::of(sim, config.file.output.clone(), 0.0))
    }

    /// Up to `max_steps` steps (all that are left of the configured run when `None`), or
    /// until `seconds` of wall time have passed, with the GIL released and `observers`
    /// watching; past the configured run's end, `max_steps` more steps, unmeasured. Returns
    /// the steps taken and whether the configured run is complete.
    #[pyo3(signature = (max_steps = None, seconds = 0.1, observers = Vec::new()))]
    fn advance(
        &mut self,
        py: Python<'_>,
        max_steps: Option<u64>,
        seconds: f64,
        observers: Vec<Spec>,
    ) -> PyResult<(u64, bool)> {
        let sim = self.engine_mut()?;
        if max_steps == Some(0) {
            return Ok((0, !in_run(sim)));
        }
        let failed = AtomicBool::new(false);
        let mut bridges: Vec<Bridge<'_>> =
            observers.iter().map(|s| Bridge::new(s, &failed)).collect();
        let deadline = Instant::now() + Duration::from_secs_f64(seconds.clamp(0.0, 1e9));
        let stop = || failed.load(Ordering::Relaxed) || Instant::now() >= deadline;
        let start = sim.steps();
        let blocks_before = sim.measurements().forces.blocks.len();
        // Whether the run went through `run_observed`, where the observers that want no
        // contacts are hooks and block readers rather than engine observers.
        let mut hooked = false;
        let outcome = py.detach(|| {
            guarded(|| {
                let thermal = sim.config().run.thermal_steps;
                let target = max_steps.map(|n| start + n);
                let began = Instant::now();
                // Steps outside `run_observed`: past the configured run's end (unmeasured),
                // and up to exactly the end of the thermalisation (the thermalisation's
                // steps as `run_observed` takes them, unmeasured).
                let plain = |sim: &mut Engine, n: u64, bridges: &mut [Bridge<'_>]| {
                    let mut obs: Vec<&mut dyn Observer> =
                        bridges.iter_mut().map(|b| b as &mut dyn Observer).collect();
                    let r = if obs.is_empty() {
                        sim.advance_until(n, &mut |_| {}, &stop).map(|_| ())
                    } else {
                        sim.advance_observed(n.min(1000), &mut obs)
                    };
                    r.map(|()| began.elapsed().as_secs_f64())
                };
                if !in_run(sim) {
                    plain(sim, max_steps.unwrap_or(0), &mut bridges)
                } else if start < thermal && target == Some(thermal) {
                    sim.set_measuring(false);
                    plain(sim, thermal - start, &mut bridges)
                } else {
                    hooked = true;
                    let (mut contacts, mut others): (Vec<_>, Vec<_>) =
                        bridges.iter_mut().partition(|b| b.wants_contacts());
                    let mut obs: Vec<&mut dyn Observer> = contacts
                        .iter_mut()
                        .map(|b| &mut **b as &mut dyn Observer)
                        .collect();
                    let mut at_target = |s: &Engine| Some(s.steps()) != target;
                    let mut calls: Vec<(u64, StepHook<'_>)> = others
                        .iter_mut()
                        .filter(|b| b.every() > 0)
                        .map(|b| {
                            let every = b.every();
                            let f: StepHook<'_> = Box::new(move |s: &Engine| b.hook(s));
                            (every, f)
                        })
                        .collect();
                    let mut hooks = Vec::new();
                    if let Some(t) = target {
                        hooks.push(Every {
                            every: t,
                            call: &mut at_target,
                        });
                    }
                    for (every, f) in calls.iter_mut() {
                        hooks.push(Every {
                            every: *every,
                            call: &mut **f,
                        });
                    }
                    sim.run_observed(&mut |_| {}, &stop, &mut hooks, &mut obs)
                        .map(|(wall, _)| wall)
                }
            })
        });
        if hooked {
            if let Some(sim) = self.sim.as_ref() {
                for b in bridges.iter_mut().filter(|b| !b.wants_contacts()) {
                    b.blocks_since(py, sim, blocks_before);
                }
            }
        }
        let sim = self.sim.as_mut().ok_or_else(poisoned)?;
        let taken = sim.steps() - start;
        let finished = !in_run(sim);
        let wall = match outcome {
            Err(m) => {
                self.sim = None;
                return Err(PyRuntimeError::new_err(format!(
                    "internal error in the engine: {m}; this simulation can no longer be used"
                )));
            }
            Ok(r) => r.map_err(engine_error)?,
        };
        self.wall += wall;
        for b in &mut bridges {
            b.flush(py);
        }
        for b in &mut bridges {
            if let Some(e) = b.error.take() {
                return Err(e);
            }
        }
        Ok((taken, finished))
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.engine()?.steps())
    }

    /// Steps of the configured run: `run.thermal_steps + run.measure_steps`.
    #[getter]
    fn total_steps(&self) -> PyResult<u64> {
        let r = &self.engine()?.config().run;
        Ok(r.thermal_steps + r.measure_steps)
    }

    /// Whether the configured run is complete.
    #[getter]
    fn finished(&self) -> PyResult<bool> {
        Ok(!in_run(self.engine()?))
    }

    /// Stepping time so far, in seconds.
    #[getter]
    fn wall_seconds(&self) -> f64 {
        self.wall
    }

    /// The run file (the engine's configuration and the output switches).
    fn config(&self) -> PyResult<Config> {
        Ok(Config {
            file: RunFile {
                engine: self.engine()?.config().clone(),
                output: self.output.clone(),
            },
        })
    }

    /// `summary.json` as JSON text (granlift::report::summary_document), and a warning when the
    /// theory could not be evaluated.
    fn summary_json(&self) -> PyResult<(String, Option<String>)> {
        let s = self.engine()?.summary(self.wall).map_err(engine_error)?;
        let (doc, err) = granlift::report::summary_document(&s, &self.output)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok((doc.to_string(), err.map(|e| crate::chain(&e))))
    }

    /// The sanity findings of the run so far (docs/model.md, "Sanity checks").
    fn sanity(&self) -> PyResult<Vec<(String, String, String)>> {
        let sim = self.engine()?;
        Ok(findings(&granlift_engine::sanity::after(
            sim.config(),
            &sim.measurements().diagnostics,
        )))
    }

    /// The grains in identity order (row `i` is grain `i`), full-step velocities: a dict of
    /// copies `positions` (N, 2), `velocities` (N, 2), `omega`, `forces` (N, 2), `torque`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.engine()?.full_step_state();
        let d = PyDict::new(py);
        let pair = |a: &[f64], b: &[f64]| {
            let v: Vec<f64> = a.iter().zip(b).flat_map(|(&x, &y)| [x, y]).collect();
            Array2::from_shape_vec((a.len(), 2), v).map(|a| a.into_pyarray(py))
        };
        let bad = |e: numpy::ndarray::ShapeError| PyRuntimeError::new_err(e.to_string());
        d.set_item("positions", pair(&p.x, &p.y).map_err(bad)?)?;
        d.set_item("velocities", pair(&p.vx, &p.vy).map_err(bad)?)?;
        d.set_item("forces", pair(&p.fx, &p.fy).map_err(bad)?)?;
        d.set_item("omega", PyArray1::from_vec(py, p.omega))?;
        d.set_item("torque", PyArray1::from_vec(py, p.torque))?;
        Ok(d)
    }

    /// The force on the obstacle at the last force evaluation: `fx, fy, fx_normal, fy_normal,
    /// fx_tangential, fy_tangential`.
    fn obstacle_force<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.engine()?.obstacle_forces();
        let d = PyDict::new(py);
        for (k, v) in [
            ("fx", f.fx),
            ("fy", f.fy),
            ("fx_normal", f.fx_normal),
            ("fy_normal", f.fy_normal),
            ("fx_tangential", f.fx_tangential),
            ("fy_tangential", f.fy_tangential),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The force blocks: the columns of forces.csv (docs/outputs.md).
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = &self.engine()?.measurements().forces;
        let d = PyDict::new(py);
        d.set_item("step", PyArray1::from_slice(py, &f.end_steps))?;
        for (name, k) in [
            ("lift", 1),
            ("drag", 0),
            ("lift_normal", 3),
            ("lift_tangential", 5),
            ("drag_normal", 2),
            ("drag_tangential", 4),
        ] {
            let col: Vec<f64> = f.blocks.iter().map(|b| b[k]).collect();
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
        Ok(d)
    }

    /// The fields: the columns of fields.csv, NaN where the file has an empty cell.
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = &self.engine()?.measurements().fields;
        let area = f.wx * f.wy;
        let nan = f64::NAN;
        let cells = f.nx * f.ny;
        let mut cols: [Vec<f64>; 6] = Default::default();
        let (mut ix, mut iy) = (Vec::with_capacity(cells), Vec::with_capacity(cells));
        for j in 0..f.ny {
            for i in 0..f.nx {
                let b = j * f.nx + i;
                let n = f.count[b];
                let rho = if f.samples > 0 {
                    n / f.samples as f64 / area
                } else {
                    nan
                };
                let mean = |v: f64| if n > 0.0 { v / n } else { nan };
                ix.push(i as u64);
                iy.push(j as u64);
                cols[0].push((i as f64 + 0.5) * f.wx);
                cols[1].push((j as f64 + 0.5) * f.wy);
                cols[2].push(rho);
                cols[3].push(rho * std::f64::consts::PI * 0.25);
                cols[4].push(mean(f.sum_vx[b]));
                cols[5].push(mean(f.sum_vy[b]));
            }
        }
        let d = PyDict::new(py);
        d.set_item("ix", PyArray1::from_vec(py, ix))?;
        d.set_item("iy", PyArray1::from_vec(py, iy))?;
        let names = [
            "x",
            "y",
            "number_density",
            "area_fraction",
            "mean_vx",
            "mean_vy",
        ];
        for (name, col) in names.into_iter().zip(cols) {
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
        Ok(d)
    }

    /// The contact profiles along the obstacle: the columns of profiles.csv, NaN where the
    /// file has an empty cell.
    fn profiles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.engine()?.measurements();
        let p = &m.profiles;
        let nan = f64::NAN;
        let per_step = |v: f64| if m.steps > 0 { v / m.steps as f64 } else { nan };
        let mut cols: [Vec<f64>; 9] = Default::default();
        for b in 0..p.bins {
            let n = p.count[b] as f64;
            let mean = |v: f64| if n > 0.0 { v / n } else { nan };
            let row = [
                p.edge(b),
                p.edge(b + 1),
                per_step(n),
                mean(p.sum_vx[b]),
                mean(p.sum_vy[b]),
                mean(p.sum_fn[b]),
                mean(p.sum_ft[b]),
                per_step(p.sum_fx[b]),
                per_step(p.sum_fy[b]),
            ];
            for (c, v) in cols.iter_mut().zip(row) {
                c.push(v);
            }
        }
        let d = PyDict::new(py);
        d.set_item("bin", PyArray1::from_vec(py, (0..p.bins as u64).collect()))?;
        let names = [
            "alpha_lo",
            "alpha_hi",
            "contacts_per_step",
            "mean_vx",
            "mean_vy",
            "mean_fn",
            "mean_ft",
            "fx_per_step",
            "fy_per_step",
        ];
        let mut cols = cols.into_iter();
        for name in &names[..2] {
            d.set_item(
                *name,
                PyArray1::from_vec(py, cols.next().unwrap_or_default()),
            )?;
        }
        d.set_item("contacts", PyArray1::from_slice(py, &p.count))?;
        for name in &names[2..] {
            d.set_item(
                *name,
                PyArray1::from_vec(py, cols.next().unwrap_or_default()),
            )?;
        }
        Ok(d)
    }

    /// The obstacle's outline (closed polygon, `(x, y)` rows), if there is an obstacle.
    #[pyo3(signature = (points = 256))]
    fn obstacle_outline<'py>(
        &self,
        py: Python<'py>,
        points: usize,
    ) -> PyResult<Option<Bound<'py, numpy::PyArray2<f64>>>> {
        let Some(shape) = self.engine()?.obstacle_shape() else {
            return Ok(None);
        };
        let pts = shape.outline(points.max(3));
        let v: Vec<f64> = pts.iter().flat_map(|p| [p.x, p.y]).collect();
        let a = Array2::from_shape_vec((pts.len(), 2), v)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(Some(a.into_pyarray(py)))
    }

    /// The box: `(lx, ly)`.
    fn box_size(&self) -> PyResult<(f64, f64)> {
        let s = &self.engine()?.config().system;
        Ok((s.lx, s.ly))
    }

    /// A run directory's `checkpoint.bin` (granlift_runfile::RunCheckpoint).
    fn save_bytes(&self) -> PyResult<Vec<u8>> {
        let engine = self.engine()?.checkpoint().map_err(engine_error)?;
        let output = serde_json::to_string(&self.output)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        RunCheckpoint {
            engine,
            frames: self.frames.clone(),
            wall_seconds: self.wall,
            output,
        }
        .encode()
        .map_err(|e| PyRuntimeError::new_err(format!("encoding the checkpoint: {e}")))
    }

    /// A simulation from a run directory's `checkpoint.bin` or the engine's checkpoint
    /// (they are told apart by the engine's magic `GRANLIFT`); `name` is the file's, for
    /// messages.
    #[staticmethod]
    fn from_bytes(py: Python<'_>, bytes: Vec<u8>, name: &str) -> PyResult<Self> {
        let damaged = |e: &dyn std::fmt::Display| {
            ConfigError::new_err(format!("{name} is damaged or truncated: {e}"))
        };
        let in_file = |e: granlift_engine::EngineError| match e {
            granlift_engine::EngineError::NonFinite { .. } => engine_error(e),
            e => ConfigError::new_err(format!("in {name}: {}", crate::chain(&e))),
        };
        if bytes.starts_with(b"GRANLIFT") {
            let sim = py
                .detach(|| Engine::from_checkpoint(&bytes))
                .map_err(in_file)?;
            return Ok(Self::of(sim, OutputConfig::default(), 0.0));
        }
        let ck = RunCheckpoint::decode(&bytes).map_err(|e| damaged(&e))?;
        let sim = py
            .detach(|| Engine::from_checkpoint(&ck.engine))
            .map_err(in_file)?;
        let output: OutputConfig = serde_json::from_str(&ck.output)
            .map_err(|e| ConfigError::new_err(format!("the output switches in {name}: {e}")))?;
        let mut restored = Self::of(sim, output, ck.wall_seconds);
        restored.frames = ck.frames;
        Ok(restored)
    }
}
