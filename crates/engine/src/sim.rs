//! The simulation: its parts, their construction, and what a user reads of them.
//!
//! A [`Simulation`] is its configuration and four parts, each in its own module with its
//! invariants: the [`Scene`](crate::scene) (obstacle, contact law; derived from the
//! configuration), the [`State`](crate::state) (grains, identities, generator, step counter,
//! per-contact history), the neighbour bookkeeping ([`crate::neighbors`]: the Verlet list,
//! its cells, slabs and bands) and the measurements ([`crate::measure`]), plus scratch that a
//! step reuses and a checkpoint does not keep. The stepping scheme that advances them is
//! [`crate::stepping`].

use crate::config::Config;
use crate::measure::observe::{ObstacleContact, ObstacleForce};
use crate::measure::{Fields, ForceBlocks, Measurements, Profiles};
use crate::neighbors::VerletList;
use crate::scene::Scene;
use crate::state::particles::{Particles, ParticlesMut};
use crate::state::State;
use crate::stepping::ballistic::Ballistic;
use crate::stepping::kick_drift::half_kick;
use crate::EngineError;
use granlift_contact::Law;
use granlift_geom::{Ellipse, Obstacle as _, Shape};

/// Grain radius (d = 1).
pub const RADIUS: f64 = 0.5;
/// Grain mass.
pub const MASS: f64 = 1.0;
/// Grain moment of inertia `m d²/8`.
pub const INERTIA: f64 = 0.125;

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

/// What a step reuses from one step to the next without it being state: the thread pool and
/// buffers whose contents do not outlive a step (or are rebuilt from the state).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Worker pool when `run.threads > 1`.
    pub(crate) pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// Per-slab buffers of obstacle contacts when the grains are sorted into slabs.
    pub(crate) obstacle_hits: Vec<Vec<crate::stepping::forces::ObstacleHit>>,
    /// Whether the last drift produced a non-finite velocity (grains).
    pub(crate) nonfinite: usize,
    /// Full-step velocities when sampling fields.
    pub(crate) vfull: (Vec<f64>, Vec<f64>),
    /// The grains near the inlet that a reinsertion checks against.
    pub(crate) inlet: Vec<u32>,
    /// The arrays being filled while sorting the grains, swapped in afterwards.
    pub(crate) sort_scratch: (Particles, Vec<u32>),
    /// The grains outside the box this step.
    pub(crate) exits: Vec<u32>,
    /// Whether an observer is attached ([`crate::measure::observe`]): the step then records
    /// its obstacle contacts in `contact_log`.
    pub(crate) observing: bool,
    /// This step's obstacle contacts, while observing.
    pub(crate) contact_log: Vec<ObstacleContact>,
    /// Whether an attached observer wants grain–grain contacts: the pair loops then log
    /// theirs in `pair_log` (storage indices until the end of the evaluation).
    pub(crate) observing_pairs: bool,
    /// Whether an attached observer wants grain–wall contacts (logged in `wall_log`).
    pub(crate) observing_walls: bool,
    /// This step's grain–grain contacts, while observing them.
    pub(crate) pair_log: Vec<crate::measure::observe::PairContact>,
    /// The grain–grain contacts of each slab, while observing them.
    pub(crate) slab_pair_log: Vec<Vec<crate::measure::observe::PairContact>>,
    /// This step's grain–wall contacts, while observing them.
    pub(crate) wall_log: Vec<crate::measure::observe::WallContact>,
    /// This step's history entries, becoming `state.history` at the end of the step.
    pub(crate) history_writes: Vec<crate::state::history::Entry>,
    /// The history entries of each slab when the grains are sorted into slabs.
    pub(crate) slab_history: Vec<Vec<crate::state::history::Entry>>,
}

impl Scratch {
    /// The pool of `run.threads` and buffers for `n` grains.
    fn new(config: &Config) -> Result<Self, EngineError> {
        let n = config.system.n as usize;
        let threads = config.run.threads as usize;
        let pool = if threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|_| EngineError::InvalidConfig {
                        field: "run.threads",
                        value: threads.to_string(),
                        reason: "could not start that many worker threads",
                    })?,
            ))
        } else {
            None
        };
        Ok(Self {
            pool,
            vfull: (vec![0.0; n], vec![0.0; n]),
            inlet: Vec::with_capacity(n),
            ..Default::default()
        })
    }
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
        sim.compute_forces(false);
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

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }
    /// The grains, in storage order: grain `k` here is the one with identity `ids()[k]`
    /// (the same unless `run.reorder` sorts them). Velocities are the half-step ones between
    /// steps ([`Simulation::full_step_state`] gives full-step ones, in identity order).
    pub fn particles(&self) -> &Particles {
        &self.state.p
    }
    /// The identity (index in the initial state) of each stored grain: `ids()[k]` for grain
    /// `k` of [`Simulation::particles`].
    pub fn ids(&self) -> &[u32] {
        &self.state.ids
    }
    /// The grains' positions and velocities (full-step), mutably and in storage order, e.g.
    /// to set velocities before a run; their number is fixed. Call
    /// [`Simulation::refresh_forces`] after changing them (the next step otherwise starts
    /// from the forces of the old state).
    pub fn particles_mut(&mut self) -> ParticlesMut<'_> {
        self.make_full_step();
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
        self.compute_forces(false);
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
        self.scratch
            .pool
            .as_ref()
            .map_or(1, |p| p.current_num_threads())
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.step
    }
    /// What the ballistic scheme stepped and checked, per step, over this simulation's steps
    /// (kept through checkpoints; zero when it did not run, `run.ballistic`).
    pub fn ballistic_stats(&self) -> crate::stepping::ballistic::BallisticStats {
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
        let mut out = s.clone();
        for (k, &id) in self.state.ids.iter().enumerate() {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{BoundaryX, BoundaryY};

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
