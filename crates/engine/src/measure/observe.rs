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
//! [`Observer::on_obstacle_contact`] and the force loop calls it, statically, with the same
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

/// Which kinds of contact an observer wants ([`Observer::contacts`]), as flags combined with
/// `|`, like rapier's `ActiveHooks`: a kind that no attached observer wants is not recorded
/// and costs the force loops nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ContactKinds(u8);

impl ContactKinds {
    /// No contacts.
    pub const NONE: Self = Self(0);
    /// Grain–obstacle contacts ([`Observer::on_obstacle_contact`]).
    pub const OBSTACLE: Self = Self(1);
    /// Grain–grain contacts ([`Observer::on_pair_contact`]).
    pub const PAIRS: Self = Self(2);
    /// Grain–wall contacts ([`Observer::on_wall_contact`]).
    pub const WALLS: Self = Self(4);
    /// Every kind.
    pub const ALL: Self = Self(7);

    /// Whether every kind of `other` is in `self`.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
}

impl std::ops::BitOr for ContactKinds {
    type Output = Self;
    fn bitor(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }
}

impl std::ops::BitOrAssign for ContactKinds {
    fn bitor_assign(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

/// One grain–grain contact at one step. The pair is named by identities with `i < j`; the
/// normal points from `j` to `i` and the force is the one on `i` (`j` gets its opposite), so
/// that summing `(fx, fy)` over a grain's records as `i` and `−(fx, fy)` over those as `j`
/// gives the grain–grain part of its force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairContact {
    /// The step at whose force evaluation the contact was found (the counter after the step).
    pub step: u64,
    /// The smaller of the two grains' identities ([`Simulation::ids`]).
    pub i: u32,
    /// The larger identity.
    pub j: u32,
    /// The unit normal of the contact, from `j`'s centre to `i`'s (minimum image), x component.
    pub nx: f64,
    /// See [`PairContact::nx`].
    pub ny: f64,
    /// Overlap `d − |r_i − r_j|`, in d.
    pub overlap: f64,
    /// The signed normal force (positive: repulsive; the dashpot can make it negative while
    /// the contact opens).
    pub normal_force: f64,
    /// Magnitude of the tangential (friction) force.
    pub tangential_force: f64,
    /// The total contact force on `i`, along x (on `j`: `−fx`).
    pub fx: f64,
    /// The total contact force on `i`, along y (on `j`: `−fy`).
    pub fy: f64,
    /// Whether the friction is at the Coulomb limit.
    pub sliding: bool,
}

/// Which wall a [`WallContact`] touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wall {
    /// The wall at y = 0 (its normal +y).
    Lower,
    /// The wall at y = L_y (its normal −y).
    Upper,
}

/// One grain–wall contact at one step (`flow.boundary_y = "walls"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// The step at whose force evaluation the contact was found (the counter after the step).
    pub step: u64,
    /// The grain's identity ([`Simulation::ids`]).
    pub grain: u32,
    /// The wall touched; its unit normal into the box is `(0, +1)` for
    /// [`Wall::Lower`] and `(0, −1)` for [`Wall::Upper`].
    pub wall: Wall,
    /// Overlap with the wall, in d.
    pub overlap: f64,
    /// The signed normal force on the grain (positive: repulsive).
    pub normal_force: f64,
    /// Magnitude of the tangential (friction) force.
    pub tangential_force: f64,
    /// The total force the wall puts on the grain, along x.
    pub fx: f64,
    /// The total force the wall puts on the grain, along y.
    pub fy: f64,
    /// Whether the friction is at the Coulomb limit.
    pub sliding: bool,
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
