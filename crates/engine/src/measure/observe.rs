//! The contact records an observer is handed (the `Observer` trait itself is the driver's,
//! `granlift_engine::Observer`, since it sees the whole simulation after each step; docs in
//! its module): one record per contact of each kind — [`ObstacleContact`] (grain–obstacle),
//! [`PairContact`] (grain–grain), [`WallContact`] (grain–wall) — with the grains named by
//! identities, never storage indices, and the forces named, not indexed; [`ContactKinds`],
//! the flags by which an observer says which kinds it wants; [`BlockEnd`], a closed force
//! block; [`ObstacleForce`], the force on the obstacle with its components named.
//!
//! Quantities are in the units of docs/conventions.md (d = m = 1, κ = 50000).

use granlift_geom::ArcLabel;

/// Which kinds of contact an observer wants (`Observer::contacts`), as flags combined with
/// `|`, like rapier's `ActiveHooks`: a kind that no attached observer wants is not recorded
/// and costs the force loops nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ContactKinds(u8);

impl ContactKinds {
    /// No contacts.
    pub const NONE: Self = Self(0);
    /// Grain–obstacle contacts (`Observer::on_obstacle_contact`).
    pub const OBSTACLE: Self = Self(1);
    /// Grain–grain contacts (`Observer::on_pair_contact`).
    pub const PAIRS: Self = Self(2);
    /// Grain–wall contacts (`Observer::on_wall_contact`).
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
    /// The smaller of the two grains' identities (`Simulation::ids`).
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
    /// The grain's identity (`Simulation::ids`).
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
    /// The grain's identity (its index in the initial state; `Simulation::ids`).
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
