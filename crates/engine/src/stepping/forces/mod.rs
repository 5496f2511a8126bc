//! Force evaluation (docs/model.md, "Contacts"): grain–grain pairs from the Verlet list
//! ([`crate::neighbors`]), grain–obstacle contacts (broad phase by the circumscribed circle,
//! narrow phase by geom's closest point), grain–wall contacts; all through the one kernel of
//! `granlift-contact`, its law a type parameter of the loops.
//!
//! Sums run in a fixed order (the list's pair order, then the fresh grains' pairs), so the
//! result is a deterministic function of the state. One evaluation ([`Parts::add_forces`],
//! here) runs, in this order: the grain–grain pairs ([`pairs`]: the pair kernel and its four
//! loops — listed pairs, slabs, owned pairs, fresh grains), the grain–obstacle contacts
//! ([`obstacle`]), the grain–wall contacts ([`walls`]), then replaces the history law's
//! table by this step's contacts. What reads the state without stepping it is in [`energy`]
//! (the potential energy, the touching pairs). This module also holds what the kinds share:
//! the history law's view of its table ([`HistoryView`]) and the fixed-body contact.

mod energy;
mod obstacle;
mod pairs;
mod walls;

pub(crate) use energy::{potential_energy, touching_pairs};
pub(crate) use obstacle::ObstacleHit;

use super::ballistic::Classify;
use super::Parts;
use crate::scene::boundary::{for_boundaries, Boundary};
use crate::state::grain::RADIUS;
use crate::state::history::{body_key, ContactHistory, Entry};
use granlift_contact::{BodyVelocity, ContactForce, ContactGeometry, Model, Vector};
use obstacle::ObstacleKernel;
use pairs::{grain_forces, PairKernel};

/// What the history law needs to evaluate a contact ([`crate::state::history`]): last step's table,
/// the grain identities that name contacts, Δt, and whether this evaluation is a time step
/// (which advances the displacements and writes the new table) or a setup evaluation.
#[derive(Clone, Copy)]
pub(crate) struct HistoryView<'a> {
    table: &'a ContactHistory,
    ids: &'a [u32],
    dt: f64,
    update: bool,
}

impl<'a> HistoryView<'a> {
    /// The view of a simulation's `table` for one force evaluation, if its law keeps a
    /// history (`keeps`; fields, not the simulation, so that the caller can still write the
    /// others).
    fn of(
        keeps: bool,
        table: &'a ContactHistory,
        ids: &'a [u32],
        dt: f64,
        update: bool,
    ) -> Option<Self> {
        keeps.then_some(Self {
            table,
            ids,
            dt,
            update,
        })
    }

    /// The contact force with the displacement stored under `key` (turned by `sign`), and the
    /// entry to store for this step.
    #[inline]
    fn force<M: Model>(
        &self,
        law: &M,
        g: &ContactGeometry,
        vi: &BodyVelocity,
        vj: &BodyVelocity,
        (key, sign): (u64, f64),
    ) -> (ContactForce, Entry) {
        let [sx, sy] = self.table.get(key);
        let xi = Vector::new(sign * sx, sign * sy);
        let (f, xi) = law.force(g, vi, vj, xi, self.dt, self.update);
        (f, (key, [sign * xi.x, sign * xi.y]))
    }
}

/// Whether an evaluation with `h` writes the history table.
#[inline(always)]
fn writes(h: &Option<HistoryView<'_>>) -> bool {
    matches!(h, Some(h) if h.update)
}

/// Grain `k`'s velocity and spin as a body of the contact kernel.
#[inline(always)]
fn body_velocity([vx, vy, om]: [&[f64]; 3], k: usize) -> BodyVelocity {
    BodyVelocity {
        v: Vector::new(vx[k], vy[k]),
        omega: om[k],
    }
}

/// A contact by law `M` with no state to read or keep (a law without history, or a setup
/// evaluation's fallback).
#[inline(always)]
fn stateless<M: Model>(
    law: &M,
    g: &ContactGeometry,
    vi: &BodyVelocity,
    vj: &BodyVelocity,
) -> ContactForce {
    law.force(g, vi, vj, Vector::zeros(), 0.0, false).0
}

/// The contact of a grain of velocity `vi` with the fixed body `body` (a history code) by law
/// `M`, with its state from `history` when `M` keeps one; the entry to store comes with the
/// force.
#[inline]
fn fixed_body_force<M: Model>(
    law: &M,
    g: &ContactGeometry,
    vi: &BodyVelocity,
    history: &Option<HistoryView<'_>>,
    (i, body): (usize, u32),
) -> (ContactForce, Entry) {
    match history {
        Some(h) if M::KEEPS_HISTORY => h.force(
            law,
            g,
            vi,
            &BodyVelocity::FIXED,
            (body_key(h.ids[i], body), 1.0),
        ),
        _ => (stateless(law, g, vi, &BodyVelocity::FIXED), (0, [0.0; 2])),
    }
}

impl Parts<'_> {
    /// Zeroes the force and torque arrays, then computes all forces for the current state
    /// without advancing the contacts' history (a setup evaluation, not a time step).
    pub(crate) fn compute_forces(&mut self, parallel: bool) {
        let p = &mut self.state.p;
        p.fx.iter_mut().for_each(|v| *v = 0.0);
        p.fy.iter_mut().for_each(|v| *v = 0.0);
        p.torque.iter_mut().for_each(|v| *v = 0.0);
        for_boundaries!(&self.config.flow, X, Y => self.add_forces::<X, Y>(parallel, false));
    }

    /// Adds all forces to the force and torque arrays, which the caller has zeroed (the step
    /// zeroes them in the drift pass, where they are read for the last time). `stepping`: this
    /// is a time step's evaluation, which advances the history law's displacements and
    /// replaces its table by this step's contacts. `X`, `Y`: the boundaries (their minimum
    /// image in the pair loops, the walls' contacts).
    pub(crate) fn add_forces<X: Boundary, Y: Boundary>(&mut self, parallel: bool, stepping: bool) {
        let ballistic = self.ballistic_on();
        if ballistic {
            if self.nlist.is_valid() {
                let c = Classify::of(self.config, self.nlist);
                self.ballistic.materialise(&mut self.state.p, false, &c);
            } else {
                self.materialise_all();
                // The grains into cell order, then the list for their new indices.
                let b = &mut *self.ballistic;
                crate::neighbors::cell_order::sort_into_cells(
                    self.state,
                    self.nlist,
                    &mut self.scratch.sort_scratch,
                    |order| b.permute(order),
                );
                let c = Classify::of(self.config, self.nlist);
                self.meas.diagnostics.missed_contacts += self.ballistic.classify(&self.state.p, &c);
            }
        } else if self.nlist.bounds.is_empty() {
            self.nlist
                .update(&self.state.p.x, &self.state.p.y, 2.0 * RADIUS);
        } else if !self.nlist.is_valid() {
            crate::neighbors::slabs::sort_into_slabs(
                self.state,
                self.nlist,
                &mut self.scratch.sort_scratch,
                parallel,
            );
        }
        let p = &mut self.state.p;
        let history = HistoryView::of(
            self.scene.law().keeps_history(),
            &self.state.history,
            &self.state.ids,
            self.config.run.dt,
            stepping,
        );
        // The law, by value: its type is the force loops' (one arm per law).
        let law = *self.scene.law();
        // Obstacle and wall contacts append theirs below.
        self.scratch.history_writes.clear();
        // Whether the obstacle contacts of the listed grains were found slab by slab.
        let mut by_slab = false;
        if self.config.flow.grain_grain {
            let (lx, ly) = (self.config.system.lx, self.config.system.ly);
            let guard = self.scene.guard().0;
            let mut max_overlap = self.meas.diagnostics.max_overlap_grain;
            let slabs = self.nlist.slabs.len();
            if self.scratch.obstacle_hits.len() != slabs {
                self.scratch.obstacle_hits.resize_with(slabs, Vec::new);
            }
            if self.scratch.slab_history.len() != slabs {
                self.scratch.slab_history.resize_with(slabs, Vec::new);
            }
            let log_pairs = self.scratch.observing_pairs;
            if self.scratch.slab_pair_log.len() != slabs {
                self.scratch.slab_pair_log.resize_with(slabs, Vec::new);
            }
            self.scratch.pair_log.clear();
            // The boundaries and the contact law as compile-time parameters: no minimum-image
            // branch where a direction is not periodic, no history code for a law without.
            // The ballistic scheme evaluates only the pairs with an active grain.
            let pairs = if ballistic {
                &self.ballistic.checked[..]
            } else {
                &self.nlist.pairs[..]
            };
            granlift_contact::for_law!(law, l => {
                let k = PairKernel {
                    law: l,
                    lx,
                    ly,
                    guard,
                    history,
                };
                let ob = match self.scene.obstacle() {
                    Some(e) if slabs > 0 => {
                        by_slab = true;
                        Some(ObstacleKernel::new(
                            e.clone(),
                            l,
                            self.scene.guard().1,
                            (self.measuring, self.scratch.observing),
                            history,
                        ))
                    }
                    _ => None,
                };
                let args = (
                    &k,
                    &*self.nlist,
                    pairs,
                    &mut *p,
                    parallel,
                    &mut max_overlap,
                    ob.as_ref(),
                    &mut self.scratch.obstacle_hits[..],
                    (
                        &mut self.scratch.history_writes,
                        &mut self.scratch.slab_history[..],
                    ),
                    (
                        &mut self.scratch.pair_log,
                        &mut self.scratch.slab_pair_log[..],
                    ),
                );
                // Decided once per evaluation: the loops without a log are today's.
                if log_pairs {
                    grain_forces::<X, Y, _, true>(args)
                } else {
                    grain_forces::<X, Y, _, false>(args)
                }
            });
            self.meas.diagnostics.max_overlap_grain = max_overlap;
            if ballistic {
                self.ballistic
                    .wake_touched(&self.state.p, &self.nlist.pairs);
            }
            if !self.nlist.bounds.is_empty() {
                let w = &mut self.scratch.history_writes;
                self.scratch.slab_history.iter().for_each(|h| w.extend(h));
            }
            if log_pairs {
                self.pair_log_to_ids();
            }
        }
        self.state.obstacle_force = [0.0; 6];
        if let Some(e) = self.scene.obstacle().cloned() {
            granlift_contact::for_law!(law, l => self.obstacle_contacts(l, e, by_slab, stepping));
        }
        if Y::WALL {
            granlift_contact::for_law!(law, l => self.wall_contacts(l, stepping, ballistic));
        }
        if stepping && law.keeps_history() {
            self.state.history.replace(&mut self.scratch.history_writes);
        }
    }
}
