//! The simulation: state, one time step, and the thermalize-then-measure run.
//!
//! One step (kick–drift–kick velocity Verlet, docs/model.md):
//!
//! ```text
//! v ← v + F Δt/(2m),  ω ← ω + τ Δt/(2I),  x ← x + v Δt       (kick, drift)
//! boundaries: wrap periodic directions, reinsert grains that left along x
//! F, τ ← forces(x, v)                                         (v is the half-step velocity)
//! v ← v + F Δt/(2m),  ω ← ω + τ Δt/(2I)                        (kick)
//! ```
//!
//! The closing half kick of one step and the opening one of the next are applied together
//! (`v(n+½) = v(n−½) + Δt F(n)`, the leapfrog form of the same scheme), so between steps the
//! stored velocities are the half-step ones; [`Simulation::full_step_state`] forms `v(n)`.

use crate::cells::CellList;
use crate::config::{BoundaryX, BoundaryY, Config, ObstacleShape};
use crate::history::ContactHistory;
use crate::measure::{Fields, ForceBlocks, Measurements, Profiles};
use crate::neighbors::VerletList;
use crate::observe::{Observer, ObstacleContact, ObstacleForce};
use crate::particles::{Particles, ParticlesMut};
use crate::EngineError;
use granlift_contact::{ContactLaw, NormalLaw, TangentialLaw};
use granlift_geom::{Ellipse, Obstacle as _, Point, Rectangle, Shape};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use wide::{f64x4, CmpGe, CmpLt};

/// Grain radius (d = 1).
pub const RADIUS: f64 = 0.5;
/// Grain mass.
pub const MASS: f64 = 1.0;
/// Grain moment of inertia `m d²/8`.
pub const INERTIA: f64 = 0.125;

/// A running simulation. Serialisable whole (state, generator, accumulators); deserialising
/// validates it and rebuilds its thread pool and scratch, as [`Simulation::from_checkpoint`]
/// does (the derive is `remote = "Self"`, so that the trait impls in `checkpoint.rs` can wrap
/// it).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Simulation {
    pub(crate) config: Config,
    pub(crate) law: ContactLaw,
    pub(crate) obstacle: Option<Shape>,
    pub(crate) p: Particles,
    pub(crate) cells: CellList,
    pub(crate) nlist: VerletList,
    /// Worker pool when `run.threads > 1` (not part of the state).
    #[serde(skip)]
    pub(crate) pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// Per-slab buffers of obstacle contacts when the grains are sorted into slabs.
    #[serde(skip)]
    pub(crate) obstacle_hits: Vec<Vec<crate::forces::ObstacleHit>>,
    pub(crate) nonfinite: usize,
    /// Whether the stored velocities are the half-step ones `v(n − ½)` of the leapfrog (after
    /// a step) rather than full-step `v(n)` (after construction or `particles_mut`).
    pub(crate) half_step: bool,
    /// Scratch for full-step velocities when sampling fields.
    #[serde(skip)]
    pub(crate) vfull: (Vec<f64>, Vec<f64>),
    pub(crate) rng: Pcg64,
    pub(crate) step: u64,
    pub(crate) measuring: bool,
    /// Whether the last [`Simulation::run_until`] (or its variants) stopped before the end.
    #[serde(default)]
    pub(crate) stopped_early: bool,
    pub(crate) meas: Measurements,
    pub(crate) obstacle_force: [f64; 6],
    pub(crate) inlet: Vec<u32>,
    /// `ids[k]`: the identity (initial index) of the grain stored at index `k`; the identity
    /// permutation unless `run.reorder` sorts the grains ([`crate::slabs`]).
    #[serde(default)]
    pub(crate) ids: Vec<u32>,
    /// Scratch for sorting the grains: the arrays being filled, swapped in afterwards.
    #[serde(skip)]
    pub(crate) sort_scratch: (Particles, Vec<u32>),
    /// Scratch: the grains outside the box this step.
    #[serde(skip)]
    pub(crate) exits: Vec<u32>,
    /// `m_t/Δt` for grain–grain and grain–fixed contacts (∞ when the guard is off).
    pub(crate) guard: (f64, f64),
    /// Whether an observer is attached ([`crate::observe`]): the step then records its
    /// obstacle contacts in `contact_log`.
    #[serde(skip)]
    pub(crate) observing: bool,
    /// This step's obstacle contacts, while observing.
    #[serde(skip)]
    pub(crate) contact_log: Vec<ObstacleContact>,
    /// The history law's per-contact state after the last step (empty for the viscous law).
    pub(crate) history: ContactHistory,
    /// Scratch: this step's history entries, becoming `history` at the end of the step.
    #[serde(skip)]
    pub(crate) history_writes: Vec<crate::history::Entry>,
    /// Scratch: the history entries of each slab when the grains are sorted into slabs.
    #[serde(skip)]
    pub(crate) slab_history: Vec<Vec<crate::history::Entry>>,
}

impl Simulation {
    /// Validates the configuration, places the grains (docs/model.md initial state) and computes
    /// the initial forces. A configuration that fails validation is an error naming the key:
    ///
    /// ```
    /// use granlift_engine::{Config, EngineError, Simulation};
    /// let mut cfg = Config::default();
    /// cfg.obstacle.k = 1.5;
    /// match Simulation::new(cfg) {
    ///     Err(EngineError::InvalidConfig { field, .. }) => assert_eq!(field, "obstacle.k"),
    ///     other => panic!("{other:?}"),
    /// }
    /// ```
    pub fn new(config: Config) -> Result<Self, EngineError> {
        let mut sim = Self::build(config)?;
        sim.place_initial()?;
        sim.compute_forces(false);
        Ok(sim)
    }

    /// Builds a simulation from a configuration and an explicit initial state (velocities
    /// included), skipping random placement; `system.n` is taken from the state.
    pub fn with_state(mut config: Config, state: Particles) -> Result<Self, EngineError> {
        let n = state.len();
        let lens = [
            state.y.len(),
            state.vx.len(),
            state.vy.len(),
            state.omega.len(),
            state.fx.len(),
            state.fy.len(),
            state.torque.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(EngineError::InvalidConfig {
                field: "state",
                value: format!("{n} x positions, other arrays {lens:?}"),
                reason: "all particle arrays must have the same length",
            });
        }
        if let Some(i) = (0..n).find(|&i| {
            !(state.x[i] + state.y[i] + state.vx[i] + state.vy[i] + state.omega[i]).is_finite()
        }) {
            return Err(EngineError::NonFinite {
                particle: i,
                step: 0,
                cause: "the state given has a non-finite position or velocity".into(),
            });
        }
        config.system.n = n as u64;
        let mut sim = Self::build(config)?;
        sim.p = state;
        sim.compute_forces(false);
        Ok(sim)
    }

    pub(crate) fn build(config: Config) -> Result<Self, EngineError> {
        config.validate()?;
        let c = &config.contact;
        let normal = NormalLaw::new(c.kappa, config.gamma_n()?, c.clip).map_err(|source| {
            EngineError::Contact {
                field: "contact",
                source,
            }
        })?;
        let tangential = match c.kappa_t() {
            None => TangentialLaw::new(c.gamma_t, c.mu),
            Some(kt) => TangentialLaw::with_spring(c.gamma_t, c.mu, kt),
        }
        .map_err(|source| EngineError::Contact {
            field: "contact",
            source,
        })?;
        let s = &config.system;
        let obstacle = if config.obstacle.enabled {
            let (o, c) = (&config.obstacle, Point::new(0.5 * s.lx, 0.5 * s.ly));
            Some(match o.shape {
                ObstacleShape::Ellipse => Shape::Ellipse(Ellipse::from_aspect(o.a, o.k, c, o.phi)?),
                ObstacleShape::Rectangle => {
                    Shape::Rectangle(Rectangle::from_aspect(o.a, o.k, c, o.phi)?)
                }
            })
        } else {
            None
        };
        let n = s.n as usize;
        let cells = CellList::new(
            n,
            s.lx,
            s.ly,
            2.0 * RADIUS,
            config.flow.boundary_x == BoundaryX::Periodic,
            config.flow.boundary_y == BoundaryY::Periodic,
        );
        let dt = config.run.dt;
        // Tangential effective mass: 1/m_t = Σ (1/m + R²/I) = 3/m per disk.
        let guard = if c.tangential_guard {
            (MASS / 6.0 / dt, MASS / 3.0 / dt)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let meas = Measurements {
            forces: ForceBlocks::new(config.run.block),
            fields: Fields::new(s.lx, s.ly),
            profiles: Profiles::new(config.run.profile_bins as usize),
            ..Default::default()
        };
        let mut nlist = VerletList::new(
            n,
            s.lx,
            s.ly,
            2.0 * RADIUS,
            config.run.skin,
            config.flow.boundary_x == BoundaryX::Periodic,
            config.flow.boundary_y == BoundaryY::Periodic,
            config.flow.grain_grain,
            obstacle.map(|e| (e.centre().x, e.centre().y, e.circumradius() + RADIUS)),
        );
        if config.run.reorder {
            nlist = nlist.with_slabs(n, config.run.threads as usize);
        }
        let pool = if config.run.threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(config.run.threads as usize)
                    .build()
                    .map_err(|_| EngineError::InvalidConfig {
                        field: "run.threads",
                        value: config.run.threads.to_string(),
                        reason: "could not start that many worker threads",
                    })?,
            ))
        } else {
            None
        };
        Ok(Self {
            pool,
            obstacle_hits: Vec::new(),
            nonfinite: 0,
            half_step: false,
            vfull: (vec![0.0; n], vec![0.0; n]),
            nlist,
            rng: Pcg64::seed_from_u64(s.seed),
            law: ContactLaw { normal, tangential },
            obstacle,
            p: Particles::zeroed(n),
            cells,
            step: 0,
            measuring: false,
            stopped_early: false,
            meas,
            obstacle_force: [0.0; 6],
            inlet: Vec::with_capacity(n),
            ids: (0..n as u32).collect(),
            sort_scratch: Default::default(),
            exits: Vec::new(),
            guard,
            observing: false,
            contact_log: Vec::new(),
            history: ContactHistory::default(),
            history_writes: Vec::new(),
            slab_history: Vec::new(),
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }
    /// The grains, in storage order: grain `k` here is the one with identity `ids()[k]`
    /// (the same unless `run.reorder` sorts them). Velocities are the half-step ones between
    /// steps ([`Simulation::full_step_state`] gives full-step ones, in identity order).
    pub fn particles(&self) -> &Particles {
        &self.p
    }
    /// The identity (index in the initial state) of each stored grain: `ids()[k]` for grain
    /// `k` of [`Simulation::particles`].
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }
    /// The grains' positions and velocities (full-step), mutably and in storage order, e.g.
    /// to set velocities before a run; their number is fixed. Call
    /// [`Simulation::refresh_forces`] after changing them (the next step otherwise starts
    /// from the forces of the old state).
    pub fn particles_mut(&mut self) -> ParticlesMut<'_> {
        self.make_full_step();
        self.nlist.invalidate();
        let p = &mut self.p;
        ParticlesMut {
            x: &mut p.x,
            y: &mut p.y,
            vx: &mut p.vx,
            vy: &mut p.vy,
            omega: &mut p.omega,
        }
    }
    /// Recomputes the forces for the current state.
    pub fn refresh_forces(&mut self) {
        self.nlist.invalidate();
        self.compute_forces(false);
    }
    /// The number of contacts whose tangential history the `"hooke_history"` law holds (those
    /// that touched at the last step); 0 for the `"hooke"` law.
    pub fn history_contacts(&self) -> usize {
        self.history.len()
    }
    /// The obstacle's shape, if there is an obstacle (`obstacle.shape`).
    pub fn obstacle_shape(&self) -> Option<&Shape> {
        self.obstacle.as_ref()
    }
    /// The obstacle if it is the ellipse (`obstacle.shape = "ellipse"`, the default).
    pub fn obstacle(&self) -> Option<&Ellipse> {
        self.obstacle.as_ref().and_then(Shape::as_ellipse)
    }
    /// The contact law in force.
    pub fn law(&self) -> &ContactLaw {
        &self.law
    }
    /// The threads this simulation steps on (its pool's, `run.threads`; 1 without a pool).
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Neighbour-list rebuilds so far.
    pub fn neighbor_rebuilds(&self) -> u64 {
        self.nlist.rebuilds
    }
    /// The accumulators.
    pub fn measurements(&self) -> &Measurements {
        &self.meas
    }
    /// Force on the obstacle at the last force evaluation: `[fx, fy, fx_n, fy_n, fx_t, fy_t]`.
    pub fn obstacle_force(&self) -> [f64; 6] {
        self.obstacle_force
    }
    /// [`Simulation::obstacle_force`] with its components named.
    pub fn obstacle_forces(&self) -> ObstacleForce {
        self.obstacle_force.into()
    }
    /// Whether the steps are measured (the measurement phase of a run).
    pub fn is_measuring(&self) -> bool {
        self.measuring
    }

    /// Switches measurement on or off (the thermalization phase runs with it off).
    pub fn set_measuring(&mut self, on: bool) {
        self.measuring = on;
    }

    /// Total kinetic energy (translational and rotational).
    pub fn kinetic_energy(&self) -> f64 {
        let s = self.full_step_state();
        (0..s.len())
            .map(|i| {
                0.5 * MASS * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i])
                    + 0.5 * INERTIA * s.omega[i] * s.omega[i]
            })
            .sum()
    }

    /// Total momentum `(Σ m vx, Σ m vy)` (full-step velocities).
    pub fn momentum(&self) -> (f64, f64) {
        let s = self.full_step_state();
        (
            s.vx.iter().sum::<f64>() * MASS,
            s.vy.iter().sum::<f64>() * MASS,
        )
    }

    /// The state with full-step velocities `v(n) = v(n − ½) + Δt/2 · F(n)/m` (and likewise ω):
    /// what a snapshot or an energy should use. [`Simulation::particles`] holds the leapfrog's
    /// half-step velocities between steps. Grains are in identity order (grain `i` is the
    /// `i`-th of the initial state), whatever the storage order. Allocates a copy.
    pub fn full_step_state(&self) -> Particles {
        let mut s = self.p.clone();
        if self.half_step {
            let h = 0.5 * self.config.run.dt;
            half_kick(&mut s, h / MASS, h / INERTIA);
        }
        if self.ids.iter().enumerate().all(|(k, &id)| k == id as usize) {
            return s;
        }
        let mut out = s.clone();
        for (k, &id) in self.ids.iter().enumerate() {
            let id = id as usize;
            out.x[id] = s.x[k];
            out.y[id] = s.y[k];
            out.vx[id] = s.vx[k];
            out.vy[id] = s.vy[k];
            out.omega[id] = s.omega[k];
            out.fx[id] = s.fx[k];
            out.fy[id] = s.fy[k];
            out.torque[id] = s.torque[k];
        }
        out
    }

    /// Turns the stored half-step velocities into full-step ones.
    fn make_full_step(&mut self) {
        if self.half_step {
            let h = 0.5 * self.config.run.dt;
            half_kick(&mut self.p, h / MASS, h / INERTIA);
            self.half_step = false;
        }
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), EngineError> {
        match self.pool.clone() {
            // Entering the pool costs a hand-over between threads; `advance` enters it once
            // for many steps.
            Some(pool) if rayon::current_thread_index().is_none() => {
                pool.install(|| self.step_here())
            }
            _ => self.step_here(),
        }
    }

    /// One step on the current thread (inside the pool when there is one).
    fn step_here(&mut self) -> Result<(), EngineError> {
        let dt = self.config.run.dt;
        let h = 0.5 * dt;
        let hi = h / INERTIA;
        self.step_body(dt, h, hi, self.pool.is_some());
        let ok = self.nonfinite == 0;
        self.step += 1;
        if !ok {
            let p = &self.p;
            let particle = (0..p.len())
                .find(|&i| !(p.vx[i] + p.vy[i] + p.omega[i] + p.x[i] + p.y[i]).is_finite())
                .map_or(0, |i| self.ids.get(i).map_or(i, |&id| id as usize));
            return Err(EngineError::NonFinite {
                particle,
                step: self.step,
                cause: likely_cause(&self.config),
            });
        }
        if self.measuring {
            self.meas.steps += 1;
            let f = self.obstacle_force;
            self.meas.forces.push(&f, self.step);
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
    /// needed ([`Simulation::full_step_state`], field sampling).
    fn step_body(&mut self, dt: f64, h: f64, hi: f64, parallel: bool) {
        if !self.half_step {
            // v(n − ½) = v(n) − Δt/2 F(n).
            half_kick(&mut self.p, -h, -hi);
            self.half_step = true;
        }
        let cfg = &self.config;
        let c = DriftParams {
            h: dt,
            hi: 2.0 * hi,
            dt,
            lx: cfg.system.lx,
            ly: cfg.system.ly,
            px: cfg.flow.boundary_x == BoundaryX::Periodic,
            py: cfg.flow.boundary_y == BoundaryY::Periodic,
        };
        let lanes = Lanes::new(&mut self.p);
        let (outside, vmax2, bad) = if self.nlist.bounds.is_empty() {
            for_lanes(lanes, parallel, &|l| kick_drift(l, c))
        } else {
            // One slab per thread, the same slab on the same thread in every phase.
            crate::slabs::over_slabs(
                lanes,
                &self.nlist.bounds,
                0,
                parallel,
                &|_, l| kick_drift(l, c),
                &|a, b| (a.0 + b.0, a.1.max(b.1), a.2 + b.2),
            )
        };
        self.nonfinite = bad;
        self.nlist.add_displacement_bound(dt * vmax2.sqrt());
        if outside > 0 {
            self.apply_boundaries();
        }
        self.add_forces(parallel, true);
    }

    fn sample_fields(&mut self) {
        let p = &self.p;
        let h = if self.half_step {
            0.5 * self.config.run.dt / MASS
        } else {
            0.0
        };
        let (wx, wy) = (&mut self.vfull.0, &mut self.vfull.1);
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

    /// Runs `steps` steps, calling `progress(k)` with the number of steps just taken, every
    /// 1000 steps.
    pub fn advance(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), EngineError> {
        self.advance_until(steps, progress, &|| false).map(|_| ())
    }

    /// Runs up to `steps` steps, calling `progress(k)` with the number of steps just taken
    /// every 1000 steps and asking `stop()` after every step, so that a stop is honoured
    /// within one step however long a step takes; returns the number of steps taken (fewer
    /// than `steps` when `stop` said so).
    pub fn advance_until(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<u64, EngineError> {
        self.advance_hooked(steps, progress, stop, &mut [], &mut [])
    }

    /// Runs `steps` steps with `observers` watching each ([`crate::observe`]: its obstacle
    /// contacts, the blocks it closes, the step); measured or not as
    /// [`Simulation::set_measuring`] says.
    ///
    /// ```
    /// use granlift_engine::{observe::Observer, Config, Simulation};
    /// struct Steps(u64);
    /// impl Observer for Steps {
    ///     fn on_step(&mut self, _: &Simulation) {
    ///         self.0 += 1;
    ///     }
    /// }
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (200, 30.0, 30.0, 3.0);
    /// let mut sim = Simulation::new(cfg)?;
    /// let mut count = Steps(0);
    /// sim.advance_observed(50, &mut [&mut count])?;
    /// assert_eq!((count.0, sim.steps()), (50, 50));
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn advance_observed(
        &mut self,
        steps: u64,
        observers: &mut [&mut dyn Observer],
    ) -> Result<(), EngineError> {
        self.advance_hooked(steps, &mut |_| {}, &|| false, &mut [], observers)
            .map(|_| ())
    }

    /// [`Simulation::advance_until`], also calling each hook at every step count that is a
    /// multiple of its interval (a hook that returns `false` stops the run too) and the
    /// observers after every step.
    fn advance_hooked(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        self.observing = !observers.is_empty();
        self.contact_log.clear();
        // The flag is cleared on every way out, errors included.
        let r = self.advance_loop(steps, progress, stop, hooks, observers);
        self.observing = false;
        r
    }

    /// The loop of [`Simulation::advance_hooked`], in blocks of up to 1000 steps.
    fn advance_loop(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        let pool = self.pool.clone();
        let mut done = 0;
        while done < steps {
            let mut k = (steps - done).min(1000);
            for h in hooks.iter().filter(|h| h.every > 0) {
                k = k.min(h.every - self.step % h.every);
            }
            let taken = match &pool {
                Some(pool) if !self.nlist.bounds.is_empty() => pool.install(|| {
                    crate::slabs::keeping_workers_awake(|| self.steps_here(k, stop, observers))
                })?,
                // Enter the pool once per 1000 steps: the hand-over between threads is not free.
                Some(pool) => pool.install(|| self.steps_here(k, stop, observers))?,
                None => self.steps_here(k, stop, observers)?,
            };
            done += taken;
            progress(taken);
            let mut go_on = true;
            for h in hooks.iter_mut() {
                go_on &= h.at(self);
            }
            if !go_on || taken < k || (done < steps && stop()) {
                break;
            }
        }
        Ok(done)
    }

    /// Up to `k` steps, fewer if `stop()` says so after one; the number taken.
    fn steps_here(
        &mut self,
        k: u64,
        stop: &(dyn Fn() -> bool + Sync),
        observers: &mut [&mut dyn Observer],
    ) -> Result<u64, EngineError> {
        for i in 0..k {
            let blocks = self.meas.forces.blocks.len();
            self.step_here()?;
            if !observers.is_empty() {
                let mut log = std::mem::take(&mut self.contact_log);
                for c in &mut log {
                    c.step = self.step;
                }
                crate::observe::notify(self, observers, &log, blocks);
                log.clear();
                self.contact_log = log;
            }
            if i + 1 < k && stop() {
                return Ok(i + 1);
            }
        }
        Ok(k)
    }

    /// The full run of the configuration: `run.thermal_steps` unmeasured, then
    /// `run.measure_steps` measured. Returns the wall time spent stepping, in seconds.
    ///
    /// ```
    /// use granlift_engine::{Config, Simulation};
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (300, 36.0, 30.0, 4.0);
    /// (cfg.run.thermal_steps, cfg.run.measure_steps, cfg.run.block) = (200, 1_000, 250);
    /// let mut sim = Simulation::new(cfg)?;
    /// let wall = sim.run(&mut |_| {})?;
    /// let s = sim.summary(wall)?;
    /// assert_eq!((s.steps, s.measured_steps, s.lift.n_blocks), (1_200, 1_000, 4));
    /// assert!(s.lift.mean.is_some() && s.valid);
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn run(&mut self, progress: &mut dyn FnMut(u64)) -> Result<f64, EngineError> {
        self.run_until(progress, &|| false).map(|(wall, _)| wall)
    }

    /// [`Simulation::run`], but `stop()` is asked after every step; returns the wall time and
    /// whether the run was stopped early (its accumulators then hold what was measured so far,
    /// and [`Simulation::summary`] reduces those).
    pub fn run_until(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(f64, bool), EngineError> {
        self.run_with(progress, stop, &mut [])
    }

    /// [`Simulation::run_until`], also calling `frame(self)` before the first step and then at
    /// every step count that is a multiple of `every` (thermalisation included; `every = 0`:
    /// never), e.g. to write the grains for a movie. A frame that returns `false` stops the
    /// run as `stop()` does.
    pub fn run_with_frames(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        every: u64,
        frame: &mut dyn FnMut(&Simulation) -> bool,
    ) -> Result<(f64, bool), EngineError> {
        self.run_with(progress, stop, &mut [Every { every, call: frame }])
    }

    /// The run of the configuration from where this simulation stands: thermalisation while
    /// fewer than `run.thermal_steps` steps are taken, then measurement up to
    /// `run.measure_steps` measured steps, so that a simulation restored from a checkpoint
    /// ([`Simulation::from_checkpoint`]) finishes the run it was part of. Each hook is called
    /// at every step count that is a multiple of its interval, and before the first step of a
    /// run that starts at step 0; a hook that returns `false` stops the run as `stop()` does.
    /// Returns the wall time spent and whether the run stopped before its end.
    pub fn run_with(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
    ) -> Result<(f64, bool), EngineError> {
        self.run_observed(progress, stop, hooks, &mut [])
    }

    /// [`Simulation::run_with`] with `observers` watching every step ([`crate::observe`]).
    pub fn run_observed(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<(f64, bool), EngineError> {
        let start = std::time::Instant::now();
        let (thermal, measure) = (self.config.run.thermal_steps, self.config.run.measure_steps);
        let thermal_left = thermal.saturating_sub(self.step);
        let measure_left = measure.saturating_sub(self.meas.steps);
        let mut stopped = false;
        if self.step == 0 {
            for h in hooks.iter_mut() {
                stopped |= !h.at(self);
            }
        }
        if !stopped && thermal_left > 0 {
            self.set_measuring(false);
            stopped =
                self.advance_hooked(thermal_left, progress, stop, hooks, observers)? < thermal_left;
        }
        if !stopped && measure_left > 0 {
            self.set_measuring(true);
            stopped =
                self.advance_hooked(measure_left, progress, stop, hooks, observers)? < measure_left;
        }
        self.set_measuring(false);
        self.stopped_early = stopped;
        Ok((start.elapsed().as_secs_f64(), stopped))
    }
}

/// A hook of [`Simulation::run_with`]: `call` at every step count that is a multiple of
/// `every` (0: never).
pub struct Every<'a> {
    /// The interval in steps.
    pub every: u64,
    /// The callback; `false` stops the run.
    pub call: &'a mut dyn FnMut(&Simulation) -> bool,
}

impl Every<'_> {
    /// Calls the hook if it is due at the current step; whether to go on.
    fn at(&mut self, sim: &Simulation) -> bool {
        if self.every > 0 && sim.step % self.every == 0 {
            (self.call)(sim)
        } else {
            true
        }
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

/// `v += hv F`, `ω += hw τ` for every grain: the half kick that converts between the stored
/// half-step velocities and full-step ones (negative factors go back).
fn half_kick(p: &mut Particles, hv: f64, hw: f64) {
    for i in 0..p.len() {
        p.vx[i] += hv * p.fx[i];
        p.vy[i] += hv * p.fy[i];
        p.omega[i] += hw * p.torque[i];
    }
}

/// The per-grain arrays the integrator touches, as slices of one length, so that a range of
/// grains can be split off for another thread ([`Lanes::split`]).
pub(crate) struct Lanes<'a> {
    x: &'a mut [f64],
    y: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    om: &'a mut [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    tq: &'a mut [f64],
}

impl<'a> Lanes<'a> {
    fn new(p: &'a mut Particles) -> Self {
        let n = p.x.len();
        Lanes {
            x: &mut p.x[..n],
            y: &mut p.y[..n],
            vx: &mut p.vx[..n],
            vy: &mut p.vy[..n],
            om: &mut p.omega[..n],
            fx: &mut p.fx[..n],
            fy: &mut p.fy[..n],
            tq: &mut p.torque[..n],
        }
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    fn split(self, mid: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at_mut(mid);
        let (y0, y1) = self.y.split_at_mut(mid);
        let (vx0, vx1) = self.vx.split_at_mut(mid);
        let (vy0, vy1) = self.vy.split_at_mut(mid);
        let (om0, om1) = self.om.split_at_mut(mid);
        let (fx0, fx1) = self.fx.split_at_mut(mid);
        let (fy0, fy1) = self.fy.split_at_mut(mid);
        let (tq0, tq1) = self.tq.split_at_mut(mid);
        (
            Lanes {
                x: x0,
                y: y0,
                vx: vx0,
                vy: vy0,
                om: om0,
                fx: fx0,
                fy: fy0,
                tq: tq0,
            },
            Lanes {
                x: x1,
                y: y1,
                vx: vx1,
                vy: vy1,
                om: om1,
                fx: fx1,
                fy: fy1,
                tq: tq1,
            },
        )
    }
}

impl crate::slabs::Piece for Lanes<'_> {
    fn split(self, _slabs: usize, grains: usize) -> (Self, Self) {
        Lanes::split(self, grains)
    }
}

/// Constants of one kick–drift.
#[derive(Clone, Copy)]
struct DriftParams {
    h: f64,
    hi: f64,
    dt: f64,
    lx: f64,
    ly: f64,
    px: bool,
    py: bool,
}

/// Grains per task when the integrator runs on several threads.
const LANE_CHUNK: usize = 4096;

/// Applies `f` to `lanes` split into pieces of at most [`LANE_CHUNK`] grains, on the current
/// rayon pool when `parallel`, and combines what it returns: counts are added, the second
/// value maximised. Every grain gets the same arithmetic either way, and neither an integer sum
/// nor a maximum depends on the order, so the result is bit-identical whatever the thread count.
fn for_lanes(
    lanes: Lanes<'_>,
    parallel: bool,
    f: &(impl Fn(Lanes<'_>) -> (usize, f64, usize) + Sync),
) -> (usize, f64, usize) {
    let n = lanes.len();
    if !parallel || n <= LANE_CHUNK {
        return f(lanes);
    }
    let mid = (n / 2).div_ceil(LANE_CHUNK) * LANE_CHUNK;
    let (a, b) = lanes.split(mid.min(n));
    let (ra, rb) = rayon::join(|| for_lanes(a, parallel, f), || for_lanes(b, parallel, f));
    (ra.0 + rb.0, ra.1.max(rb.1), ra.2 + rb.2)
}

/// First half kick, drift and wrap of the periodic directions on one range of grains.
/// Returns the number of grains that left a non-periodic edge (to be reinserted), the
/// largest squared drift speed (for the neighbour list's displacement bound) and whether a
/// velocity became non-finite (1) or not (0).
fn kick_drift(l: Lanes<'_>, c: DriftParams) -> (usize, f64, usize) {
    match (c.px, c.py) {
        (false, false) => kick_drift_in::<false, false>(l, c),
        (false, true) => kick_drift_in::<false, true>(l, c),
        (true, false) => kick_drift_in::<true, false>(l, c),
        (true, true) => kick_drift_in::<true, true>(l, c),
    }
}

/// [`kick_drift`] for fixed periodicity: one pass over the arrays, so that each grain's eight
/// values are loaded and stored once per step, four grains at a time in explicit SIMD
/// (`wide`, portable SSE2 here). The compiler does not vectorise the fused loop by itself, and
/// with the five separate loops it does vectorise the whole step took 107 instructions per
/// particle-step against 99 with this pass (callgrind, docs/performance.md step 11).
/// Each lane gets exactly the scalar arithmetic (no fused multiply–add), so the results are
/// those of a plain loop, whatever the SIMD width. The forces are read here for the last time,
/// so they are zeroed for the next evaluation in the same pass.
#[inline(always)]
fn kick_drift_in<const PX: bool, const PY: bool>(
    l: Lanes<'_>,
    c: DriftParams,
) -> (usize, f64, usize) {
    let mut acc = DriftAcc::default();
    let n = l.len();
    let full = n - n % 4;
    let (x, y, vx, vy) = (&mut l.x[..n], &mut l.y[..n], &mut l.vx[..n], &mut l.vy[..n]);
    let (om, fx, fy, tq) = (
        &mut l.om[..n],
        &mut l.fx[..n],
        &mut l.fy[..n],
        &mut l.tq[..n],
    );
    let groups = x[..full]
        .chunks_exact_mut(4)
        .zip(y[..full].chunks_exact_mut(4))
        .zip(vx[..full].chunks_exact_mut(4))
        .zip(vy[..full].chunks_exact_mut(4))
        .zip(om[..full].chunks_exact_mut(4))
        .zip(fx[..full].chunks_exact_mut(4))
        .zip(fy[..full].chunks_exact_mut(4))
        .zip(tq[..full].chunks_exact_mut(4));
    for (((((((x, y), vx), vy), om), fx), fy), tq) in groups {
        let g = kick_drift4::<PX, PY>(
            [ld(x), ld(y), ld(vx), ld(vy), ld(om), ld(fx), ld(fy), ld(tq)],
            c,
            &mut acc,
        );
        st(x, g[0]);
        st(y, g[1]);
        st(vx, g[2]);
        st(vy, g[3]);
        st(om, g[4]);
        let zero = f64x4::ZERO;
        st(fx, zero);
        st(fy, zero);
        st(tq, zero);
    }
    // The last n mod 4 grains, padded with grains at rest at the origin (which neither leave
    // nor move).
    if full < n {
        let arrays: [&mut [f64]; 8] = [
            &mut x[full..],
            &mut y[full..],
            &mut vx[full..],
            &mut vy[full..],
            &mut om[full..],
            &mut fx[full..],
            &mut fy[full..],
            &mut tq[full..],
        ];
        let mut g = [f64x4::ZERO; 8];
        for (v, a) in g.iter_mut().zip(arrays.iter()) {
            let mut t = [0.0f64; 4];
            t[..a.len()].copy_from_slice(a);
            *v = f64x4::new(t);
        }
        let new = kick_drift4::<PX, PY>(g, c, &mut acc);
        for (k, a) in arrays.into_iter().enumerate() {
            let v = if k < 5 { new[k] } else { f64x4::ZERO };
            let m = a.len();
            a.copy_from_slice(&v.to_array()[..m]);
        }
    }
    let vmax2 = acc.vmax2.to_array().iter().fold(0.0f64, |a, &b| a.max(b));
    let bad = acc.check.reduce_add().is_nan() as usize;
    (acc.out.reduce_add() as usize, vmax2, bad)
}

/// Four consecutive values as one SIMD vector.
#[inline(always)]
fn ld(s: &[f64]) -> f64x4 {
    f64x4::new([s[0], s[1], s[2], s[3]])
}

/// Stores a SIMD vector into four consecutive values.
#[inline(always)]
fn st(s: &mut [f64], v: f64x4) {
    s[..4].copy_from_slice(&v.to_array());
}

/// Per-lane accumulators of [`kick_drift4`].
#[derive(Default)]
struct DriftAcc {
    vmax2: f64x4,
    /// `(vx + vy + ω) · 0` is ±0 when the three are finite and NaN otherwise (or when their
    /// sum overflows, which is as fatal), so this sum is NaN exactly when some grain's
    /// velocity is not finite.
    check: f64x4,
    /// Grains outside the box along a non-periodic direction (exact small integers).
    out: f64x4,
}

/// Kick, drift, wrap and the checks of four grains: takes `x, y, vx, vy, ω, fx, fy, τ`, one
/// SIMD vector each, and returns the new `x, y, vx, vy, ω` (the forces are to be zeroed). By
/// value, so that the eight vectors stay in registers.
#[inline(always)]
fn kick_drift4<const PX: bool, const PY: bool>(
    [x, y, vx, vy, om, fx, fy, tq]: [f64x4; 8],
    c: DriftParams,
    acc: &mut DriftAcc,
) -> [f64x4; 5] {
    let (h, hi, dt) = (f64x4::splat(c.h), f64x4::splat(c.hi), f64x4::splat(c.dt));
    let zero = f64x4::ZERO;
    let (lx, ly) = (f64x4::splat(c.lx), f64x4::splat(c.ly));
    let u = vx + h * fx;
    let v = vy + h * fy;
    let w = om + hi * tq;
    let xi = x + dt * u;
    let yi = y + dt * v;
    acc.vmax2 = acc.vmax2.fast_max(u * u + v * v);
    acc.check += (u + v + w) * zero;
    let one = f64x4::ONE;
    let xn = if PX {
        wrap4(xi, lx)
    } else {
        acc.out += (xi.cmp_lt(zero) | xi.cmp_ge(lx)).blend(one, zero);
        xi
    };
    let yn = if PY {
        wrap4(yi, ly)
    } else {
        acc.out += (yi.cmp_lt(zero) | yi.cmp_ge(ly)).blend(one, zero);
        yi
    };
    [xn, yn, u, v, w]
}

/// Wraps coordinates that left `[0, l)` by less than `l` back into it, lane by lane, as
/// selects rather than branches.
#[inline(always)]
fn wrap4(v: f64x4, l: f64x4) -> f64x4 {
    let zero = f64x4::ZERO;
    let w = v + v.cmp_lt(zero).blend(l, zero) - v.cmp_ge(l).blend(l, zero);
    // v + l can round up to l for tiny negative v.
    w.cmp_ge(l).blend(zero, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grain with nothing to touch flies straight: its velocity and spin keep their bits
    /// and its position after n steps is x₀ + n v Δt (wrapped into the periodic box), the
    /// closed form the stepped sum must reproduce to rounding.
    #[test]
    fn free_flight_is_the_closed_form() {
        let mut cfg = Config::default();
        cfg.obstacle.enabled = false;
        cfg.flow.grain_grain = false;
        cfg.flow.boundary_x = BoundaryX::Periodic;
        cfg.flow.boundary_y = BoundaryY::Periodic;
        let mut p = Particles::zeroed(1);
        (p.x[0], p.y[0], p.vx[0], p.vy[0], p.omega[0]) = (3.0, 4.0, 7.3, -2.9, 1.5);
        let mut sim = Simulation::with_state(cfg, p).unwrap();
        let n = 5000;
        sim.advance(n, &mut |_| {}).unwrap();
        let q = sim.full_step_state();
        assert_eq!((q.vx[0], q.vy[0], q.omega[0]), (7.3, -2.9, 1.5));
        let (l, t) = (sim.config().system.lx, n as f64 * sim.config().run.dt);
        let want_x = (3.0 + 7.3 * t).rem_euclid(l);
        let want_y = (4.0 - 2.9 * t).rem_euclid(sim.config().system.ly);
        assert!((q.x[0] - want_x).abs() < 1e-9, "{} vs {want_x}", q.x[0]);
        assert!((q.y[0] - want_y).abs() < 1e-9, "{} vs {want_y}", q.y[0]);
    }
}
