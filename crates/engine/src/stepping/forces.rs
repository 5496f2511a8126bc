//! Force evaluation: grain–grain pairs from the Verlet list ([`crate::neighbors`]), grain–obstacle contacts (broad
//! phase by the circumscribed circle, narrow phase by geom's closest point), grain–wall
//! contacts; all through the one kernel of `granlift-contact`.
//!
//! Sums run in a fixed order (the list's pair order, then the fresh grains' pairs), so the
//! result is a deterministic function of the state.

use super::ballistic::Classify;
use super::Parts;
use crate::config::Config;
use crate::measure::observe::{Observer as _, ObstacleContact, PairContact, Wall, WallContact};
use crate::neighbors::{min_image, VerletList};
use crate::scene::boundary::{for_boundaries, Boundary, Edges};
use crate::scene::Scene;
use crate::state::grain::RADIUS;
use crate::state::history::{body_key, pair_key, ContactHistory, Entry};
use crate::state::State;
use granlift_contact::{BodyVelocity, ContactForce, ContactGeometry, Model, Vector};
use granlift_geom::{Obstacle as _, Point, Shape};

/// The result of one grain–grain contact: forces on `i` (and `−` on `j`), torques, overlap.
#[derive(Debug, Clone, Copy)]
struct PairForce {
    fx: f64,
    fy: f64,
    ti: f64,
    tj: f64,
    overlap: f64,
    /// The contact's history entry after this step (history law only).
    shear: Entry,
    /// The rest only for an observer of pairs (dropped by the compiler elsewhere): the unit
    /// normal from `j` to `i`, the signed normal force, the tangential force, sliding.
    normal: [f64; 2],
    normal_force: f64,
    tangential: [f64; 2],
    sliding: bool,
}

impl PairForce {
    /// The observer's record of this contact of grains `i`, `j` (storage indices until
    /// [`Parts::pair_log_to_ids`]; the step set by the caller of the step).
    #[inline(always)]
    fn record(&self, i: usize, j: usize) -> PairContact {
        PairContact {
            step: 0,
            i: i as u32,
            j: j as u32,
            nx: self.normal[0],
            ny: self.normal[1],
            overlap: self.overlap,
            normal_force: self.normal_force,
            tangential_force: f64::hypot(self.tangential[0], self.tangential[1]),
            fx: self.fx,
            fy: self.fy,
            sliding: self.sliding,
        }
    }
}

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

/// What the grain–grain kernel needs besides the state; `M` the contact law
/// ([`granlift_contact::Model`]), a type, so that a law without per-contact state compiles to
/// loops with no trace of the bookkeeping.
#[derive(Clone, Copy)]
struct PairKernel<'a, M> {
    law: M,
    lx: f64,
    ly: f64,
    guard: f64,
    /// The history law's state, `None` for the viscous law.
    history: Option<HistoryView<'a>>,
}

impl<M: Model> PairKernel<'_, M> {
    /// The contact of grains `i` and `j` (storage indices) at separation
    /// `(dx, dy) = r_i − r_j`, if they touch. The velocities
    /// are read only for a contact: most listed pairs do not touch, and their velocities would
    /// be three more cache lines each.
    #[inline(always)]
    fn force(
        &self,
        i: usize,
        j: usize,
        dx: f64,
        dy: f64,
        velocities: impl FnOnce() -> (BodyVelocity, BodyVelocity),
    ) -> Option<PairForce> {
        if dx * dx + dy * dy >= 4.0 * RADIUS * RADIUS {
            return None;
        }
        let g = ContactGeometry::disk_disk(Vector::new(dx, dy), RADIUS, RADIUS, 0.5, self.guard)?;
        let (vi, vj) = velocities();
        let (f, shear) = match (M::KEEPS_HISTORY, &self.history) {
            (true, Some(h)) => h.force(&self.law, &g, &vi, &vj, pair_key(h.ids[i], h.ids[j])),
            _ => (stateless(&self.law, &g, &vi, &vj), (0, [0.0; 2])),
        };
        Some(PairForce {
            fx: f.force.x,
            fy: f.force.y,
            ti: f.torque_i,
            tj: f.torque_j,
            overlap: g.overlap,
            shear,
            normal: [g.normal.x, g.normal.y],
            normal_force: f.normal,
            tangential: [f.tangential.x, f.tangential.y],
            sliding: f.sliding,
        })
    }
}

/// Grain `k`'s velocity and spin as a body of the contact kernel.
#[inline(always)]
fn body_velocity([vx, vy, om]: [&[f64]; 3], k: usize) -> BodyVelocity {
    BodyVelocity {
        v: Vector::new(vx[k], vy[k]),
        omega: om[k],
    }
}

/// The listed pairs, serially in list order, for grains in their own order (not sorted into
/// slabs), with every array sliced to one length and each pair's indices checked once against
/// it, which lets the compiler drop the other bounds checks of the loop. The owner-computes
/// loop of the slabs, [`owned_pairs`], does the same arithmetic; run over all grains it costs
/// the default path 12 % more instructions (docs/performance.md), hence this second loop.
/// `LOG`: each contact is appended to `log` for an observer of pairs (a constant, so that
/// the unobserved loop has no trace of it).
fn listed_pairs<X: Boundary, Y: Boundary, M: Model, const LOG: bool>(
    k: &PairKernel<M>,
    nl: &crate::neighbors::VerletList,
    pairs: &[(u32, u32)],
    p: &mut crate::state::particles::Particles,
    max_overlap: &mut f64,
    (history, log): (&mut Vec<Entry>, &mut Vec<PairContact>),
) {
    let n = p.len();
    let crate::state::particles::Particles {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
    } = p;
    let (x, y, vx, vy, om) = (&x[..n], &y[..n], &vx[..n], &vy[..n], &omega[..n]);
    let (fx, fy, tq) = (&mut fx[..n], &mut fy[..n], &mut torque[..n]);
    let fresh = &nl.fresh[..n];
    let any_fresh = !nl.fresh_list.is_empty();
    let velocity = |k: usize| body_velocity([vx, vy, om], k);
    let mut overlap = *max_overlap;
    let write = M::KEEPS_HISTORY && writes(&k.history);
    for &(i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        if i >= n || j >= n || (any_fresh && (fresh[i] || fresh[j])) {
            continue;
        }
        let dx = X::separation(x[i] - x[j], k.lx);
        let dy = Y::separation(y[i] - y[j], k.ly);
        if let Some(r) = k.force(i, j, dx, dy, || (velocity(i), velocity(j))) {
            overlap = overlap.max(r.overlap);
            if write {
                history.push(r.shear);
            }
            if LOG {
                log.push(r.record(i, j));
            }
            add_pair(&r, i, j, (&mut *fx, &mut *fy, &mut *tq));
        }
    }
    *max_overlap = overlap;
}

/// The listed pairs of grains sorted into slabs ([`crate::neighbors::slabs`]): slab `t` on its own thread
/// (when `parallel`) sums the forces on its own grains over the pairs that touch them, in list
/// order, so each grain gets the same terms in the same order as from [`listed_pairs`] over the
/// whole list. Returns the largest overlap seen. With the history law, each slab writes the
/// history of the contacts whose first grain it owns into its buffer of `history` (a pair
/// across a slab boundary is evaluated by both slabs, identically, and written by one). With
/// `LOG`, likewise each slab logs the contacts whose first grain it owns into its buffer of
/// `logs`, so that each contact is logged once.
fn slab_pairs<X: Boundary, Y: Boundary, M: Model, const LOG: bool>(
    k: &PairKernel<M>,
    nl: &crate::neighbors::VerletList,
    p: &mut crate::state::particles::Particles,
    parallel: bool,
    ob: Option<&ObstacleKernel<M>>,
    hits: &mut [Vec<ObstacleHit>],
    (history, logs): (&mut [Vec<Entry>], &mut [Vec<PairContact>]),
) -> f64 {
    let n = p.len();
    let crate::state::particles::Particles {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
    } = p;
    let state = [&x[..], &y[..], &vx[..], &vy[..], &omega[..]];
    let slabs = nl.slabs.len();
    type Own<'a> = (
        (&'a mut [f64], (&'a mut [f64], &'a mut [f64])),
        (
            crate::neighbors::slabs::PerSlab<'a, Vec<ObstacleHit>>,
            (
                crate::neighbors::slabs::PerSlab<'a, Vec<Entry>>,
                crate::neighbors::slabs::PerSlab<'a, Vec<PairContact>>,
            ),
        ),
    );
    let write = M::KEEPS_HISTORY && writes(&k.history);
    let slab = |t: usize, ((fx, (fy, tq)), (hits, (history, log))): Own<'_>| -> f64 {
        let b0 = nl.bounds[t];
        let mut overlap = 0.0f64;
        let history = &mut history.0[0];
        history.clear();
        let log = &mut log.0[0];
        if LOG {
            log.clear();
        }
        for s in 0..slabs {
            // This slab's own pairs (first grain here), or another slab's pairs whose second
            // grain is here, in list order either way.
            let list = if s == t {
                &nl.slabs[t].own
            } else {
                &nl.slabs[s].cross[t]
            };
            let own = (&mut *fx, &mut *fy, &mut *tq);
            let h = (write && s == t).then_some(&mut *history);
            let l = (LOG && s == t).then_some(&mut *log);
            overlap = overlap.max(owned_pairs::<X, Y, M, LOG>(
                k,
                nl,
                list,
                state,
                b0,
                own,
                (h, l),
            ));
        }
        // Then, in the serial order, the fresh grains' pairs and the obstacle: each thread
        // evaluates all fresh pairs (a few hundred distance checks) and keeps its grains'
        // shares.
        let m = fx.len();
        let [x, y, vx, vy, om] = state;
        let velocity = |k: usize| body_velocity([vx, vy, om], k);
        nl.fresh_pairs(|i, j| {
            let (li, lj) = (i.wrapping_sub(b0), j.wrapping_sub(b0));
            if li >= m && lj >= m {
                return;
            }
            let dx = X::separation(x[i] - x[j], k.lx);
            let dy = Y::separation(y[i] - y[j], k.ly);
            if let Some(r) = k.force(i, j, dx, dy, || (velocity(i), velocity(j))) {
                overlap = overlap.max(r.overlap);
                if write && li < m {
                    history.push(r.shear);
                }
                if LOG && li < m {
                    log.push(r.record(i, j));
                }
                add_owned(&r, li, lj, (&mut *fx, &mut *fy, &mut *tq));
            }
        });
        if let Some(ob) = ob {
            let buf = &mut hits.0[0];
            buf.clear();
            let near = &nl.near_obstacle;
            let lo = near.partition_point(|&i| (i as usize) < b0);
            let hi = near.partition_point(|&i| (i as usize) < b0 + m);
            for &i in &near[lo..hi] {
                let i = i as usize;
                if nl.fresh[i] {
                    continue;
                }
                if let Some(h) = ob.hit(i, x[i], y[i], || [vx[i], vy[i], om[i]]) {
                    let l = i - b0;
                    fx[l] += h.grain[0];
                    fy[l] += h.grain[1];
                    tq[l] += h.grain[2];
                    buf.push(ObstacleHit {
                        index: i as u32,
                        ..h
                    });
                }
            }
        }
        overlap
    };
    crate::neighbors::slabs::over_slabs(
        (
            (&mut fx[..n], (&mut fy[..n], &mut torque[..n])),
            (
                crate::neighbors::slabs::PerSlab(&mut hits[..slabs]),
                (
                    crate::neighbors::slabs::PerSlab(&mut history[..slabs]),
                    crate::neighbors::slabs::PerSlab(&mut logs[..slabs]),
                ),
            ),
        ),
        &nl.bounds,
        0,
        parallel,
        &slab,
        &f64::max,
    )
}

/// The pairs of `list` added to the grains `b0..b0 + fx.len()` (the others' shares left to
/// their owners); returns the largest overlap. A function of its own, with every array a local
/// slice of one length, so that the loop keeps them in registers and needs one bounds check
/// per index, as in [`listed_pairs`]. With `LOG`, each contact is appended to `log` when one
/// is given.
#[inline(always)]
fn owned_pairs<X: Boundary, Y: Boundary, M: Model, const LOG: bool>(
    k: &PairKernel<M>,
    nl: &crate::neighbors::VerletList,
    list: &[(u32, u32)],
    [x, y, vx, vy, om]: [&[f64]; 5],
    b0: usize,
    (fx, fy, tq): (&mut [f64], &mut [f64], &mut [f64]),
    (mut history, mut log): (Option<&mut Vec<Entry>>, Option<&mut Vec<PairContact>>),
) -> f64 {
    let n = x.len();
    let (x, y, vx, vy, om) = (&x[..n], &y[..n], &vx[..n], &vy[..n], &om[..n]);
    let m = fx.len();
    let (fy, tq) = (&mut fy[..m], &mut tq[..m]);
    let fresh = &nl.fresh[..n];
    let any_fresh = !nl.fresh_list.is_empty();
    let velocity = |k: usize| body_velocity([vx, vy, om], k);
    let mut overlap = 0.0f64;
    for &(i, j) in list {
        let (i, j) = (i as usize, j as usize);
        if i >= n || j >= n || (any_fresh && (fresh[i] || fresh[j])) {
            continue;
        }
        let dx = X::separation(x[i] - x[j], k.lx);
        let dy = Y::separation(y[i] - y[j], k.ly);
        if let Some(r) = k.force(i, j, dx, dy, || (velocity(i), velocity(j))) {
            overlap = overlap.max(r.overlap);
            if let Some(h) = history.as_deref_mut() {
                h.push(r.shear);
            }
            if LOG {
                if let Some(l) = log.as_deref_mut() {
                    l.push(r.record(i, j));
                }
            }
            let (li, lj) = (i.wrapping_sub(b0), j.wrapping_sub(b0));
            add_owned(&r, li, lj, (&mut *fx, &mut *fy, &mut *tq));
        }
    }
    overlap
}

/// Adds a pair's contact to those of its two grains that this slab owns, given their indices
/// `li`, `lj` within the slab (≥ the slab's length, wrapped, for a grain of another slab): on
/// `i` the force and its torque, on `j` the reaction and its own torque, as [`add_pair`].
#[inline(always)]
fn add_owned(
    r: &PairForce,
    li: usize,
    lj: usize,
    (fx, fy, tq): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let m = fx.len();
    let (fy, tq) = (&mut fy[..m], &mut tq[..m]);
    if li < m {
        fx[li] += r.fx;
        fy[li] += r.fy;
        tq[li] += r.ti;
    }
    if lj < m {
        fx[lj] -= r.fx;
        fy[lj] -= r.fy;
        tq[lj] += r.tj;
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

/// Arguments of [`grain_forces`]: kernel, list, state, whether to run the slabs in parallel,
/// running maximum overlap, and for grains sorted into slabs the obstacle kernel (if the
/// obstacle's contacts are to be found slab by slab) and one buffer of contacts per slab; the
/// history entries' buffers, all grains' and one per slab.
type GrainForceArgs<'a, M> = (
    &'a PairKernel<'a, M>,
    &'a crate::neighbors::VerletList,
    &'a [(u32, u32)],
    &'a mut crate::state::particles::Particles,
    bool,
    &'a mut f64,
    Option<&'a ObstacleKernel<'a, M>>,
    &'a mut [Vec<ObstacleHit>],
    (&'a mut Vec<Entry>, &'a mut [Vec<Entry>]),
    (&'a mut Vec<PairContact>, &'a mut [Vec<PairContact>]),
);

/// All grain–grain contact forces: slab by slab when the grains are sorted into slabs
/// ([`slab_pairs`], on the pool's threads when `parallel`); otherwise on this thread, the
/// listed pairs in list order, then the fresh grains' pairs. (Threads without slabs run only
/// the integrator in parallel: a pair loop split into chunks and summed in order was slower
/// than one thread, docs/performance.md.) `LOG`: the contacts are logged for an observer of
/// pairs, in `log` (serially) or in the per-slab buffers of `slab_log`.
fn grain_forces<X: Boundary, Y: Boundary, M: Model, const LOG: bool>(
    (
        k,
        nl,
        pairs,
        p,
        parallel,
        max_overlap,
        obstacle,
        hits,
        (history, slab_history),
        (log, slab_log),
    ): GrainForceArgs<'_, M>,
) {
    let write = M::KEEPS_HISTORY && writes(&k.history);
    if !nl.bounds.is_empty() {
        // The fresh grains' pairs (and the obstacle, when given) are done per slab too.
        let buffers = (slab_history, slab_log);
        let m = slab_pairs::<X, Y, M, LOG>(k, nl, p, parallel, obstacle, hits, buffers);
        *max_overlap = max_overlap.max(m);
        return;
    }
    listed_pairs::<X, Y, M, LOG>(k, nl, pairs, p, max_overlap, (&mut *history, &mut *log));
    let velocity = |p: &crate::state::particles::Particles, k: usize| {
        body_velocity([&p.vx, &p.vy, &p.omega], k)
    };
    nl.fresh_pairs(|i, j| {
        let dx = X::separation(p.x[i] - p.x[j], k.lx);
        let dy = Y::separation(p.y[i] - p.y[j], k.ly);
        if let Some(r) = k.force(i, j, dx, dy, || (velocity(p, i), velocity(p, j))) {
            *max_overlap = max_overlap.max(r.overlap);
            if write {
                history.push(r.shear);
            }
            if LOG {
                log.push(r.record(i, j));
            }
            add_pair(&r, i, j, (&mut p.fx, &mut p.fy, &mut p.torque));
        }
    });
}

/// Adds a pair's contact to both grains: on `i` the force and its torque, on `j` the reaction
/// and its own torque.
#[inline(always)]
fn add_pair(r: &PairForce, i: usize, j: usize, (fx, fy, tq): (&mut [f64], &mut [f64], &mut [f64])) {
    fx[i] += r.fx;
    fy[i] += r.fy;
    fx[j] -= r.fx;
    fy[j] -= r.fy;
    tq[i] += r.ti;
    tq[j] += r.tj;
}

/// What the grain–obstacle contact needs besides the grain (docs/model.md: broad phase by the
/// circumscribed circle, narrow phase by the closest point on the ellipse).
pub(crate) struct ObstacleKernel<'a, M> {
    e: Shape,
    law: M,
    guard: f64,
    reach2: f64,
    /// Whether the contacts feed the measurements.
    measuring: bool,
    /// Whether an observer is attached: each contact is then logged.
    observing: bool,
    /// The history law's state, `None` for the viscous law.
    history: Option<HistoryView<'a>>,
}

/// One grain's contact with the obstacle: the force and torque on the grain, and what the
/// measurements record of it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ObstacleHit {
    /// Storage index of the grain (set by the caller of [`ObstacleKernel::hit`]).
    index: u32,
    grain: [f64; 3],
    /// Force on the obstacle (the reaction): total, normal and tangential parts.
    on: [f64; 6],
    overlap: f64,
    /// The contact's unit normal, out of the obstacle.
    outward: [f64; 2],
    inside: bool,
    sliding: bool,
    /// The contact's history entry after this step (history law only).
    shear: Entry,
    /// The rest only when measuring or observed.
    alpha: f64,
    arc: granlift_geom::ArcLabel,
    vx: f64,
    vy: f64,
    normal: f64,
    tangential: f64,
}

impl<'a, M: Model> ObstacleKernel<'a, M> {
    fn new(
        e: Shape,
        law: M,
        guard: f64,
        (measuring, observing): (bool, bool),
        history: Option<HistoryView<'a>>,
    ) -> Self {
        let reach = e.circumradius() + RADIUS;
        Self {
            e,
            law,
            guard,
            reach2: reach * reach,
            measuring,
            observing,
            history,
        }
    }

    /// The contact of grain `i` (storage index) at `(x, y)`, if any; `velocity()` gives its
    /// `(vx, vy, ω)`, read only for a grain that passes the broad phase (most of the near list
    /// does not).
    #[inline]
    fn hit(
        &self,
        i: usize,
        x: f64,
        y: f64,
        velocity: impl FnOnce() -> [f64; 3],
    ) -> Option<ObstacleHit> {
        let (e, c) = (&self.e, self.e.centre());
        let (dx, dy) = (x - c.x, y - c.y);
        if dx * dx + dy * dy >= self.reach2 || !e.may_touch(Point::new(x, y), RADIUS) {
            return None;
        }
        let cp = e.closest_point(Point::new(x, y));
        let g = ContactGeometry::disk_surface(
            cp.distance,
            cp.normal,
            cp.point - c,
            RADIUS,
            1.0,
            self.guard,
        )?;
        // The curvature only for a law that reads it (a constant: no trace in the others).
        let g = if M::USES_CURVATURE {
            g.with_curvature(RADIUS, e.radius_of_curvature(cp.point))
        } else {
            g
        };
        let [vx, vy, om] = velocity();
        let vi = BodyVelocity {
            v: Vector::new(vx, vy),
            omega: om,
        };
        let body = (i, crate::state::history::OBSTACLE);
        let (f, shear) = fixed_body_force(&self.law, &g, &vi, &self.history, body);
        // α and the arc, for the measurements or an observer.
        let (alpha, arc) = if self.measuring || self.observing {
            let v = cp.point - c;
            (
                v.y.atan2(v.x),
                granlift_geom::ArcLabel::of_normal(cp.normal),
            )
        } else {
            (0.0, granlift_geom::ArcLabel::Back)
        };
        Some(ObstacleHit {
            index: 0,
            grain: [f.force.x, f.force.y, f.torque_i],
            on: [
                -f.force.x,
                -f.force.y,
                -f.normal * g.normal.x,
                -f.normal * g.normal.y,
                -f.tangential.x,
                -f.tangential.y,
            ],
            overlap: g.overlap,
            outward: [g.normal.x, g.normal.y],
            inside: cp.distance < 0.0,
            sliding: f.sliding,
            shear,
            alpha,
            arc,
            vx,
            vy,
            normal: f.normal,
            tangential: f.tangential.norm(),
        })
    }
}

/// Grain `i`'s obstacle contact, if any, applied to it and recorded.
#[inline]
fn apply_hit<M: Model>(
    ob: &ObstacleKernel<M>,
    p: &mut crate::state::particles::Particles,
    i: usize,
    meas: &mut crate::measure::Measurements,
    total: &mut [f64; 6],
    (log, history): (&mut Vec<ObstacleContact>, &mut Vec<Entry>),
) {
    if let Some(h) = ob.hit(i, p.x[i], p.y[i], || [p.vx[i], p.vy[i], p.omega[i]]) {
        p.fx[i] += h.grain[0];
        p.fy[i] += h.grain[1];
        p.torque[i] += h.grain[2];
        let h = ObstacleHit {
            index: i as u32,
            ..h
        };
        record_hit(meas, total, &h, ob, (log, history));
    }
}

/// Adds one obstacle contact to the force on the obstacle and the diagnostics, when measuring
/// to the built-in measurements (`Measurements` as an [`Observer`]); to `log` when an observer
/// watches (the grain named by its storage index, the step left for the caller to set); its
/// history entry to `history` when the history law writes one.
#[inline]
fn record_hit<M: Model>(
    meas: &mut crate::measure::Measurements,
    total: &mut [f64; 6],
    h: &ObstacleHit,
    ob: &ObstacleKernel<M>,
    (log, history): (&mut Vec<ObstacleContact>, &mut Vec<Entry>),
) {
    if writes(&ob.history) {
        history.push(h.shear);
    }
    if ob.observing || ob.measuring {
        let c = ObstacleContact {
            step: 0,
            grain: h.index,
            alpha: h.alpha,
            arc: h.arc,
            nx: h.outward[0],
            ny: h.outward[1],
            vx: h.vx,
            vy: h.vy,
            normal_force: h.normal,
            tangential_force: h.tangential,
            fx: h.on[0],
            fy: h.on[1],
            overlap: h.overlap,
            sliding: h.sliding,
        };
        if ob.measuring {
            // The built-in per-contact measurements are an observer, called directly (no
            // dynamic dispatch) with the record a user's observer gets.
            meas.on_obstacle_contact(&c);
        }
        if ob.observing {
            log.push(c);
        }
    }
    for (t, on) in total.iter_mut().zip(h.on) {
        *t += on;
    }
    let d = &mut meas.diagnostics;
    d.max_overlap_obstacle = d.max_overlap_obstacle.max(h.overlap);
    if h.inside {
        d.inside_contacts += 1;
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
                self.nlist
                    .update(&self.state.p.x, &self.state.p.y, 2.0 * RADIUS);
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

    /// The grain–obstacle contacts, in the order of the near-obstacle list and then of the
    /// fresh grains. `by_slab`: those of the listed grains were found and applied in the slab
    /// phase ([`slab_pairs`]) and wait in the per-slab buffers, in list order.
    fn obstacle_contacts<M: Model>(&mut self, law: M, e: Shape, by_slab: bool, stepping: bool) {
        let history = HistoryView::of(
            self.scene.law().keeps_history(),
            &self.state.history,
            &self.state.ids,
            self.config.run.dt,
            stepping,
        );
        let flags = (self.measuring, self.scratch.observing);
        let ob = ObstacleKernel::new(e, law, self.scene.guard().1, flags, history);
        let p = &mut self.state.p;
        let mut total = [0.0; 6];
        let nl = &self.nlist;
        // Filled only while an observer is attached ([`crate::measure::observe`]).
        let log = &mut self.scratch.contact_log;
        let w = &mut self.scratch.history_writes;
        if by_slab {
            for buf in &self.scratch.obstacle_hits {
                for h in buf {
                    record_hit(self.meas, &mut total, h, &ob, (log, w));
                }
            }
        } else {
            for &i in nl.near_obstacle.iter().filter(|&&i| !nl.fresh[i as usize]) {
                apply_hit(&ob, p, i as usize, self.meas, &mut total, (log, w));
            }
        }
        for &i in &nl.fresh_list {
            apply_hit(&ob, p, i as usize, self.meas, &mut total, (log, w));
        }
        if ob.observing {
            for c in log.iter_mut() {
                c.grain = self
                    .state
                    .ids
                    .get(c.grain as usize)
                    .copied()
                    .unwrap_or(c.grain);
            }
        }
        if self.measuring {
            // Storage indices to identities, then this step's contacts against the last's.
            let ev = &mut self.meas.events;
            for c in &mut ev.now {
                c.0 = self.state.ids.get(c.0 as usize).copied().unwrap_or(c.0);
            }
            ev.end_step();
        }
        self.state.obstacle_force = total;
    }

    /// The grain–wall contacts, grain by grain in index order (the active grains in their
    /// order under the ballistic scheme: a ballistic grain is farther than `d/2 + skin/2`
    /// from the walls).
    fn wall_contacts<M: Model>(&mut self, law: M, stepping: bool, ballistic: bool) {
        let history = HistoryView::of(
            self.scene.law().keeps_history(),
            &self.state.history,
            &self.state.ids,
            self.config.run.dt,
            stepping,
        );
        let guard = self.scene.guard().1;
        let ly = self.config.system.ly;
        let p = &mut self.state.p;
        let mut max_overlap = self.meas.diagnostics.max_overlap_wall;
        let write = writes(&history);
        let walls = [
            (1.0, crate::state::history::WALL_LOW),
            (-1.0, crate::state::history::WALL_HIGH),
        ];
        let n = p.x.len();
        let histories = &mut self.scratch.history_writes;
        let ids = &self.state.ids;
        // Filled only while an observer of walls is attached.
        let mut log = self
            .scratch
            .observing_walls
            .then_some(&mut self.scratch.wall_log);
        if let Some(l) = log.as_deref_mut() {
            l.clear();
        }
        let mut each = |i: usize| {
            for (dist, (n, body)) in [p.y[i], ly - p.y[i]].into_iter().zip(walls) {
                let Some(g) = ContactGeometry::disk_surface(
                    dist,
                    Vector::new(0.0, n),
                    Vector::zeros(),
                    RADIUS,
                    1.0,
                    guard,
                ) else {
                    continue;
                };
                max_overlap = max_overlap.max(g.overlap);
                let vi = body_velocity([&p.vx, &p.vy, &p.omega], i);
                let (f, shear) = fixed_body_force(&law, &g, &vi, &history, (i, body));
                p.fx[i] += f.force.x;
                p.fy[i] += f.force.y;
                p.torque[i] += f.torque_i;
                if write {
                    histories.push(shear);
                }
                if let Some(log) = log.as_deref_mut() {
                    log.push(WallContact {
                        step: 0,
                        grain: ids.get(i).copied().unwrap_or(i as u32),
                        wall: if body == crate::state::history::WALL_LOW {
                            Wall::Lower
                        } else {
                            Wall::Upper
                        },
                        overlap: g.overlap,
                        normal_force: f.normal,
                        tangential_force: f.tangential.norm(),
                        fx: f.force.x,
                        fy: f.force.y,
                        sliding: f.sliding,
                    });
                }
            }
        };
        if ballistic {
            self.ballistic
                .active_list
                .iter()
                .for_each(|&i| each(i as usize));
        } else {
            (0..n).for_each(&mut each);
        }
        self.meas.diagnostics.max_overlap_wall = max_overlap;
    }
}

impl Parts<'_> {
    /// This evaluation's grain–grain contacts for the observers ([`crate::measure::observe`]):
    /// the slabs' logs appended in slab order, the storage indices turned to identities, each
    /// pair oriented so that `i < j` (the normal and force negated with it, exactly), and the
    /// records sorted by `(i, j)`: an order that depends neither on the thread count nor on
    /// the storage order.
    fn pair_log_to_ids(&mut self) {
        let log = &mut self.scratch.pair_log;
        if !self.nlist.bounds.is_empty() {
            self.scratch
                .slab_pair_log
                .iter()
                .for_each(|l| log.extend(l));
        }
        let ids = &self.state.ids;
        let id = |k: u32| ids.get(k as usize).copied().unwrap_or(k);
        for c in log.iter_mut() {
            (c.i, c.j) = (id(c.i), id(c.j));
            if c.i > c.j {
                (c.i, c.j) = (c.j, c.i);
                (c.nx, c.ny, c.fx, c.fy) = (-c.nx, -c.ny, -c.fx, -c.fy);
            }
        }
        log.sort_unstable_by_key(|c| (c.i, c.j));
    }
}

/// Elastic energy of all current contacts (grain–grain, grain–obstacle and grain–wall),
/// each by the contact law's [`Model::energy`] (`½ κ δ²` for the linear laws, plus
/// `½ κ_t |ξ|²` of the tangential spring of a history law, with the displacement stored
/// for the contact; `hertz_history`: `(2/5) κ √R_eff δ^{5/2}` plus `½ κ_t √(δ R_eff) |ξ|²`),
/// for conservation checks. Builds a cell list of its own.
pub(crate) fn potential_energy(config: &Config, scene: &Scene, state: &State) -> f64 {
    let law = *scene.law();
    granlift_contact::for_law!(law, l => potential_energy_of(config, scene, state, &l))
}

/// [`potential_energy`] with the law `law`.
fn potential_energy_of<M: Model>(config: &Config, scene: &Scene, state: &State, law: &M) -> f64 {
    let diam = 2.0 * RADIUS;
    let (p, ids, table) = (&state.p, &state.ids, &state.history);
    // The stored displacement of a contact, turned to the order asked for.
    let shear = |(key, sign): (u64, f64)| {
        let [sx, sy] = table.get(key);
        Vector::new(sign * sx, sign * sy)
    };
    let id = |i: usize| ids.get(i).copied().unwrap_or(i as u32);
    let mut e = 0.0;
    if config.flow.grain_grain {
        let (s, edges) = (&config.system, Edges::of(config));
        let mut cells = crate::neighbors::cells::CellList::new(
            p.len(),
            s.lx,
            s.ly,
            diam,
            edges.x.periodic,
            edges.y.periodic,
        );
        cells.build(&p.x, &p.y);
        cells.for_each_candidate(&p.x, &p.y, |i, j, dx, dy| {
            let delta = Vector::new(dx, dy);
            if let Some(g) = ContactGeometry::disk_disk(delta, RADIUS, RADIUS, 0.5, 1.0) {
                e += law.energy(&g, shear(pair_key(id(i), id(j))));
            }
        });
    }
    let fixed = |distance: f64, normal: Vector, arm: Vector| {
        ContactGeometry::disk_surface(distance, normal, arm, RADIUS, 1.0, 1.0)
    };
    for i in 0..p.len() {
        if let Some(el) = scene.obstacle() {
            let cp = el.closest_point(Point::new(p.x[i], p.y[i]));
            if let Some(g) = fixed(cp.distance, cp.normal, cp.point - el.centre()) {
                let g = if M::USES_CURVATURE {
                    g.with_curvature(RADIUS, el.radius_of_curvature(cp.point))
                } else {
                    g
                };
                let key = body_key(id(i), crate::state::history::OBSTACLE);
                e += law.energy(&g, shear((key, 1.0)));
            }
        }
        if Edges::of(config).y.wall {
            let walls = [
                (p.y[i], 1.0, crate::state::history::WALL_LOW),
                (
                    config.system.ly - p.y[i],
                    -1.0,
                    crate::state::history::WALL_HIGH,
                ),
            ];
            for (dist, n, body) in walls {
                if let Some(g) = fixed(dist, Vector::new(0.0, n), Vector::zeros()) {
                    e += law.energy(&g, shear((body_key(id(i), body), 1.0)));
                }
            }
        }
    }
    e
}

/// The grain–grain pairs `(min, max)` that the force loop treats as touching at the
/// current positions, as found through the neighbour list (listed pairs plus the fresh
/// grains' pairs), sorted. A diagnostic for tests against a brute-force search; allocates.
pub(crate) fn touching_pairs(
    config: &Config,
    state: &State,
    nl: &VerletList,
) -> Vec<(usize, usize)> {
    let (lx, ly) = (config.system.lx, config.system.ly);
    let edges = Edges::of(config);
    let (px, py) = (edges.x.periodic, edges.y.periodic);
    let (x, y) = (&state.p.x, &state.p.y);
    let mut out = Vec::new();
    let mut visit = |i: usize, j: usize| {
        let dx = min_image(x[i] - x[j], lx, px);
        let dy = min_image(y[i] - y[j], ly, py);
        if dx * dx + dy * dy < 4.0 * RADIUS * RADIUS {
            out.push((i.min(j), i.max(j)));
        }
    };
    for &(i, j) in nl.pair_runs().flatten() {
        if !(nl.fresh[i as usize] || nl.fresh[j as usize]) {
            visit(i as usize, j as usize);
        }
    }
    nl.fresh_pairs(&mut visit);
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::boundary::{Open, Periodic};
    use granlift_contact::{ContactLaw, Hooke, HookeHistory};
    use granlift_geom::{Ellipse, Rectangle};

    fn kernel() -> PairKernel<'static, Hooke> {
        PairKernel {
            law: Hooke::from_params(ContactLaw::paper(10.0).unwrap()).unwrap(),
            lx: 20.0,
            ly: 20.0,
            guard: f64::INFINITY,
            history: None,
        }
    }

    /// Two grains at rest overlapping by δ push each other apart with κδ along the line of
    /// centres, with no torque; apart, nothing.
    #[test]
    fn pair_force_at_rest_is_the_spring_along_the_line_of_centres() {
        let k = kernel();
        let still = || (BodyVelocity::FIXED, BodyVelocity::FIXED);
        for (dx, dy) in [(0.9, 0.0), (0.0, -0.95), (0.6, 0.6)] {
            let r = f64::hypot(dx, dy);
            let f = k.force(0, 1, dx, dy, still).unwrap();
            let want = 50_000.0 * (1.0 - r);
            assert!((f.fx - want * dx / r).abs() < 1e-9 && (f.fy - want * dy / r).abs() < 1e-9);
            assert_eq!((f.ti, f.tj), (0.0, 0.0));
            assert!((f.overlap - (1.0 - r)).abs() < 1e-15);
        }
        assert!(k.force(0, 1, 1.0, 0.0, still).is_none());
        assert!(k.force(0, 1, 0.8, 0.7, still).is_none());
    }

    /// With the history law, the pair seen as (i, j) or as (j, i) is the same contact: the
    /// stored displacement is turned round with the order, so the forces are opposite and the
    /// entry written is the same.
    #[test]
    fn history_pair_is_the_same_contact_in_either_order() {
        use granlift_contact::NormalLaw;
        let law =
            HookeHistory::new(NormalLaw::new(5e4, 10.0, false).unwrap(), 0.1, 1.0, 1e4).unwrap();
        let mut table = ContactHistory::default();
        let (key, sign) = pair_key(7, 3);
        table.replace(&mut vec![(key, [sign * 0.001, sign * -0.002])]);
        let ids = [7, 3];
        for update in [false, true] {
            let base = kernel();
            let k = PairKernel {
                law,
                history: Some(HistoryView::of(true, &table, &ids, 1e-3, update).unwrap()),
                lx: base.lx,
                ly: base.ly,
                guard: base.guard,
            };
            let (a, b) = (
                BodyVelocity::FIXED,
                BodyVelocity {
                    v: Vector::new(0.3, 1.0),
                    omega: 2.0,
                },
            );
            let ij = k.force(0, 1, 0.6, 0.78, || (a, b)).unwrap();
            let ji = k.force(1, 0, -0.6, -0.78, || (b, a)).unwrap();
            assert!((ij.fx + ji.fx).abs() < 1e-12 && (ij.fy + ji.fy).abs() < 1e-12);
            assert!((ij.ti - ji.tj).abs() < 1e-12 && (ij.tj - ji.ti).abs() < 1e-12);
            assert_eq!(ij.shear.0, ji.shear.0);
            assert!((ij.shear.1[0] - ji.shear.1[0]).abs() < 1e-15);
            assert!((ij.shear.1[1] - ji.shear.1[1]).abs() < 1e-15);
            // The stored displacement matters: without it the force is another.
            let empty = ContactHistory::default();
            let k0 = PairKernel {
                history: Some(HistoryView::of(true, &empty, &ids, 1e-3, update).unwrap()),
                ..k
            };
            let fresh = k0.force(0, 1, 0.6, 0.78, || (a, b)).unwrap();
            assert!((fresh.fx - ij.fx).abs() > 1.0);
        }
    }

    /// Across a periodic boundary the pair is listed and its force found through the minimum
    /// image, with the force of the image's separation, on both grains (the listed-pair
    /// loop); without periodicity the same grains are far apart.
    #[test]
    fn pair_contact_uses_the_minimum_image() {
        for periodic in [true, false] {
            let mut p = crate::state::particles::Particles::zeroed(2);
            (p.x[0], p.x[1], p.y[0], p.y[1]) = (0.2, 19.4, 5.0, 5.0);
            let mut nl = crate::neighbors::VerletList::new(
                2, 20.0, 20.0, 1.0, 0.5, periodic, false, true, None,
            );
            nl.update(&p.x, &p.y, 1.0);
            let (k, mut overlap) = (kernel(), 0.0);
            if periodic {
                listed_pairs::<Periodic, Open, Hooke, false>(
                    &k,
                    &nl,
                    &nl.pairs,
                    &mut p,
                    &mut overlap,
                    (&mut Vec::new(), &mut Vec::new()),
                );
                // r_0 − r_1 = 0.2 − (19.4 − 20) = 0.8: pushed towards +x, grain 1 the other way.
                assert!((p.fx[0] - 50_000.0 * 0.2).abs() < 1e-9 && p.fx[1] == -p.fx[0]);
                assert!((overlap - 0.2).abs() < 1e-12 && p.fy[0] == 0.0);
            } else {
                listed_pairs::<Open, Open, Hooke, false>(
                    &k,
                    &nl,
                    &nl.pairs,
                    &mut p,
                    &mut overlap,
                    (&mut Vec::new(), &mut Vec::new()),
                );
                assert_eq!((p.fx[0], p.fx[1], overlap), (0.0, 0.0, 0.0));
            }
        }
    }

    /// A grain at rest overlapping the obstacle by δ gets κδ along the outward normal, and the
    /// obstacle the reaction, for the ellipse and the rectangle alike.
    #[test]
    fn obstacle_contact_at_rest_is_the_spring_along_the_normal() {
        let c = Point::new(10.0, 10.0);
        let shapes = [
            Shape::Ellipse(Ellipse::from_aspect(4.0, 0.5, c, 0.3).unwrap()),
            Shape::Rectangle(Rectangle::from_aspect(4.0, 0.5, c, 0.3).unwrap()),
        ];
        for s in shapes {
            let ob = ObstacleKernel::new(
                s,
                Hooke::from_params(ContactLaw::paper(10.0).unwrap()).unwrap(),
                f64::INFINITY,
                (true, false),
                None,
            );
            // A point 0.4 out along the normal at the end of the major axis (a vertex of both).
            let n = Vector::new(0.3f64.cos(), 0.3f64.sin());
            let p = c + n * 4.4;
            let h = ob.hit(0, p.x, p.y, || [0.0; 3]).unwrap();
            let want = 50_000.0 * (RADIUS - 0.4);
            assert!(
                (h.grain[0] - want * n.x).abs() < 1e-6 && (h.grain[1] - want * n.y).abs() < 1e-6
            );
            assert_eq!([h.on[0], h.on[1]], [-h.grain[0], -h.grain[1]]);
            assert!((h.outward[0] - n.x).abs() < 1e-12 && !h.inside);
            assert!(ob
                .hit(0, c.x + 4.6 * n.x, c.y + 4.6 * n.y, || [0.0; 3])
                .is_none());
        }
    }
}
