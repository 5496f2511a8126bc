//! Grain–grain contacts: the pair kernel ([`PairKernel`], one contact of two disks by the
//! law `M`) and the loops over the pairs — the listed pairs serially ([`listed_pairs`]), the
//! slabs' pairs on their threads ([`slab_pairs`], [`owned_pairs`]), the fresh grains' pairs —
//! each summing in the list's order, so that every way gives the same bits
//! ([`crate::neighbors::slabs`]); and the observers' log of these contacts.

use super::obstacle::{ObstacleHit, ObstacleKernel};
use super::{body_velocity, stateless, writes, HistoryView};
use crate::measure::observe::PairContact;
use crate::scene::boundary::Boundary;
use crate::state::grain::RADIUS;
use crate::state::history::{pair_key, Entry};
use crate::stepping::Parts;
use granlift_contact::{BodyVelocity, ContactGeometry, Model, Vector};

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

/// What the grain–grain kernel needs besides the state; `M` the contact law
/// ([`granlift_contact::Model`]), a type, so that a law without per-contact state compiles to
/// loops with no trace of the bookkeeping.
#[derive(Clone, Copy)]
pub(super) struct PairKernel<'a, M> {
    pub(super) law: M,
    pub(super) lx: f64,
    pub(super) ly: f64,
    pub(super) guard: f64,
    /// The history law's state, `None` for the viscous law.
    pub(super) history: Option<HistoryView<'a>>,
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
                    buf.push(h.of_grain(i as u32));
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

/// Arguments of [`grain_forces`]: kernel, list, state, whether to run the slabs in parallel,
/// running maximum overlap, and for grains sorted into slabs the obstacle kernel (if the
/// obstacle's contacts are to be found slab by slab) and one buffer of contacts per slab; the
/// history entries' buffers, all grains' and one per slab.
pub(super) type GrainForceArgs<'a, M> = (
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
pub(super) fn grain_forces<X: Boundary, Y: Boundary, M: Model, const LOG: bool>(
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

impl Parts<'_> {
    /// This evaluation's grain–grain contacts for the observers ([`crate::measure::observe`]):
    /// the slabs' logs appended in slab order, the storage indices turned to identities, each
    /// pair oriented so that `i < j` (the normal and force negated with it, exactly), and the
    /// records sorted by `(i, j)`: an order that depends neither on the thread count nor on
    /// the storage order.
    pub(super) fn pair_log_to_ids(&mut self) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::boundary::{Open, Periodic};
    use crate::state::history::ContactHistory;
    use granlift_contact::{ContactLaw, Hooke, HookeHistory};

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
}
