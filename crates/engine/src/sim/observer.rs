//! Observers: how code outside the engine watches a run without forking it.
//!
//! An [`Observer`] is handed to [`Simulation::run_observed`] (or
//! [`Simulation::advance_observed`], [`Simulation::run_observing`]) and sees, after every
//! step and in this order:
//!
//! 1. each grain–obstacle contact of the step ([`Observer::on_obstacle_contact`]), in the
//!    engine's fixed order (near-obstacle list, then freshly inserted grains), so an observer
//!    sees the same sequence on any thread count;
//! 2. each grain–grain contact ([`Observer::on_pair_contact`], a [`PairContact`]: every pair
//!    loop's contacts, the listed pairs, the slabs' and the fresh grains' pairs, the
//!    ballistic scheme's evaluated pairs, each once), sorted by the identities `(i, j)`,
//!    `i < j`: an order independent of the thread count and of the storage order;
//! 3. each grain–wall contact ([`Observer::on_wall_contact`], a [`WallContact`];
//!    `flow.boundary_y = "walls"`), grain by grain in storage order, the lower wall first;
//! 4. the end of a force block, when the step closed one ([`Observer::on_block`]);
//! 5. the step itself ([`Observer::on_step`]), with read access to the whole simulation: the
//!    grains ([`Simulation::particles`], storage order; [`Simulation::ids`] names them), the
//!    force on the obstacle ([`Simulation::obstacle_forces`]), the step counter and the
//!    accumulators ([`Simulation::measurements`]).
//!
//! Every method has a no-op default, so an observer implements only what it needs. The
//! built-in per-contact measurements are observers too: `Measurements` (and through it
//! `Profiles`, `ArcStats`, `ContactEvents`; [`crate::measure`]) implements
//! [`Observer::on_obstacle_contact`] by the same inherent call that the force loop makes, statically, with the same
//! record a user's observer gets, on every contact of a measured step — so a `Profiles`
//! attached by a user for the measured steps ends equal to the engine's own (tested). The
//! per-step accumulators (force blocks, fields) are filled by the step. Observers only read:
//! a run with observers gives the same bits as one without (tested), and a run without any
//! pays nothing for the possibility (the contact log below is filled only while one is
//! attached).
//!
//! **Which kinds, and what they cost.** An observer says which kinds of contact it wants
//! with [`Observer::contacts`] (flags, [`ContactKinds`]; default: the obstacle's only), asked
//! once per run. Each kind is logged only while some attached observer wants it, and each
//! observer is told only of the kinds it asked for. The grain–grain log is a compile-time
//! parameter of the pair loops, chosen once per force evaluation, so an unobserved run
//! executes today's loops (callgrind: within 0.2 % of the loops before the log existed);
//! an observed one pays a record per contact and a sort per step. With every contact
//! recorded, a grain's force is the sum of its pair records (`+f` as `i`, `−f` as `j`), its
//! wall records and the opposite of its obstacle record's force, to rounding (tested).
//!
//! **Thermalisation.** Observers are called on every step of a run, thermalisation included
//! ([`Simulation::is_measuring`] tells the phases apart; a run switches it on after
//! `run.thermal_steps`). An observer that counts contacts as *events* (a contact from the
//! first step a grain touches to the last) must decide what a contact in progress when
//! measurement starts is. The engine's [`ContactEvents`] counts it as a new contact: it
//! forgets the contacts of unmeasured steps, in `on_step`:
//!
//! ```
//! use granlift_engine::{Observer, ObstacleContact, Simulation};
//! # #[derive(Default)] struct Events { now: Vec<u32>, ongoing: Vec<u32>, contacts: u64 }
//! impl Observer for Events {
//!     fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
//!         self.now.push(c.grain);
//!     }
//!     fn on_step(&mut self, sim: &Simulation) {
//!         let now = std::mem::take(&mut self.now);
//!         if sim.is_measuring() {
//!             self.contacts += now.iter().filter(|g| !self.ongoing.contains(g)).count() as u64;
//!             self.ongoing = now;
//!         } else {
//!             self.ongoing.clear(); // thermalisation: nothing is counted, nothing carried over
//!         }
//!     }
//! }
//! ```
//!
//! Quantities are in the units of docs/conventions.md (d = m = 1, κ = 50000).

use super::Simulation;
use crate::measure::observe::{BlockEnd, ContactKinds, ObstacleContact, PairContact, WallContact};
use crate::measure::{ArcStats, ContactEvents, Measurements, Profiles};

/// What watches a run. All methods default to doing nothing.
pub trait Observer: Send {
    /// After every step (thermalisation included; [`Simulation::is_measuring`] tells which).
    fn on_step(&mut self, _sim: &Simulation) {}
    /// For each grain–obstacle contact of the step just taken.
    fn on_obstacle_contact(&mut self, _contact: &ObstacleContact) {}
    /// When the step just taken closed a block of `run.block` measured steps.
    fn on_block(&mut self, _block: &BlockEnd) {}
    /// For each grain–grain contact of the step just taken, if [`Observer::contacts`] asks
    /// for [`ContactKinds::PAIRS`].
    fn on_pair_contact(&mut self, _contact: &PairContact) {}
    /// For each grain–wall contact of the step just taken (`flow.boundary_y = "walls"`), if
    /// [`Observer::contacts`] asks for [`ContactKinds::WALLS`].
    fn on_wall_contact(&mut self, _contact: &WallContact) {}
    /// The kinds of contact this observer wants to be told of, asked once at the start of
    /// each run; the engine records a kind only while some attached observer wants it.
    /// Default: obstacle contacts only.
    fn contacts(&self) -> ContactKinds {
        ContactKinds::OBSTACLE
    }
}

/// This step's contacts of each kind, as logged for the observers.
pub(crate) struct StepContacts<'a> {
    /// Grain–obstacle contacts.
    pub(crate) obstacle: &'a [ObstacleContact],
    /// Grain–grain contacts, sorted.
    pub(crate) pairs: &'a [PairContact],
    /// Grain–wall contacts.
    pub(crate) walls: &'a [WallContact],
}

/// The kinds that some of `observers` want.
pub(crate) fn wanted(observers: &[&mut dyn Observer]) -> ContactKinds {
    observers
        .iter()
        .fold(ContactKinds::NONE, |k, o| k | o.contacts())
}

/// Calls the observers for the step just taken; `contacts` holds its contacts, each kind
/// given to the observers that want it.
pub(crate) fn notify(
    sim: &Simulation,
    observers: &mut [&mut dyn Observer],
    contacts: &StepContacts<'_>,
    blocks_before: usize,
) {
    for o in observers.iter_mut() {
        let kinds = o.contacts();
        if kinds.contains(ContactKinds::OBSTACLE) {
            for c in contacts.obstacle {
                o.on_obstacle_contact(c);
            }
        }
        if kinds.contains(ContactKinds::PAIRS) {
            for c in contacts.pairs {
                o.on_pair_contact(c);
            }
        }
        if kinds.contains(ContactKinds::WALLS) {
            for c in contacts.walls {
                o.on_wall_contact(c);
            }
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

/// The per-contact measurements as an observer of each grain–obstacle contact: the same
/// call the force loop makes on every contact of a measured step (statically, not through
/// `dyn`), so that `Measurements` attached by a user for the measured steps ends with the
/// engine's per-contact numbers (the profiles, the arc statistics, the contact events and the
/// diagnostics' contact counts; the per-step accumulators are the step's).
impl Observer for Measurements {
    #[inline]
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.record_obstacle_contact(c);
    }
}

/// A contact counts once per step in its α bin ([`Profiles::bin`]).
impl Observer for Profiles {
    #[inline]
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.add_contact(c);
    }
}

/// A contact on arc AD or AC counts on that arc; one on the back face on neither.
impl Observer for ArcStats {
    #[inline]
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.add_contact(c);
    }
}

/// The step's contacts are collected; the end of the step matches them with the last
/// step's. Attached by a user (to [`Simulation::run_observed`] and its variants) it counts
/// what the engine's own counts: the engine closes its step in the force loop, a user's
/// closes it in [`Observer::on_step`], and counts only measured steps, forgetting the
/// contacts of unmeasured ones, so that a contact in progress when measurement starts counts
/// as new, as the engine's does.
impl Observer for ContactEvents {
    #[inline]
    fn on_obstacle_contact(&mut self, c: &ObstacleContact) {
        self.add_contact(c);
    }

    fn on_step(&mut self, sim: &Simulation) {
        if sim.is_measuring() {
            self.end_step();
        } else {
            self.forget();
        }
    }
}
