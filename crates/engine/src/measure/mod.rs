//! Measurement accumulators (docs/outputs.md). Each is a plain sum that can be merged with the same
//! accumulator of another run (ensembles), serialised, and reduced to means at the end.
//!
//! - [`ForceBlocks`]: the force on the obstacle (total, normal and tangential parts) averaged
//!   over blocks of `run.block` steps, and its sum over every measured step.
//! - [`Fields`]: grain counts and velocity sums on square bins of side ≈ d, sampled every
//!   `run.field_every` steps.
//! - [`Profiles`]: per α bin, grain–obstacle contacts, the contacting grains' velocity sums and
//!   the contact force sums (on the obstacle). A contact counts once per step it lasts.
//! - [`ArcStats`]: the same for arcs AD and AC, with their lift and drag contributions.
//! - [`ContactEvents`]: grain–obstacle contacts counted once each, from first step to last,
//!   and how many of them were at the Coulomb limit on at least one step.
//! - [`Diagnostics`]: faults and extremes.
//!
//! The force loop fills the per-contact ones through an inherent call
//! (`Measurements::record_obstacle_contact`); the same call makes each of them an
//! [`Observer`](crate::Observer) a user can attach (the trait is the driver's, since it sees
//! the whole simulation). [`observe`] holds the contact records the observers are handed,
//! [`stats`] the block statistics; the reduction to `summary.json` is
//! [`Summary`](crate::Summary)'s.

pub mod observe;
pub mod stats;

use granlift_geom::ArcLabel;
use observe::ObstacleContact;
use serde::{Deserialize, Serialize};

/// Components of one force sample on the obstacle: `[fx, fy, fx_normal, fy_normal,
/// fx_tangential, fy_tangential]`.
pub type ForceSample = [f64; 6];

/// Block averages of the force on the obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ForceBlocks {
    /// Steps per block.
    pub block: u64,
    /// The sum over the steps of the block in progress.
    pub(crate) acc: ForceSample,
    /// Steps in the block in progress.
    pub(crate) in_block: u64,
    /// Completed block averages.
    pub blocks: Vec<ForceSample>,
    /// Step count at the end of each completed block.
    pub end_steps: Vec<u64>,
    /// Sum of the force over every step pushed (the last, incomplete block included).
    #[serde(default)]
    pub total: ForceSample,
    /// Steps pushed.
    #[serde(default)]
    pub steps: u64,
}

impl ForceBlocks {
    /// Empty accumulator with blocks of `block` steps.
    pub fn new(block: u64) -> Self {
        Self {
            block,
            ..Default::default()
        }
    }

    /// Adds one step's force; closes the block when full.
    #[inline]
    pub fn push(&mut self, f: &ForceSample, step: u64) {
        for (a, v) in self.acc.iter_mut().zip(f) {
            *a += v;
        }
        for (a, v) in self.total.iter_mut().zip(f) {
            *a += v;
        }
        self.steps += 1;
        self.in_block += 1;
        if self.in_block == self.block {
            let inv = 1.0 / self.block as f64;
            self.blocks.push(self.acc.map(|a| a * inv));
            self.end_steps.push(step);
            self.acc = [0.0; 6];
            self.in_block = 0;
        }
    }

    /// One component of every completed block.
    pub fn component(&self, k: usize) -> Vec<f64> {
        self.blocks.iter().map(|b| b[k]).collect()
    }

    /// The time average of one component over every step pushed; `None` before the first.
    pub fn mean(&self, k: usize) -> Option<f64> {
        (self.steps > 0).then(|| self.total[k] / self.steps as f64)
    }
}

/// Density and velocity fields on square bins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Fields {
    /// Bins along x.
    pub nx: usize,
    /// Bins along y.
    pub ny: usize,
    /// Bin width along x.
    pub wx: f64,
    /// Bin width along y.
    pub wy: f64,
    /// Grain count summed over samples, per bin (row-major, y outer).
    pub count: Vec<f64>,
    /// Sum of vx over grains and samples.
    pub sum_vx: Vec<f64>,
    /// Sum of vy over grains and samples.
    pub sum_vy: Vec<f64>,
    /// Number of samples taken.
    pub samples: u64,
}

impl Fields {
    /// Bins of side ≈ 1 over an `lx × ly` box.
    pub fn new(lx: f64, ly: f64) -> Self {
        let nx = (lx.floor() as usize).max(1);
        let ny = (ly.floor() as usize).max(1);
        Self {
            nx,
            ny,
            wx: lx / nx as f64,
            wy: ly / ny as f64,
            count: vec![0.0; nx * ny],
            sum_vx: vec![0.0; nx * ny],
            sum_vy: vec![0.0; nx * ny],
            samples: 0,
        }
    }

    /// Adds one sample of all grains.
    pub fn sample(&mut self, x: &[f64], y: &[f64], vx: &[f64], vy: &[f64]) {
        for i in 0..x.len() {
            let bx = ((x[i] / self.wx) as isize).clamp(0, self.nx as isize - 1) as usize;
            let by = ((y[i] / self.wy) as isize).clamp(0, self.ny as isize - 1) as usize;
            let b = by * self.nx + bx;
            self.count[b] += 1.0;
            self.sum_vx[b] += vx[i];
            self.sum_vy[b] += vy[i];
        }
        self.samples += 1;
    }

    /// Adds another run's fields (same binning).
    pub fn merge(&mut self, o: &Fields) {
        for (a, b) in self.count.iter_mut().zip(&o.count) {
            *a += b;
        }
        for (a, b) in self.sum_vx.iter_mut().zip(&o.sum_vx) {
            *a += b;
        }
        for (a, b) in self.sum_vy.iter_mut().zip(&o.sum_vy) {
            *a += b;
        }
        self.samples += o.samples;
    }
}

/// Angular collision profiles versus α ∈ [−π, π).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Profiles {
    /// Number of bins.
    pub bins: usize,
    /// Contact-steps per bin.
    pub count: Vec<u64>,
    /// Sums of the contacting grains' vx.
    pub sum_vx: Vec<f64>,
    /// Sums of the contacting grains' vy.
    pub sum_vy: Vec<f64>,
    /// Sums of the contact force on the obstacle, x.
    pub sum_fx: Vec<f64>,
    /// Sums of the contact force on the obstacle, y.
    pub sum_fy: Vec<f64>,
    /// Sums of the normal force magnitude `F_n`.
    pub sum_fn: Vec<f64>,
    /// Sums of the tangential force magnitude.
    pub sum_ft: Vec<f64>,
}

impl Profiles {
    /// Empty profiles with `bins` bins.
    pub fn new(bins: usize) -> Self {
        Self {
            bins,
            count: vec![0; bins],
            sum_vx: vec![0.0; bins],
            sum_vy: vec![0.0; bins],
            sum_fx: vec![0.0; bins],
            sum_fy: vec![0.0; bins],
            sum_fn: vec![0.0; bins],
            sum_ft: vec![0.0; bins],
        }
    }

    /// The bin of angle `alpha ∈ [−π, π]`.
    #[inline]
    pub fn bin(&self, alpha: f64) -> usize {
        let u = (alpha + std::f64::consts::PI) / std::f64::consts::TAU;
        ((u * self.bins as f64) as isize).clamp(0, self.bins as isize - 1) as usize
    }

    /// Lower edge of bin `b`.
    pub fn edge(&self, b: usize) -> f64 {
        -std::f64::consts::PI + b as f64 * std::f64::consts::TAU / self.bins as f64
    }
}

/// Contact statistics of one arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ArcSums {
    /// Contact-steps on the arc.
    pub contacts: u64,
    /// Sum of the contacting grains' vx.
    pub sum_vx: f64,
    /// Sum of the contacting grains' vy.
    pub sum_vy: f64,
    /// Sum over contact-steps of the force on the obstacle, x (drag).
    pub sum_fx: f64,
    /// Sum over contact-steps of the force on the obstacle, y (lift).
    pub sum_fy: f64,
}

/// Arc statistics for AD and AC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ArcStats {
    /// Arc AD.
    pub ad: ArcSums,
    /// Arc AC.
    pub ac: ArcSums,
}

/// Fault counters and extremes. Read with every field defaulted (zero), so that a counter
/// added later reads as zero from a checkpoint written before it (docs/outputs.md,
/// "Checkpoints").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Diagnostics {
    /// Contact-steps with the grain centre inside the ellipse (a fault).
    pub inside_contacts: u64,
    /// Grains that left through the left (upstream) edge and were reinserted.
    pub upstream_exits: u64,
    /// Grains that left through the right edge and were reinserted.
    pub downstream_exits: u64,
    /// Grains that left through y = 0 or y = L_Y with the open y boundary and were reinserted.
    pub lateral_exits: u64,
    /// Reinsertions that found no overlap-free position (placed at the freest try).
    pub failed_insertions: u64,
    /// Largest grain–grain overlap seen, over d.
    pub max_overlap_grain: f64,
    /// Largest grain–obstacle overlap seen, over d.
    pub max_overlap_obstacle: f64,
    /// Largest overlap created by a reinsertion, over d.
    pub max_insertion_overlap: f64,
    /// Grain–obstacle contact-steps: a contact lasting 20 steps counts 20
    /// ([`ContactEvents::contacts`] counts it once).
    pub obstacle_contacts: u64,
    /// Of those contact-steps, the ones at the Coulomb limit.
    pub sliding_contacts: u64,
    /// Ballistic scheme: listed pairs of grains believed apart (both ballistic since the last
    /// rebuild) found overlapping at a rebuild — a contact the scheme missed (expected 0).
    pub missed_contacts: u64,
    /// Largest grain–wall overlap seen, over d (`flow.boundary_y = "walls"`).
    pub max_overlap_wall: f64,
}

/// Grain–obstacle contacts as events. A contact begins at the first step a grain touches the
/// obstacle and lasts while it keeps touching it on every step; it is *sliding* if the
/// friction was at the Coulomb limit on at least one of its steps. (The paper's "fraction of
/// all disk–obstacle contacts that reach the failure condition" counts these, not
/// contact-steps.) A grain touches the convex obstacle at one point at most, so a grain's
/// identity names its contact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ContactEvents {
    /// Contacts begun while measuring.
    pub contacts: u64,
    /// Of those, the ones at the Coulomb limit on at least one step so far.
    pub sliding: u64,
    /// The grains in contact at the last step (identities, increasing) and whether each
    /// contact has slid yet.
    pub(crate) ongoing: Vec<(u32, bool)>,
    /// This step's contacts (identity, sliding), filled by the force loop.
    #[serde(skip)]
    pub(crate) now: Vec<(u32, bool)>,
    #[serde(skip)]
    next: Vec<(u32, bool)>,
}

impl ContactEvents {
    /// Closes the step: this step's contacts (in [`ContactEvents::now`]) against the last
    /// step's.
    pub(crate) fn end_step(&mut self) {
        self.now.sort_unstable_by_key(|c| c.0);
        self.next.clear();
        let mut j = 0;
        for &(id, sliding) in &self.now {
            while j < self.ongoing.len() && self.ongoing[j].0 < id {
                j += 1;
            }
            let before = self.ongoing.get(j).filter(|o| o.0 == id).map(|o| o.1);
            match before {
                None => {
                    self.contacts += 1;
                    self.sliding += sliding as u64;
                    self.next.push((id, sliding));
                }
                Some(slid) => {
                    self.sliding += (sliding && !slid) as u64;
                    self.next.push((id, slid || sliding));
                }
            }
        }
        std::mem::swap(&mut self.ongoing, &mut self.next);
        self.now.clear();
    }

    /// Adds another run's counts (the ongoing contacts are not merged).
    pub fn merge(&mut self, o: &ContactEvents) {
        self.contacts += o.contacts;
        self.sliding += o.sliding;
    }
}

/// Everything measured during the measurement phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Measurements {
    /// Force block averages.
    pub forces: ForceBlocks,
    /// Fields.
    pub fields: Fields,
    /// Angular profiles.
    pub profiles: Profiles,
    /// Arc statistics.
    pub arcs: ArcStats,
    /// Diagnostics (over the whole run, thermalization included, except the contact counts).
    pub diagnostics: Diagnostics,
    /// Grain–obstacle contacts as events.
    #[serde(default)]
    pub events: ContactEvents,
    /// Sum of sampled upstream area fractions.
    pub upstream_fraction_sum: f64,
    /// Number of upstream samples.
    pub upstream_samples: u64,
    /// Measured steps.
    pub steps: u64,
}

impl Measurements {
    /// Adds one grain–obstacle contact of a measured step to the per-contact measurements:
    /// the diagnostics' contact counts, the contact events, the profiles and the arc
    /// statistics, with the record a user's observer gets (`contact.grain` a storage index
    /// here; the force loop turns the events' grains into identities at the end of the step).
    /// The force loop calls it directly (no dynamic dispatch); `Measurements` as an
    /// `Observer` is this same call. The per-step accumulators (force blocks, fields,
    /// upstream fraction) are filled by the step itself.
    #[inline]
    pub(crate) fn record_obstacle_contact(&mut self, c: &ObstacleContact) {
        let d = &mut self.diagnostics;
        d.obstacle_contacts += 1;
        d.sliding_contacts += c.sliding as u64;
        self.events.add_contact(c);
        self.profiles.add_contact(c);
        self.arcs.add_contact(c);
    }
}

impl Profiles {
    /// Adds one contact-step to its α bin ([`Profiles::bin`]).
    #[inline]
    pub(crate) fn add_contact(&mut self, c: &ObstacleContact) {
        let b = self.bin(c.alpha);
        self.count[b] += 1;
        self.sum_vx[b] += c.vx;
        self.sum_vy[b] += c.vy;
        self.sum_fx[b] += c.fx;
        self.sum_fy[b] += c.fy;
        self.sum_fn[b] += c.normal_force;
        self.sum_ft[b] += c.tangential_force;
    }
}

impl ArcStats {
    /// Adds one contact-step on arc AD or AC to that arc; one on the back face to neither.
    #[inline]
    pub(crate) fn add_contact(&mut self, c: &ObstacleContact) {
        let arc = match c.arc {
            ArcLabel::AD => &mut self.ad,
            ArcLabel::AC => &mut self.ac,
            ArcLabel::Back => return,
        };
        arc.contacts += 1;
        arc.sum_vx += c.vx;
        arc.sum_vy += c.vy;
        arc.sum_fx += c.fx;
        arc.sum_fy += c.fy;
    }
}

impl ContactEvents {
    /// Collects one contact of this step (matched with the last step's by
    /// [`ContactEvents::end_step`]).
    #[inline]
    pub(crate) fn add_contact(&mut self, c: &ObstacleContact) {
        self.now.push((c.grain, c.sliding));
    }

    /// Forgets the contacts of an unmeasured step and those in progress, so that a contact
    /// in progress when measurement starts counts as new.
    pub(crate) fn forget(&mut self) {
        self.now.clear();
        self.ongoing.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::ContactEvents;

    /// A contact counts once, however many steps it lasts, and as sliding once, whichever of
    /// its steps slid; a grain that leaves and touches again starts a new contact.
    #[test]
    fn contact_events_count_contacts_not_steps() {
        let mut e = ContactEvents::default();
        let steps: [&[(u32, bool)]; 6] = [
            &[(7, false), (3, false)],
            &[(3, true), (7, false)],
            &[(3, true), (7, false), (9, true)],
            &[(9, false)],
            &[],
            &[(7, true)],
        ];
        for s in steps {
            e.now.extend_from_slice(s);
            e.end_step();
        }
        // Contacts: 3, 7 (steps 0-2), 9 (2-3), 7 again (5): four; sliding: 3, 9, the second 7.
        assert_eq!((e.contacts, e.sliding), (4, 3));
    }
}
