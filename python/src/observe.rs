//! Python observers of a run, fed batched numpy arrays: a [`Bridge`] is the engine's
//! `Observer` for one Python object and collects the contacts it asks for into columns, which
//! it hands over a batch at a time (when a force block closes, when [`BATCH`] records have
//! gathered, and at the end of each chunk of steps), so that a measurement written in numpy
//! costs one Python call per batch, not one per contact.
//!
//! Each Python object comes with its [`Spec`], which the Python side reads from its methods:
//! `on_obstacle_contacts(batch)`, `on_pair_contacts(batch)`, `on_wall_contacts(batch)` (a
//! dict of equal-length arrays, one row per contact-step, in the engine's order: steps
//! ascending, within a step the order of docs/api.md's observers), `on_block(block)` (a dict:
//! `index`, `end_step`, the block's mean force `fx, fy, fx_normal, fy_normal, fx_tangential,
//! fy_tangential` and `lift`, `drag`), and `on_step(step)` every `every` steps (a dict:
//! `step`, `measuring`, the obstacle force and the grains as `Simulation.state()` gives them).
//! A batch is delivered before the `on_block` or `on_step` call of the step that ends it.
//! An exception in an observer stops the run after the current step and is raised by the
//! call that ran it.

use granlift_engine::{
    BlockEnd, ContactKinds, Observer, ObstacleContact, PairContact, Simulation as Engine, Wall,
    WallContact,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, Ordering};

/// Contact records gathered before a batch is handed over regardless.
pub const BATCH: usize = 1 << 16;

/// What a Python observer wants: `(object, every, kinds, on_block)`: `on_step` every
/// `every` steps (0: never), the contact kinds as `ContactKinds` bits (1 obstacle, 2 pairs, 4
/// walls), whether it has `on_block`.
pub type Spec = (Py<PyAny>, u64, u8, bool);

/// Columns of obstacle contacts.
#[derive(Default)]
struct ObstacleCols {
    step: Vec<u64>,
    grain: Vec<u32>,
    arc: Vec<u8>,
    sliding: Vec<bool>,
    /// alpha, nx, ny, vx, vy, normal_force, tangential_force, fx, fy, overlap.
    f: [Vec<f64>; 10],
}

/// Columns of grain–grain contacts.
#[derive(Default)]
struct PairCols {
    step: Vec<u64>,
    i: Vec<u32>,
    j: Vec<u32>,
    sliding: Vec<bool>,
    /// nx, ny, overlap, normal_force, tangential_force, fx, fy.
    f: [Vec<f64>; 7],
}

/// Columns of grain–wall contacts.
#[derive(Default)]
struct WallCols {
    step: Vec<u64>,
    grain: Vec<u32>,
    upper: Vec<bool>,
    sliding: Vec<bool>,
    /// overlap, normal_force, tangential_force, fx, fy.
    f: [Vec<f64>; 5],
}

/// The engine's observer for one Python object.
pub struct Bridge<'a> {
    obj: &'a Py<PyAny>,
    every: u64,
    kinds: ContactKinds,
    block: bool,
    obstacle: ObstacleCols,
    pairs: PairCols,
    walls: WallCols,
    /// Set when any observer failed: the run's stop condition.
    failed: &'a AtomicBool,
    /// The first exception raised by the object.
    pub error: Option<PyErr>,
}

fn kinds_of(bits: u8) -> ContactKinds {
    let mut k = ContactKinds::NONE;
    for (bit, kind) in [
        (1, ContactKinds::OBSTACLE),
        (2, ContactKinds::PAIRS),
        (4, ContactKinds::WALLS),
    ] {
        if bits & bit != 0 {
            k |= kind;
        }
    }
    k
}

impl<'a> Bridge<'a> {
    /// The observer of `spec`, reporting failure through `failed`.
    pub fn new(spec: &'a Spec, failed: &'a AtomicBool) -> Self {
        Self {
            obj: &spec.0,
            every: spec.1,
            kinds: kinds_of(spec.2),
            block: spec.3,
            obstacle: ObstacleCols::default(),
            pairs: PairCols::default(),
            walls: WallCols::default(),
            failed,
            error: None,
        }
    }

    fn pending(&self) -> usize {
        self.obstacle.step.len() + self.pairs.step.len() + self.walls.step.len()
    }

    /// Calls `method(arg)` on the object, keeping the first error.
    fn call(&mut self, py: Python<'_>, method: &str, arg: Bound<'_, PyDict>) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.obj.bind(py).call_method1(method, (arg,)) {
            self.error = Some(e);
            self.failed.store(true, Ordering::Relaxed);
        }
    }

    /// Hands the gathered contacts over (with the GIL held).
    pub fn flush(&mut self, py: Python<'_>) {
        if self.pending() == 0 {
            return;
        }
        let r = (|| -> PyResult<()> {
            if !self.obstacle.step.is_empty() {
                let c = std::mem::take(&mut self.obstacle);
                let d = PyDict::new(py);
                d.set_item("step", PyArray1::from_vec(py, c.step))?;
                d.set_item("grain", PyArray1::from_vec(py, c.grain))?;
                let names = [
                    "alpha",
                    "nx",
                    "ny",
                    "vx",
                    "vy",
                    "normal_force",
                    "tangential_force",
                    "fx",
                    "fy",
                    "overlap",
                ];
                for (n, v) in names.into_iter().zip(c.f) {
                    d.set_item(n, PyArray1::from_vec(py, v))?;
                }
                d.set_item("arc", PyArray1::from_vec(py, c.arc))?;
                d.set_item("sliding", PyArray1::from_vec(py, c.sliding))?;
                self.call(py, "on_obstacle_contacts", d);
            }
            if !self.pairs.step.is_empty() {
                let c = std::mem::take(&mut self.pairs);
                let d = PyDict::new(py);
                d.set_item("step", PyArray1::from_vec(py, c.step))?;
                d.set_item("i", PyArray1::from_vec(py, c.i))?;
                d.set_item("j", PyArray1::from_vec(py, c.j))?;
                let names = [
                    "nx",
                    "ny",
                    "overlap",
                    "normal_force",
                    "tangential_force",
                    "fx",
                    "fy",
                ];
                for (n, v) in names.into_iter().zip(c.f) {
                    d.set_item(n, PyArray1::from_vec(py, v))?;
                }
                d.set_item("sliding", PyArray1::from_vec(py, c.sliding))?;
                self.call(py, "on_pair_contacts", d);
            }
            if !self.walls.step.is_empty() {
                let c = std::mem::take(&mut self.walls);
                let d = PyDict::new(py);
                d.set_item("step", PyArray1::from_vec(py, c.step))?;
                d.set_item("grain", PyArray1::from_vec(py, c.grain))?;
                d.set_item("upper", PyArray1::from_vec(py, c.upper))?;
                let names = ["overlap", "normal_force", "tangential_force", "fx", "fy"];
                for (n, v) in names.into_iter().zip(c.f) {
                    d.set_item(n, PyArray1::from_vec(py, v))?;
                }
                d.set_item("sliding", PyArray1::from_vec(py, c.sliding))?;
                self.call(py, "on_wall_contacts", d);
            }
            Ok(())
        })();
        if let Err(e) = r {
            self.error.get_or_insert(e);
            self.failed.store(true, Ordering::Relaxed);
        }
    }
}

/// The arc's name as docs/outputs.md spells it, as a small code: 0 AD, 1 AC, 2 back.
fn arc_code(a: granlift_geom::ArcLabel) -> u8 {
    match a {
        granlift_geom::ArcLabel::AD => 0,
        granlift_geom::ArcLabel::AC => 1,
        granlift_geom::ArcLabel::Back => 2,
    }
}

impl Observer for Bridge<'_> {
    fn contacts(&self) -> ContactKinds {
        self.kinds
    }

    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        let o = &mut self.obstacle;
        o.step.push(c.step);
        o.grain.push(c.grain);
        o.arc.push(arc_code(c.arc));
        o.sliding.push(c.sliding);
        let v = [
            c.alpha,
            c.nx,
            c.ny,
            c.vx,
            c.vy,
            c.normal_force,
            c.tangential_force,
            c.fx,
            c.fy,
            c.overlap,
        ];
        for (col, x) in o.f.iter_mut().zip(v) {
            col.push(x);
        }
    }

    fn on_pair_contact(&mut self, c: &PairContact) {
        let o = &mut self.pairs;
        o.step.push(c.step);
        o.i.push(c.i);
        o.j.push(c.j);
        o.sliding.push(c.sliding);
        let v = [
            c.nx,
            c.ny,
            c.overlap,
            c.normal_force,
            c.tangential_force,
            c.fx,
            c.fy,
        ];
        for (col, x) in o.f.iter_mut().zip(v) {
            col.push(x);
        }
    }

    fn on_wall_contact(&mut self, c: &WallContact) {
        let o = &mut self.walls;
        o.step.push(c.step);
        o.grain.push(c.grain);
        o.upper.push(matches!(c.wall, Wall::Upper));
        o.sliding.push(c.sliding);
        let v = [c.overlap, c.normal_force, c.tangential_force, c.fx, c.fy];
        for (col, x) in o.f.iter_mut().zip(v) {
            col.push(x);
        }
    }

    fn on_block(&mut self, b: &BlockEnd) {
        if !self.block && self.pending() < BATCH {
            return;
        }
        Python::attach(|py| {
            self.flush(py);
            self.block_call(py, b);
        });
    }

    fn on_step(&mut self, sim: &Engine) {
        let due = self.every > 0 && sim.steps() % self.every == 0;
        if !due && self.pending() < BATCH {
            return;
        }
        Python::attach(|py| {
            self.flush(py);
            if due {
                self.step_call(py, sim);
            }
        });
    }
}

impl Bridge<'_> {
    /// Whether the engine must treat this one as an observer: it wants contacts. One that
    /// does not is served without the engine's per-step observer path (which brings every
    /// grain up to date after each step): `on_step` by a hook every `every` steps
    /// ([`Bridge::hook`]), `on_block` from the force blocks after each chunk
    /// ([`Bridge::blocks_since`]).
    pub fn wants_contacts(&self) -> bool {
        self.kinds != ContactKinds::NONE
    }

    /// The `on_step` interval (0: none).
    pub fn every(&self) -> u64 {
        self.every
    }

    /// `on_step` as a hook of the engine's run: called at multiples of [`Bridge::every`]
    /// (not before the first step); `false` once the object has failed, which stops the run.
    pub fn hook(&mut self, sim: &Engine) -> bool {
        if sim.steps() > 0 && self.error.is_none() {
            Python::attach(|py| self.step_call(py, sim));
        }
        self.error.is_none()
    }

    /// `on_block` for each force block closed since there were `before` (with the GIL).
    pub fn blocks_since(&mut self, py: Python<'_>, sim: &Engine, before: usize) {
        if !self.block {
            return;
        }
        let f = &sim.measurements().forces;
        for index in before..f.blocks.len() {
            let b = BlockEnd {
                index,
                end_step: f.end_steps[index],
                mean: f.blocks[index].into(),
            };
            self.block_call(py, &b);
        }
    }

    fn block_call(&mut self, py: Python<'_>, b: &BlockEnd) {
        if !self.block {
            return;
        }
        let r = (|| -> PyResult<Bound<'_, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("index", b.index)?;
            d.set_item("end_step", b.end_step)?;
            let m = &b.mean;
            for (k, v) in [
                ("fx", m.fx),
                ("fy", m.fy),
                ("fx_normal", m.fx_normal),
                ("fy_normal", m.fy_normal),
                ("fx_tangential", m.fx_tangential),
                ("fy_tangential", m.fy_tangential),
                ("lift", m.fy),
                ("drag", m.fx),
            ] {
                d.set_item(k, v)?;
            }
            Ok(d)
        })();
        match r {
            Ok(d) => self.call(py, "on_block", d),
            Err(e) => {
                self.error.get_or_insert(e);
                self.failed.store(true, Ordering::Relaxed);
            }
        }
    }

    fn step_call(&mut self, py: Python<'_>, sim: &Engine) {
        match step_dict(py, sim) {
            Ok(d) => self.call(py, "on_step", d),
            Err(e) => {
                self.error.get_or_insert(e);
                self.failed.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// What `on_step` gets: `step`, `measuring`, `obstacle_force` (`fx`, `fy`), and the grains in
/// identity order with full-step velocities (`positions`, `velocities` (N, 2), `omega`).
fn step_dict<'py>(py: Python<'py>, sim: &Engine) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("step", sim.steps())?;
    d.set_item("measuring", sim.is_measuring())?;
    let f = sim.obstacle_forces();
    d.set_item("fx", f.fx)?;
    d.set_item("fy", f.fy)?;
    let p = sim.full_step_state();
    let pair = |a: &[f64], b: &[f64]| -> PyResult<_> {
        let v: Vec<f64> = a.iter().zip(b).flat_map(|(&x, &y)| [x, y]).collect();
        Array2::from_shape_vec((a.len(), 2), v)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    };
    d.set_item("positions", pair(&p.x, &p.y)?)?;
    d.set_item("velocities", pair(&p.vx, &p.vy)?)?;
    d.set_item("omega", PyArray1::from_vec(py, p.omega))?;
    Ok(d)
}
