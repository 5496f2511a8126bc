//! The state of a run: what a step changes and a checkpoint must keep.
//!
//! `State` holds the grains in storage order ([`particles::Particles`]) with their
//! identities, the generator every random draw comes from, the step counter, the force on the
//! obstacle at the last evaluation, and the per-contact state of the history law
//! ([`history`]); [`grain`] holds the constants of the grain (radius, mass, inertia). Its
//! invariants:
//!
//! - every array of `p` and `ids` has one length, the number of grains, fixed for the run;
//! - `ids` is a permutation: `ids[k]` is the identity (index in the initial state) of the
//!   grain stored at `k` — the identity permutation until the ballistic scheme
//!   ([`crate::neighbors::cell_order`]) or `run.reorder` ([`crate::neighbors::slabs`]) sorts
//!   the grains by cell at a rebuild;
//! - between steps (`half_step`) the velocities are the leapfrog's half-step ones
//!   `v(n − ½)`; after construction or `Simulation::particles_mut` they are full-step ones
//!   (the stepping converts, [`crate::stepping`]);
//! - the forces in `p` and `obstacle_force` are those of the current positions;
//! - `history` names contacts by identities, never by storage index.

pub mod grain;
pub mod history;
pub mod particles;

use history::ContactHistory;
use particles::Particles;
use rand::SeedableRng;
use rand_pcg::Pcg64;

/// The state of a run (module docs: its invariants).
#[derive(Debug, Clone)]
pub(crate) struct State {
    /// The grains, in storage order.
    pub(crate) p: Particles,
    /// `ids[k]`: the identity of the grain stored at `k`.
    pub(crate) ids: Vec<u32>,
    /// The run's only source of randomness (placement and reinsertion), seeded by
    /// `system.seed`.
    pub(crate) rng: Pcg64,
    /// Steps taken.
    pub(crate) step: u64,
    /// Whether the stored velocities are the half-step ones `v(n − ½)`.
    pub(crate) half_step: bool,
    /// Force on the obstacle at the last force evaluation (`ObstacleForce`'s order).
    pub(crate) obstacle_force: [f64; 6],
    /// The history law's per-contact state after the last step (empty for the viscous law).
    pub(crate) history: ContactHistory,
}

impl State {
    /// `n` grains at rest at the origin, in identity order, with the generator of `seed`.
    pub(crate) fn new(n: usize, seed: u64) -> Self {
        Self {
            p: Particles::zeroed(n),
            ids: (0..n as u32).collect(),
            rng: Pcg64::seed_from_u64(seed),
            step: 0,
            half_step: false,
            obstacle_force: [0.0; 6],
            history: ContactHistory::default(),
        }
    }

    /// Whether the arrays fit `n` grains, `ids` is a permutation and the history names
    /// grains below `n` (a restored checkpoint).
    pub(crate) fn check(&self, n: usize) -> Result<(), String> {
        let lens = self.p.lens();
        if lens.iter().chain([&self.ids.len()]).any(|&l| l != n) {
            return Err(format!(
                "arrays of lengths {lens:?} and {} identities for {n} grains",
                self.ids.len()
            ));
        }
        let mut seen = vec![false; n];
        for &id in &self.ids {
            match seen.get_mut(id as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err("grain identities are not a permutation".into()),
            }
        }
        self.history.check(n)
    }
}
