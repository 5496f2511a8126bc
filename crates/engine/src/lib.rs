//! The granlift engine: the paper's discrete-element simulation of a granular stream past a
//! fixed tilted obstacle (an ellipse, a rectangle or a convex polygon; docs/model.md,
//! docs/outputs.md).
//!
//! # Using it from another crate
//! In the downstream crate's `Cargo.toml`, with granlift's repository checked out beside it:
//!
//! ```toml
//! [dependencies]
//! granlift-engine = { path = "../granlift/crates/engine" }
//! ```
//!
//! (or the facade, `granlift = { path = "../granlift" }`, which re-exports every crate as
//! `granlift::engine`, `granlift::theory`, …). Configure, build, run with an observer of your
//! own, read the summary and the grains, save and restore:
//!
//! ```
//! use granlift_engine::{Config, Observer, ObstacleContact, Simulation};
//!
//! #[derive(Default)]
//! struct Hits(u64); // grain–obstacle contact-steps, thermalisation included
//! impl Observer for Hits {
//!     fn on_obstacle_contact(&mut self, _: &ObstacleContact) {
//!         self.0 += 1;
//!     }
//! }
//!
//! let mut cfg = Config::small(); // 300 grains, 1200 steps: about a second
//! cfg.obstacle.phi = -0.6;
//! let mut sim = Simulation::new(cfg)?;
//! let mut hits = Hits::default();
//! let summary = sim.run_observing(&mut hits)?;
//! assert!(hits.0 > 0 && summary.lift.mean.is_some());
//! let x17 = sim.particles().x[17]; // storage order; sim.ids() names the grains
//! let saved = sim.checkpoint()?; // the state as bytes
//! let restored = Simulation::from_checkpoint(&saved)?;
//! assert_eq!(restored.particles().x[17], x17);
//! # Ok::<(), granlift_engine::EngineError>(())
//! ```
//!
//! # Units
//! Disk diameter `d = 1`, disk mass `m = 1`, moment of inertia `I = m d²/8`; the spring
//! constant κ sets the force scale; time in the paper's numerical units (κ = 50000,
//! Δt = 0.001, U = 10). The stream moves along +x; lift is the force on the obstacle along +y,
//! drag along +x; the tilt φ is counter-clockwise from +x (docs/conventions.md).
//!
//! # What a run is
//! A pure function of its [`Config`] (seed included): [`Simulation::new`] places the grains,
//! [`Simulation::step`] advances one time step, [`Simulation::run`] does the thermalization and
//! measurement phases and [`Simulation::summary`] reduces the accumulators. State lives in flat
//! arrays ([`Particles`]); the neighbour search is a Verlet list with a skin, built in O(N)
//! from a cell list and rebuilt only when a grain has moved half the skin (docs/model.md); no allocation per step. There is no global state and nothing
//! here prints.
//!
//! # Layout
//! A [`Simulation`] is the driver: it owns its [`Config`] and the parts, each a module that
//! owns its invariants, and calls into them; the step is functions over the parts, borrowed
//! apart (rapier's `PhysicsPipeline::step` over its sets, lumol's system and propagator). The
//! modules in layers, lowest first; a module uses only those above it in this table
//! (tests/engine_layers.rs checks it, and that no file but the driver's has an
//! `impl Simulation`):
//!
//! ```text
//! config     the typed configuration and its validation (BoundaryX/Y, law and shape kinds)
//! state      grains in storage order (state::particles), identities, generator, step
//!            counter, per-contact history (state::history); state::grain: d, m, I
//! scene      obstacle (a granlift_geom::Shape) and contact law, fixed for the run;
//!            scene::boundary: the boundaries as types (wrap, exit, wall, mirror, minimum
//!            image); scene::boundaries: the initial placement
//! neighbors  the Verlet list and its rebuild rule; neighbors::cells; neighbors::slabs
//!            (the slabs of run.reorder and the sort into them)
//! measure    accumulators; measure::observe: the contact records; measure::stats
//! sanity     findings about a configuration and a run's diagnostics
//! summary    the accumulators reduced (summary.json)
//! stepping   one step over explicit parts (stepping::Parts): kick_drift, boundaries
//!            (reinsertion), forces/{pairs, obstacle, walls, energy}, ballistic, scratch
//! checkpoint the state as versioned bytes and back (the driver assembles the restore)
//! sim        the driver: Simulation, its runs (hooks, observers, stop checks);
//!            sim::observer: the Observer trait and the built-in accumulators as observers
//! collide    a two-grain collision run on the driver
//! ```
//!
//! docs/architecture.md draws the dependency graph, the data flow of one step and where each
//! kind of change goes.
//!
//! # Watching and extending a run
//! An [`Observer`] sees every contact of the kinds it asks for (grain–obstacle by default; grain–grain and
//! grain–wall on request, `Observer::contacts`), every closed force block
//! and every step of [`Simulation::run_observing`] (one observer), [`Simulation::run_observed`]
//! or [`Simulation::advance_observed`], without changing a bit of the run. The facade's examples show the engine in use:
//! `examples/phi_sweep.rs` (a sweep over φ in code), `examples/impact_histogram.rs` (a custom
//! observer: the impact speeds on the obstacle), `examples/pair_contacts.rs` (an observer of
//! grain–grain contacts), `examples/save_restore.rs` (checkpoint,
//! restore, continue bit for bit) and `examples/glancing.rs` (a glancing collision with either
//! contact law, set beside LAMMPS by benches/lammps/history.sh); `cargo run --release
//! --example NAME`. docs/architecture.md
//! maps the modules, one step's data flow, and where each kind of change goes.
//!
//! # Integration
//! Kick–drift–kick velocity Verlet with rotation, stored as the equivalent leapfrog (the
//! half-step velocities are kept between steps, so the two half kicks are one pass). Forces at
//! step n+1 are computed from the positions at n+1 and the *half-step* velocities `v(n+½)`
//! (the velocities available at that moment, as in LAMMPS' `fix nve`); the damping and
//! friction terms therefore lag by half a step.

mod checkpoint;
pub mod collide;
pub mod config;
pub mod measure;
mod neighbors;
pub mod sanity;
mod scene;
mod sim;
mod state;
mod stepping;
mod summary;

pub use checkpoint::{
    CheckpointError, OLDEST_VERSION as CHECKPOINT_OLDEST_VERSION, VERSION as CHECKPOINT_VERSION,
};
pub use config::{BoundaryX, BoundaryY, Config, ContactLawKind};
pub use measure::observe::{
    BlockEnd, ContactKinds, ObstacleContact, ObstacleForce, PairContact, Wall, WallContact,
};
pub use measure::stats::Estimate;
pub use measure::{
    ArcStats, ArcSums, ContactEvents, Diagnostics, Fields, ForceBlocks, ForceSample, Measurements,
    Profiles,
};
pub use sim::{Every, Observer, Simulation};
pub use state::grain::{INERTIA, MASS, RADIUS};
pub use state::particles::{Particles, ParticlesMut};
pub use stepping::ballistic::BallisticStats;
pub use summary::{ArcRatios, ArcReport, Arcs, PairRestitution, Perf, RestitutionReport, Summary};

/// Errors of the engine; each names what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A configuration value is out of range.
    #[error("invalid config: `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Dotted name of the field.
        field: &'static str,
        /// The offending value.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The configuration document could not be read (syntax, unknown field, wrong type).
    #[error("invalid config: {0}")]
    Parse(String),
    /// A contact parameter is rejected by the contact crate.
    #[error("invalid config: `{field}`")]
    Contact {
        /// Dotted name of the field.
        field: &'static str,
        /// The underlying error.
        #[source]
        source: granlift_contact::ContactError,
    },
    /// The obstacle geometry is rejected.
    #[error("invalid config: obstacle")]
    Geom(#[from] granlift_geom::GeomError),
    /// Random placement could not fit all grains.
    #[error("could not place grain {placed} of {n} without overlap after {tries} tries: lower system.n or enlarge the box")]
    Placement {
        /// Grains placed before giving up.
        placed: usize,
        /// Grains requested.
        n: usize,
        /// Tries spent on the last grain.
        tries: usize,
    },
    /// A checkpoint could not be written or read back (its configuration's errors are the
    /// configuration's: [`EngineError::InvalidConfig`] and the like).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The state became non-finite.
    #[error("non-finite state of grain {particle} at step {step}: {cause}")]
    NonFinite {
        /// Index of the first bad grain.
        particle: usize,
        /// Step at which it was found.
        step: u64,
        /// The likely cause: the sanity checks of the configuration that failed
        /// ([`sanity::before`]), or, where all pass, a state given non-finite from outside.
        cause: String,
    },
}
