//! Observers: how code outside the engine watches a run without forking it.
//!
//! An [`Observer`] is handed to [`Simulation::run_observed`] (or
//! [`Simulation::advance_observed`]) and sees, after every step and in this order:
//!
//! 1. each grain–obstacle contact of the step ([`Observer::on_obstacle_contact`]), in the
//!    engine's fixed order (near-obstacle list, then freshly inserted grains), so an observer
//!    sees the same sequence on any thread count;
//! 2. the end of a force block, when the step closed one ([`Observer::on_block`]);
//! 3. the step itself ([`Observer::on_step`]), with read access to the whole simulation: the
//!    grains ([`Simulation::particles`], storage order; [`Simulation::ids`] names them), the
//!    force on the obstacle ([`Simulation::obstacle_forces`]), the step counter and the
//!    accumulators ([`Simulation::measurements`]).
//!
//! Every method has a no-op default, so an observer implements only what it needs. The
//! built-in per-contact measurements are observers too: `Measurements` (and through it
//! `Profiles`, `ArcStats`, `ContactEvents`; [`crate::measure`]) implements
//! [`Observer::on_obstacle_contact`] and the force loop calls it, statically, with the same
//! record a user's observer gets, on every contact of a measured step — so a `Profiles`
//! attached by a user for the measured steps ends equal to the engine's own (tested). The
//! per-step accumulators (force blocks, fields) are filled by the step. Observers only read:
//! a run with observers gives the same bits as one without (tested), and a run without any
//! pays nothing for the possibility (the contact log below is filled only while one is
//! attached).
//!
//! Quantities are in the units of docs/conventions.md (d = m = 1, κ = 50000).

use crate::sim::Simulation;
use granlift_geom::ArcLabel;

/// What watches a run. All methods default to doing nothing.
pub trait Observer: Send {
    /// After every step (thermalisation included; [`Simulation::is_measuring`] tells which).
    fn on_step(&mut self, _sim: &Simulation) {}
    /// For each grain–obstacle contact of the step just taken.
    fn on_obstacle_contact(&mut self, _contact: &ObstacleContact) {}
    /// When the step just taken closed a block of `run.block` measured steps.
    fn on_block(&mut self, _block: &BlockEnd) {}
}

/// The force on the obstacle, split as in summary.json: total, normal part, tangential part
/// (each along x and y).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ObstacleForce {
    /// Total force along x: the drag (the stream moves along +x).
    pub fx: f64,
    /// Total force along y (the lift).
    pub fy: f64,
    /// Normal part along x.
    pub fx_normal: f64,
    /// Normal part along y.
    pub fy_normal: f64,
    /// Tangential (friction) part along x.
    pub fx_tangential: f64,
    /// Tangential (friction) part along y.
    pub fy_tangential: f64,
}

impl From<[f64; 6]> for ObstacleForce {
    /// From the engine's internal order `[fx, fy, fx_normal, fy_normal, fx_t, fy_t]`
    /// ([`crate::measure::ForceSample`]).
    fn from(f: [f64; 6]) -> Self {
        Self {
            fx: f[0],
            fy: f[1],
            fx_normal: f[2],
            fy_normal: f[3],
            fx_tangential: f[4],
            fy_tangential: f[5],
        }
    }
}

/// One grain–obstacle contact at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleContact {
    /// The step at whose force evaluation the contact was found (the counter after the step).
    pub step: u64,
    /// The grain's identity (its index in the initial state; [`Simulation::ids`]).
    pub grain: u32,
    /// Angle α of the contact point on the ellipse (docs/conventions.md), radians in [0, 2π).
    pub alpha: f64,
    /// The arc of the contact point (AD upstream, AC downstream, or the back).
    pub arc: ArcLabel,
    /// The ellipse's outward unit normal at the contact point, x component.
    pub nx: f64,
    /// See [`ObstacleContact::nx`].
    pub ny: f64,
    /// The grain's velocity as the contact law used it (the leapfrog's velocity after the
    /// drift, docs/model.md).
    pub vx: f64,
    /// See [`ObstacleContact::vx`].
    pub vy: f64,
    /// The signed normal force on the grain (positive: repulsive; the dashpot can make it
    /// negative while the contact opens).
    pub normal_force: f64,
    /// Magnitude of the tangential (friction) force.
    pub tangential_force: f64,
    /// The force this contact puts on the obstacle, along x.
    pub fx: f64,
    /// The force this contact puts on the obstacle, along y.
    pub fy: f64,
    /// Overlap with the obstacle surface, in d.
    pub overlap: f64,
    /// Whether the friction is at the Coulomb limit.
    pub sliding: bool,
}

/// The end of one force block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockEnd {
    /// Its index among the completed blocks (0 first).
    pub index: usize,
    /// The step counter at its last step.
    pub end_step: u64,
    /// The force on the obstacle averaged over the block.
    pub mean: ObstacleForce,
}

/// Calls the observers for the step just taken; `contacts` holds its obstacle contacts.
pub(crate) fn notify(
    sim: &Simulation,
    observers: &mut [&mut dyn Observer],
    contacts: &[ObstacleContact],
    blocks_before: usize,
) {
    for o in observers.iter_mut() {
        for c in contacts {
            o.on_obstacle_contact(c);
        }
    }
    let f = &sim.measurements().forces;
    if f.blocks.len() > blocks_before {
        let b = BlockEnd {
            index: f.blocks.len() - 1,
            end_step: f.end_steps[f.blocks.len() - 1],
            mean: f.blocks[f.blocks.len() - 1].into(),
        };
        for o in observers.iter_mut() {
            o.on_block(&b);
        }
    }
    for o in observers.iter_mut() {
        o.on_step(sim);
    }
}
