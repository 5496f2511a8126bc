//! The driver: [`Simulation`], the one owner of a run's parts and the one `impl Simulation`
//! of the engine (tests/engine_layers.rs).
//!
//! A [`Simulation`] is its configuration and the parts, each in its own module with its
//! invariants: the scene (obstacle, contact law; derived from the configuration,
//! `crate::scene`), the state (grains, identities, generator, step counter, per-contact
//! history, `crate::state`), the neighbour bookkeeping (the Verlet list, its cells, slabs and
//! bands, `crate::neighbors`), the ballistic scheme's bookkeeping, the measurements
//! ([`crate::measure`]) and the step's buffers, which a checkpoint does not keep. It builds
//! them, lends them to the step as explicit parts (`crate::stepping::Parts`), to the
//! summary, to the checkpoint (which keeps the state only; the driver assembles a restored
//! simulation), and runs the loops over steps: progress, the stop check, hooks every K steps
//! ([`Every`]) and the observers ([`observer`]: the `Observer` trait, which sees the whole
//! simulation after each step, and the built-in accumulators as observers).

mod hooks;
pub mod observer;

pub use hooks::Every;
pub use observer::Observer;

use crate::config::Config;
use crate::measure::observe::ObstacleForce;
use crate::measure::{Fields, ForceBlocks, Measurements, Profiles};
use crate::neighbors::VerletList;
use crate::scene::Scene;
use crate::state::grain::{INERTIA, MASS, RADIUS};
use crate::state::particles::{Particles, ParticlesMut};
use crate::state::State;
use crate::stepping::ballistic::{Ballistic, BallisticStats};
use crate::stepping::kick_drift::half_kick;
use crate::stepping::{Parts, Scratch};
use crate::EngineError;
use granlift_contact::Law;
use granlift_geom::{Ellipse, Obstacle as _, Shape};

/// A running simulation. Saved and restored through [`Simulation::checkpoint`] and
/// [`Simulation::from_checkpoint`], which keep its state only (docs/outputs.md,
/// "Checkpoints") and rebuild the rest.
#[derive(Debug, Clone)]
pub struct Simulation {
    pub(crate) config: Config,
    /// Obstacle and contact law, built from `config` ([`crate::scene`]).
    pub(crate) scene: Scene,
    /// Grains, identities, generator, step counter, history ([`crate::state`]).
    pub(crate) state: State,
    /// The neighbour list with its cells, slabs and bands ([`crate::neighbors`]); its pair
    /// order fixes the order of the force sums, so a checkpoint keeps what it follows from.
    pub(crate) nlist: VerletList,
    /// Who is stepped under `run.ballistic`, and the ballistic grains' references
    /// ([`crate::stepping::ballistic`]).
    pub(crate) ballistic: Ballistic,
    /// The accumulators ([`crate::measure`]).
    pub(crate) meas: Measurements,
    /// Whether the steps are measured (the measurement phase of a run).
    pub(crate) measuring: bool,
    /// Whether the last [`Simulation::run_until`] (or its variants) stopped before the end.
    pub(crate) stopped_early: bool,
    /// The thread pool and the buffers a step reuses: not state, rebuilt on restore.
    pub(crate) scratch: Scratch,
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
        crate::scene::boundaries::place_initial(&sim.config, &sim.scene, &mut sim.state)?;
        sim.parts().compute_forces(false);
        Ok(sim)
    }

    /// Builds a simulation from a configuration and an explicit initial state (velocities
    /// included), skipping random placement; `system.n` is taken from the state. Grain `k`
    /// of `state` has identity `k`; under the ballistic scheme (the default) the grains are
    /// sorted by cell already when this returns, so read them through [`Simulation::ids`] or
    /// [`Simulation::full_step_state`] (identity order), not by storage slot.
    pub fn with_state(mut config: Config, state: Particles) -> Result<Self, EngineError> {
        let n = state.len();
        let lens = state.lens();
        if lens.iter().any(|&l| l != n) {
            return Err(EngineError::InvalidConfig {
                field: "state",
                value: format!("{n} x positions, other arrays {:?}", &lens[1..]),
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
        sim.state.p = state;
        sim.parts().compute_forces(false);
        Ok(sim)
    }

    pub(crate) fn build(config: Config) -> Result<Self, EngineError> {
        config.validate()?;
        let scene = Scene::new(&config)?;
        let s = &config.system;
        let n = s.n as usize;
        let meas = Measurements {
            forces: ForceBlocks::new(config.run.block),
            fields: Fields::new(s.lx, s.ly),
            profiles: Profiles::new(config.run.profile_bins as usize),
            ..Default::default()
        };
        let obstacle = scene.obstacle();
        let edges = crate::scene::boundary::Edges::of(&config);
        let mut nlist = VerletList::new(
            n,
            s.lx,
            s.ly,
            2.0 * RADIUS,
            config.run.skin,
            edges.x.periodic,
            edges.y.periodic,
            config.flow.grain_grain,
            obstacle.map(|e| (e.centre().x, e.centre().y, e.circumradius() + RADIUS)),
        );
        if config.run.reorder {
            nlist = nlist.with_slabs(n, config.run.threads as usize);
        } else if config.run.ballistic {
            // The ballistic scheme's references are the positions at every rebuild.
            nlist.positions_kept_elsewhere();
        }
        Ok(Self {
            scratch: Scratch::new(&config)?,
            state: State::new(n, s.seed),
            scene,
            nlist,
            ballistic: Ballistic::new(n),
            meas,
            measuring: false,
            stopped_early: false,
            config,
        })
    }

    /// The parts a step reads and writes, borrowed apart ([`crate::stepping::Parts`]).
    pub(crate) fn parts(&mut self) -> Parts<'_> {
        Parts {
            config: &self.config,
            scene: &self.scene,
            state: &mut self.state,
            nlist: &mut self.nlist,
            ballistic: &mut self.ballistic,
            meas: &mut self.meas,
            scratch: &mut self.scratch,
            measuring: self.measuring,
        }
    }

    /// Writes every ballistic grain's current position into the stored state
    /// ([`crate::stepping::materialise_all`]).
    pub(crate) fn materialise_all(&mut self) {
        crate::stepping::materialise_all(
            &self.config,
            &self.nlist,
            &mut self.ballistic,
            &mut self.state,
        );
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }
    /// The grains, in storage order: grain `k` here is the one with identity `ids()[k]`
    /// (the ballistic scheme, the default, and `run.reorder` sort the grains by cell at every
    /// neighbour-list rebuild, the first one included; the stepped scheme keeps them in
    /// identity order). Velocities are the half-step ones between
    /// steps ([`Simulation::full_step_state`] gives full-step ones, in identity order).
    pub fn particles(&self) -> &Particles {
        &self.state.p
    }
    /// The identity (index in the initial state) of each stored grain: `ids()[k]` for grain
    /// `k` of [`Simulation::particles`].
    pub fn ids(&self) -> &[u32] {
        &self.state.ids
    }
    /// The grains' positions and velocities (full-step), mutably and in storage order
    /// ([`Simulation::ids`] names them; sorted by cell under the ballistic scheme), e.g.
    /// to set velocities before a run; their number is fixed. Call
    /// [`Simulation::refresh_forces`] after changing them (the next step otherwise starts
    /// from the forces of the old state).
    pub fn particles_mut(&mut self) -> ParticlesMut<'_> {
        crate::stepping::make_full_step(&mut self.state, self.config.run.dt);
        self.nlist.invalidate();
        // The stored positions are current (every public call leaves them so); the edits
        // void the ballistic references.
        self.ballistic.disengage();
        let p = &mut self.state.p;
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
        self.parts().compute_forces(false);
    }
    /// The number of contacts whose tangential history a history law holds (those that
    /// touched at the last step); 0 for a law without history.
    pub fn history_contacts(&self) -> usize {
        self.state.history.len()
    }
    /// The obstacle's shape, if there is an obstacle (`obstacle.shape`).
    pub fn obstacle_shape(&self) -> Option<&Shape> {
        self.scene.obstacle()
    }
    /// The obstacle if it is the ellipse (`obstacle.shape = "ellipse"`, the default); `None` for
    /// any other shape: [`Simulation::obstacle_shape`] gives every shape.
    pub fn obstacle(&self) -> Option<&Ellipse> {
        self.scene.obstacle().and_then(Shape::as_ellipse)
    }
    /// The contact law in force, with its parameters (`law.params()`).
    pub fn law(&self) -> &Law {
        self.scene.law()
    }
    /// The threads this simulation steps on (its pool's, `run.threads`; 1 without a pool).
    pub fn threads(&self) -> usize {
        self.scratch.threads()
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.step
    }
    /// What the ballistic scheme stepped and checked, per step, over this simulation's steps
    /// (kept through checkpoints; zero when it did not run, `run.ballistic`).
    pub fn ballistic_stats(&self) -> BallisticStats {
        self.ballistic.stats(self.state.p.len())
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
        self.state.obstacle_force
    }
    /// [`Simulation::obstacle_force`] with its components named.
    pub fn obstacle_forces(&self) -> ObstacleForce {
        self.state.obstacle_force.into()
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
        let mut s = self.state.p.clone();
        if self.state.half_step {
            let h = 0.5 * self.config.run.dt;
            half_kick(&mut s, h / MASS, h / INERTIA);
        }
        if self
            .state
            .ids
            .iter()
            .enumerate()
            .all(|(k, &id)| k == id as usize)
        {
            return s;
        }
        // The state's invariant: `ids` is a permutation (`State::check`).
        s.in_identity_order(&self.state.ids).unwrap_or(s)
    }

    /// Elastic energy of all current contacts (grain–grain, grain–obstacle and grain–wall),
    /// each by the contact law's [`granlift_contact::Model::energy`] (`½ κ δ²` for the linear
    /// laws, plus `½ κ_t |ξ|²` of the tangential spring of a history law, with the
    /// displacement stored for the contact; `hertz_history`: `(2/5) κ √R_eff δ^{5/2}` plus
    /// `½ κ_t √(δ R_eff) |ξ|²`), for conservation checks. Builds a cell list of its own.
    pub fn potential_energy(&self) -> f64 {
        crate::stepping::forces::potential_energy(&self.config, &self.scene, &self.state)
    }

    /// The grain–grain pairs `(min, max)` of storage slots ([`Simulation::particles`]; their
    /// identities are [`Simulation::ids`]) that the force loop treats as touching at the
    /// current positions, as found through the neighbour list (listed pairs plus the fresh
    /// grains' pairs), sorted. A diagnostic for tests against a brute-force search; allocates.
    pub fn touching_pairs(&self) -> Vec<(usize, usize)> {
        crate::stepping::forces::touching_pairs(&self.config, &self.state, &self.nlist)
    }

    /// Reduces the accumulators to the summary; `wall_seconds` is the stepping time.
    pub fn summary(&self, wall_seconds: f64) -> Result<crate::Summary, EngineError> {
        let b = self.ballistic_stats();
        crate::summary::summarise(
            &self.config,
            &self.scene,
            &self.state,
            &self.meas,
            (b.steps > 0).then_some(b.active_fraction),
            self.stopped_early,
            wall_seconds,
        )
    }

    /// The state as a versioned checkpoint (module docs: its layout and what it holds).
    ///
    /// ```
    /// use granlift_engine::{Config, Simulation};
    /// let mut cfg = Config::default();
    /// (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (100, 30.0, 30.0, 3.0);
    /// let mut a = Simulation::new(cfg).unwrap();
    /// a.advance(50, &mut |_| {}).unwrap();
    /// let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
    /// a.advance(50, &mut |_| {}).unwrap();
    /// b.advance(50, &mut |_| {}).unwrap();
    /// assert_eq!(a.particles(), b.particles());
    /// ```
    pub fn checkpoint(&self) -> Result<Vec<u8>, EngineError> {
        crate::checkpoint::write(&self.saved())
    }

    /// A simulation from a checkpoint of [`Simulation::checkpoint`] (of this version or an
    /// older one still read, [`crate::CHECKPOINT_OLDEST_VERSION`]), checked, with its scene, neighbour list,
    /// thread pool and scratch rebuilt; it steps on exactly as the one saved would.
    pub fn from_checkpoint(bytes: &[u8]) -> Result<Self, EngineError> {
        Self::restored(crate::checkpoint::read(bytes)?)
    }

    /// The state-only parts a checkpoint is written from.
    pub(crate) fn saved(&self) -> crate::checkpoint::Saved<'_> {
        crate::checkpoint::Saved {
            config: &self.config,
            state: &self.state,
            nlist: &self.nlist,
            ballistic: &self.ballistic,
            meas: &self.meas,
            measuring: self.measuring,
            stopped_early: self.stopped_early,
        }
    }

    /// The simulation of a checkpoint read: built from its configuration (validated as a new
    /// run's), then filled with its state.
    pub(crate) fn restored(read: crate::checkpoint::Read) -> Result<Self, EngineError> {
        let mut sim = Self::build(read.config()?)?;
        let phase = read.restore(crate::checkpoint::Restore {
            config: &sim.config,
            scene: &sim.scene,
            state: &mut sim.state,
            nlist: &mut sim.nlist,
            ballistic: &mut sim.ballistic,
            meas: &mut sim.meas,
        })?;
        sim.measuring = phase.measuring;
        sim.stopped_early = phase.stopped_early;
        Ok(sim)
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), EngineError> {
        self.parts().step()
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
            .map(|(taken, _)| taken)
    }

    /// Runs `steps` steps with `observers` watching each ([`Observer`]: its obstacle
    /// contacts, the blocks it closes, the step); measured or not as
    /// [`Simulation::set_measuring`] says.
    ///
    /// ```
    /// use granlift_engine::{Config, Observer, Simulation};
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
    /// observers after every step. Returns the steps taken and whether a hook or `stop` asked
    /// to stop (also when that came at the last step: the caller must not go on to a next
    /// phase).
    fn advance_hooked(
        &mut self,
        steps: u64,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<(u64, bool), EngineError> {
        use crate::measure::observe::ContactKinds;
        let kinds = observer::wanted(observers);
        self.scratch.observing = kinds.contains(ContactKinds::OBSTACLE);
        self.scratch.observing_pairs = kinds.contains(ContactKinds::PAIRS);
        self.scratch.observing_walls = kinds.contains(ContactKinds::WALLS);
        self.scratch.contact_log.clear();
        self.scratch.pair_log.clear();
        self.scratch.wall_log.clear();
        // The flags are cleared on every way out, errors included.
        let r = self.advance_loop(steps, progress, stop, hooks, observers);
        self.scratch.observing = false;
        self.scratch.observing_pairs = false;
        self.scratch.observing_walls = false;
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
    ) -> Result<(u64, bool), EngineError> {
        let pool = self.scratch.pool.clone();
        let mut done = 0;
        while done < steps {
            let mut k = (steps - done).min(1000);
            for h in hooks.iter().filter(|h| h.every > 0) {
                k = k.min(h.every - self.state.step % h.every);
            }
            let taken = match &pool {
                Some(pool) if !self.nlist.bounds.is_empty() => pool.install(|| {
                    crate::neighbors::slabs::keeping_workers_awake(|| {
                        self.steps_here(k, stop, observers)
                    })
                }),
                // Enter the pool once per 1000 steps: the hand-over between threads is not free.
                Some(pool) => pool.install(|| self.steps_here(k, stop, observers)),
                None => self.steps_here(k, stop, observers),
            };
            // The hooks and the caller read the grains where they are (after an error too).
            self.materialise_all();
            let taken = taken?;
            done += taken;
            progress(taken);
            let mut go_on = true;
            for h in hooks.iter_mut() {
                go_on &= h.at(self);
            }
            // Fewer than `k` steps: `stop` said so within the block. After the last step of
            // all, `stop` is asked too, so that a stop there is not carried into the next phase.
            if !go_on || taken < k || stop() {
                return Ok((done, true));
            }
        }
        Ok((done, false))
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
            self.parts().step_here()?;
            if !observers.is_empty() {
                self.materialise_all();
                let step = self.state.step;
                let mut log = std::mem::take(&mut self.scratch.contact_log);
                let mut pairs = std::mem::take(&mut self.scratch.pair_log);
                let mut walls = std::mem::take(&mut self.scratch.wall_log);
                log.iter_mut().for_each(|c| c.step = step);
                pairs.iter_mut().for_each(|c| c.step = step);
                walls.iter_mut().for_each(|c| c.step = step);
                let contacts = observer::StepContacts {
                    obstacle: &log,
                    pairs: &pairs,
                    walls: &walls,
                };
                observer::notify(self, observers, &contacts, blocks);
                log.clear();
                pairs.clear();
                walls.clear();
                self.scratch.contact_log = log;
                self.scratch.pair_log = pairs;
                self.scratch.wall_log = walls;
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

    /// The run of the configuration ([`Simulation::run`]) with one observer watching every
    /// step, thermalisation included ([`Simulation::is_measuring`] tells which), and its
    /// summary: the simplest way to add a measurement of one's own.
    ///
    /// ```
    /// use granlift_engine::{Config, Observer, ObstacleContact, Simulation};
    /// #[derive(Default)]
    /// struct Hits(u64); // obstacle contact-steps
    /// impl Observer for Hits {
    ///     fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
    ///         self.0 += 1;
    ///     }
    /// }
    /// let mut sim = Simulation::new(Config::small())?;
    /// let mut hits = Hits::default();
    /// let summary = sim.run_observing(&mut hits)?;
    /// assert!(hits.0 > summary.diagnostics.obstacle_contacts); // thermalisation too
    /// # Ok::<(), granlift_engine::EngineError>(())
    /// ```
    pub fn run_observing(
        &mut self,
        observer: &mut dyn Observer,
    ) -> Result<crate::Summary, EngineError> {
        let (wall, _) = self.run_observed(&mut |_| {}, &|| false, &mut [], &mut [observer])?;
        self.summary(wall)
    }

    /// [`Simulation::run_with`] with `observers` watching every step ([`Observer`]).
    pub fn run_observed(
        &mut self,
        progress: &mut dyn FnMut(u64),
        stop: &(dyn Fn() -> bool + Sync),
        hooks: &mut [Every<'_>],
        observers: &mut [&mut dyn Observer],
    ) -> Result<(f64, bool), EngineError> {
        let start = std::time::Instant::now();
        let (thermal, measure) = (self.config.run.thermal_steps, self.config.run.measure_steps);
        let thermal_left = thermal.saturating_sub(self.state.step);
        let measure_left = measure.saturating_sub(self.meas.steps);
        let mut stopped = false;
        if self.state.step == 0 {
            for h in hooks.iter_mut() {
                stopped |= !h.at(self);
            }
        }
        if !stopped && thermal_left > 0 {
            self.set_measuring(false);
            stopped = self
                .advance_hooked(thermal_left, progress, stop, hooks, observers)?
                .1;
        }
        if !stopped && measure_left > 0 {
            self.set_measuring(true);
            let (taken, halted) =
                self.advance_hooked(measure_left, progress, stop, hooks, observers)?;
            // A stop asked after the last measured step stops nothing: the run is complete.
            stopped = halted && taken < measure_left;
        }
        self.set_measuring(false);
        self.stopped_early = stopped;
        Ok((start.elapsed().as_secs_f64(), stopped))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{BoundaryX, BoundaryY};

    /// A stop asked exactly at the last thermalisation step (by a hook returning `false`, or
    /// by `stop`) stops the run there: no measured step follows, and the run says it stopped.
    #[test]
    fn a_stop_at_the_end_of_thermalisation_is_honoured() {
        for by_hook in [true, false] {
            let mut cfg = Config::small();
            (cfg.run.thermal_steps, cfg.run.measure_steps) = (300, 600);
            let mut sim = Simulation::new(cfg).unwrap();
            let asked = std::sync::atomic::AtomicBool::new(false);
            let mut hook = |s: &Simulation| {
                if s.steps() == 300 {
                    asked.store(true, std::sync::atomic::Ordering::Relaxed);
                }
                !(by_hook && s.steps() == 300)
            };
            let stop = || !by_hook && asked.load(std::sync::atomic::Ordering::Relaxed);
            let (_, stopped) = sim
                .run_with(
                    &mut |_| {},
                    &stop,
                    &mut [Every {
                        every: 100,
                        call: &mut hook,
                    }],
                )
                .unwrap();
            assert!(stopped, "by_hook {by_hook}");
            assert_eq!(
                (sim.steps(), sim.measurements().steps),
                (300, 0),
                "by_hook {by_hook}"
            );
        }
    }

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
