//! The stepping scheme: kick–drift–kick velocity Verlet, stored as the equivalent leapfrog
//! (docs/model.md, "Integration"), as functions over explicit parts: [`Parts`] borrows the
//! configuration, the scene, the state, the neighbour list, the ballistic bookkeeping, the
//! measurements and the step's buffers ([`scratch`]) apart, and the step is its methods. The
//! driver ([`crate::Simulation`]) owns the parts, builds a `Parts` for each call and runs the
//! loops over steps (hooks, observers, the stop check) itself.
//!
//! One step ([`crate::Simulation::step`], [`Parts::step`]):
//!
//! ```text
//! v ← v + Δt F/m,  ω ← ω + Δt τ/I,  x ← x + Δt v        (kick_drift: one SIMD pass)
//! boundaries: wrap, mirror (in the same pass); reinsert grains that exited  (boundaries)
//! F, τ ← forces(x, v)                                    (forces; v the half-step velocity)
//! when measuring: the force block, every run.field_every steps the fields  (crate::measure)
//! ```
//!
//! The closing half kick of one step and the opening one of the next are applied together
//! (`v(n+½) = v(n−½) + Δt F(n)`, the leapfrog form of the same scheme), so between steps the
//! stored velocities are the half-step ones; [`crate::Simulation::full_step_state`] forms `v(n)`.
//!
//! Under `run.ballistic` ([`ballistic`]) the kick–drift pass visits only the active grains
//! and the force loop only the listed pairs with an active grain; the other grains fly in
//! closed form and are materialised where read.
//!
//! How the step runs is a separate matter from what it computes: on one thread; with
//! `run.threads > 1` the kick–drift pass split into fixed pieces; with `run.reorder` the
//! grains sorted into one slab per thread, each slab's drift, pairs and obstacle contacts on
//! its own thread ([`crate::neighbors::slabs`]). Every way sums in the same order, so the
//! thread count never changes a bit. [`forces`] holds the force evaluation (pairs, obstacle,
//! walls, and the energy and touching pairs of a state); [`kick_drift`] the integrator pass;
//! `boundaries` the reinsertion of the grains that left.

pub mod ballistic;
mod boundaries;
pub mod forces;
pub mod kick_drift;
pub(crate) mod scratch;

pub(crate) use scratch::Scratch;

use crate::config::Config;
use crate::measure::Measurements;
use crate::neighbors::VerletList;
use crate::scene::boundary::{for_boundaries, Boundary};
use crate::scene::Scene;
use crate::state::grain::{INERTIA, MASS, RADIUS};
use crate::state::State;
use crate::EngineError;
use ballistic::{Ballistic, Classify};
use kick_drift::{for_lanes, half_kick, kick_drift, kick_drift_listed, DriftParams, Lanes};

/// The parts of a simulation that a step reads and writes, borrowed apart by their owner (the
/// driver, [`crate::Simulation`]): the configuration and the scene read-only, the state, the
/// neighbour list, the ballistic bookkeeping, the measurements and the step's buffers
/// written. The step and its phases are methods on it, each in the module whose behaviour it
/// is (this module: the step; [`forces`]: the force evaluation; `boundaries`: reinsertion).
pub(crate) struct Parts<'a> {
    /// The configuration.
    pub(crate) config: &'a Config,
    /// Obstacle and contact law.
    pub(crate) scene: &'a Scene,
    /// Grains, identities, generator, step counter, history.
    pub(crate) state: &'a mut State,
    /// The neighbour list with its cells, slabs and bands.
    pub(crate) nlist: &'a mut VerletList,
    /// Who is stepped under `run.ballistic`, and the ballistic grains' references.
    pub(crate) ballistic: &'a mut Ballistic,
    /// The accumulators.
    pub(crate) meas: &'a mut Measurements,
    /// The thread pool and the buffers a step reuses.
    pub(crate) scratch: &'a mut Scratch,
    /// Whether the steps are measured (the measurement phase of a run).
    pub(crate) measuring: bool,
}

/// Turns the stored half-step velocities of `state` into full-step ones (time step `dt`).
pub(crate) fn make_full_step(state: &mut State, dt: f64) {
    if state.half_step {
        let h = 0.5 * dt;
        half_kick(&mut state.p, h / MASS, h / INERTIA);
        state.half_step = false;
    }
}

/// Whether the ballistic scheme runs (`run.ballistic`, and the grains not in slabs).
pub(crate) fn ballistic_on(config: &Config, nlist: &VerletList) -> bool {
    config.run.ballistic && nlist.bounds.is_empty()
}

/// Writes every ballistic grain's current position into the stored state, so that what
/// reads it (a user, an observer, a snapshot, the fields, a rebuild) sees the grains where
/// they are. Changes no state: the references stay.
pub(crate) fn materialise_all(
    config: &Config,
    nlist: &VerletList,
    ballistic: &mut Ballistic,
    state: &mut State,
) {
    ballistic.materialise(&mut state.p, true, &Classify::of(config, nlist));
}

impl Parts<'_> {
    /// Advances one time step, on the pool when there is one and the caller is not in it
    /// already; the ballistic grains materialised afterwards.
    pub(crate) fn step(&mut self) -> Result<(), EngineError> {
        let r = match self.scratch.pool.clone() {
            // Entering the pool costs a hand-over between threads; `advance` enters it once
            // for many steps.
            Some(pool) if rayon::current_thread_index().is_none() => {
                pool.install(|| self.step_here())
            }
            _ => self.step_here(),
        };
        // What the caller reads next is the grains where they are (`advance` does this once
        // per block of steps, not every step).
        self.materialise_all();
        r
    }

    /// Whether the ballistic scheme runs ([`ballistic_on`]).
    pub(crate) fn ballistic_on(&self) -> bool {
        ballistic_on(self.config, self.nlist)
    }

    /// [`materialise_all`] of these parts.
    pub(crate) fn materialise_all(&mut self) {
        materialise_all(self.config, self.nlist, self.ballistic, self.state);
    }

    /// One step on the current thread (inside the pool when there is one).
    pub(crate) fn step_here(&mut self) -> Result<(), EngineError> {
        let dt = self.config.run.dt;
        let h = 0.5 * dt;
        let hi = h / INERTIA;
        let parallel = self.scratch.pool.is_some();
        // The step compiled for the configuration's boundaries.
        for_boundaries!(&self.config.flow, X, Y => self.step_body::<X, Y>(dt, h, hi, parallel));
        let ok = self.scratch.nonfinite == 0;
        self.state.step += 1;
        if !ok {
            let p = &self.state.p;
            let particle = (0..p.len())
                .find(|&i| !(p.vx[i] + p.vy[i] + p.omega[i] + p.x[i] + p.y[i]).is_finite())
                .map_or(0, |i| self.state.ids.get(i).map_or(i, |&id| id as usize));
            return Err(EngineError::NonFinite {
                particle,
                step: self.state.step,
                cause: likely_cause(self.config),
            });
        }
        if self.measuring {
            self.meas.steps += 1;
            let f = self.state.obstacle_force;
            self.meas.forces.push(&f, self.state.step);
            if self.meas.steps % self.config.run.field_every == 0 {
                self.sample_fields();
            }
        }
        Ok(())
    }

    /// Kick, drift, boundaries, forces; on the current rayon pool when `parallel`.
    ///
    /// Stored as a leapfrog: the velocities kept between steps are `v(n − ½)`, so the two half
    /// kicks of kick–drift–kick (`v(n) + Δt/2 F(n)` at the end of one step and again at the
    /// start of the next) are one full kick `v(n + ½) = v(n − ½) + Δt F(n)` and one pass over
    /// the arrays. The trajectory is the same algorithm; full-step velocities are formed when
    /// needed ([`crate::Simulation::full_step_state`], field sampling).
    fn step_body<X: Boundary, Y: Boundary>(&mut self, dt: f64, h: f64, hi: f64, parallel: bool) {
        if !self.state.half_step {
            // v(n − ½) = v(n) − Δt/2 F(n).
            half_kick(&mut self.state.p, -h, -hi);
            self.state.half_step = true;
        }
        let cfg = &self.config;
        let c = DriftParams {
            h: dt,
            hi: 2.0 * hi,
            dt,
            lx: cfg.system.lx,
            ly: cfg.system.ly,
        };
        let ballistic = self.ballistic_on() && self.ballistic.engaged;
        let (outside, vmax2, bad) = if ballistic {
            let b = &mut self.ballistic;
            let r = kick_drift_listed::<X, Y>(&mut self.state.p, &b.active_list, c);
            b.since += 1;
            b.count();
            (r.0, r.1.max(b.vmax2), r.2)
        } else if self.nlist.bounds.is_empty() {
            let lanes = Lanes::new(&mut self.state.p);
            for_lanes(lanes, parallel, &|l| kick_drift::<X, Y>(l, c))
        } else {
            let lanes = Lanes::new(&mut self.state.p);
            // One slab per thread, the same slab on the same thread in every phase.
            crate::neighbors::slabs::over_slabs(
                lanes,
                &self.nlist.bounds,
                0,
                parallel,
                &|_, l| kick_drift::<X, Y>(l, c),
                &|a, b| (a.0 + b.0, a.1.max(b.1), a.2 + b.2),
            )
        };
        self.scratch.nonfinite = bad;
        self.nlist.add_displacement_bound(dt * vmax2.sqrt());
        if ballistic {
            if self.ballistic.since >= self.ballistic.horizon {
                self.nlist.invalidate();
            }
            if !self.nlist.is_valid() {
                // The boundaries and the rebuild read every grain.
                self.materialise_all();
            }
        }
        if outside > 0 {
            self.apply_boundaries();
        }
        self.add_forces::<X, Y>(parallel, true);
    }

    fn sample_fields(&mut self) {
        self.materialise_all();
        let p = &self.state.p;
        let h = if self.state.half_step {
            0.5 * self.config.run.dt / MASS
        } else {
            0.0
        };
        let (wx, wy) = (&mut self.scratch.vfull.0, &mut self.scratch.vfull.1);
        wx.resize(p.len(), 0.0);
        wy.resize(p.len(), 0.0);
        for i in 0..p.len() {
            wx[i] = p.vx[i] + h * p.fx[i];
            wy[i] = p.vy[i] + h * p.fy[i];
        }
        self.meas.fields.sample(&p.x, &p.y, wx, wy);
        let lx = self.config.system.lx;
        let ly = self.config.system.ly;
        let (x0, x1) = (0.1 * lx, 0.3 * lx);
        let n = (0..p.len())
            .filter(|&i| wx[i] > 0.0 && p.x[i] >= x0 && p.x[i] <= x1)
            .count();
        let area = (x1 - x0) * ly;
        self.meas.upstream_fraction_sum += n as f64 * std::f64::consts::PI * RADIUS * RADIUS / area;
        self.meas.upstream_samples += 1;
    }
}

/// Why a run of `cfg` may have blown up: its failed sanity checks, worst first.
fn likely_cause(cfg: &Config) -> String {
    let mut f = crate::sanity::before(cfg);
    f.sort_by_key(|x| x.severity != crate::sanity::Severity::Error);
    match f.first() {
        Some(x) => format!("likely cause: {}", x.message),
        None => "the configuration passes the sanity checks (docs/model.md); the forces grew without bound: report it with the configuration".into(),
    }
}
