//! Zero-copy views of the grains (HOOMD's `cpu_local_snapshot` rule): `with sim.view() as s:`
//! gives read-only numpy arrays over the engine's own storage, valid only inside the block.
//!
//! The arrays are in **storage order** (`s.ids[k]` is the identity of row `k`; the order
//! changes at every neighbour-list rebuild under the ballistic scheme, the default, and under
//! `run.reorder`, which sort the grains by cell) and the velocities
//! are as stored: the leapfrog's half-step ones between steps (`Simulation.velocities` gives
//! full-step ones, in identity order). The fields are `x`, `y`, `vx`, `vy`, `omega`, `fx`,
//! `fy`, `torque` and `ids`.
//!
//! **Why it is sound.** Each array borrows memory owned by the simulation, with the view as
//! its numpy base object, so the view lives as long as any array taken from it, and the view
//! holds the simulation. A live view (counted in `Simulation.views`, from its creation until
//! the view object and every array it lent are gone) forbids every call that changes the
//! simulation (stepping, restoring): the borrowed memory is neither written nor freed while
//! an array points into it. After the `with` block the view is closed: reading its fields
//! raises `RuntimeError`; arrays kept from inside keep the simulation from stepping until
//! they are dropped (copy one with `numpy.array(a)` to keep it).

use crate::sim::Simulation;
use numpy::ndarray::ArrayView1;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// A view of a simulation's grains, valid inside its `with` block.
#[pyclass(module = "granlift._granlift", frozen)]
pub struct View {
    sim: Py<Simulation>,
    views: Arc<AtomicUsize>,
    open: AtomicBool,
}

impl Drop for View {
    fn drop(&mut self) {
        self.views.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A read-only numpy array over `data`, whose memory the simulation owns, with `base` as its
/// numpy base object.
#[allow(unsafe_code)]
fn borrowed<'py, T: numpy::Element>(
    data: &[T],
    base: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let a = ArrayView1::from(data);
    // SAFETY: the memory of `data` belongs to the simulation that `base` (a `View`) holds,
    // and it is neither written nor freed while `base` lives: a live `View` makes every call
    // that changes the simulation refuse (`Simulation::engine_mut`), and numpy keeps `base`
    // alive as long as the array. The array is made read-only before it is handed out.
    let arr = unsafe { PyArray1::borrow_from_array(&a, base) };
    arr.readwrite().make_nonwriteable();
    Ok(arr)
}

#[pymethods]
impl View {
    /// A view of `sim` (`Simulation.view()`).
    #[new]
    fn new(sim: Bound<'_, Simulation>) -> PyResult<Self> {
        let views = sim.borrow().views.clone();
        sim.borrow().engine()?;
        views.fetch_add(1, Ordering::SeqCst);
        Ok(Self {
            sim: sim.unbind(),
            views,
            open: AtomicBool::new(true),
        })
    }

    fn __enter__(slf: Bound<'_, Self>) -> Bound<'_, Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, _args: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.open.store(false, Ordering::SeqCst);
        false
    }

    /// Whether the view is still open.
    #[getter]
    fn is_open(&self) -> bool {
        self.open.load(Ordering::SeqCst)
    }

    /// One field of the grains, in storage order (zero-copy, read-only).
    fn field<'py>(slf: Bound<'py, Self>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let me = slf.get();
        if !me.open.load(Ordering::SeqCst) {
            return Err(PyRuntimeError::new_err(
                "the view is closed: its arrays are valid only inside its `with sim.view()` block",
            ));
        }
        let py = slf.py();
        let sim = me.sim.bind(py).borrow();
        let e = sim.engine()?;
        let p = e.particles();
        let base = slf.clone().into_any();
        let f = match name {
            "x" => &p.x,
            "y" => &p.y,
            "vx" => &p.vx,
            "vy" => &p.vy,
            "omega" => &p.omega,
            "fx" => &p.fx,
            "fy" => &p.fy,
            "torque" => &p.torque,
            "ids" => return Ok(borrowed(e.ids(), base)?.into_any()),
            other => {
                return Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                    "a view has no field `{other}`"
                )))
            }
        };
        Ok(borrowed(f, base)?.into_any())
    }
}
