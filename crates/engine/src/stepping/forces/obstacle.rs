//! Grain–obstacle contacts (docs/model.md: broad phase by the circumscribed circle, narrow
//! phase by the shape's closest point): the kernel of one contact ([`ObstacleKernel::hit`]),
//! and the evaluation of them all in a fixed order, each recorded in the force on the
//! obstacle, the built-in measurements and, while an observer watches, the contact log.
//!
//! Outside the slabs, the grains tried each step are a *touch list* found once per rebuild:
//! those of the near-obstacle list whose centre lies within `d/2 + skin/2` of the boundary
//! (the signed distance changes by at most a grain's displacement, which stays below
//! `skin/2` until the next rebuild). It is a subset in the list's order, so the contacts and
//! the order of their sums are the same as over the whole near list. Each step, a grain of
//! it whose distance when the touch list was found (the first evaluation after a rebuild or
//! a restore), less the displacement bound since the rebuild (at least its displacement
//! since), is still `d/2` or more is not tried (it cannot touch; most of the list does).

use super::{fixed_body_force, writes, HistoryView};
use crate::measure::observe::ObstacleContact;
use crate::state::grain::RADIUS;
use crate::state::history::Entry;
use crate::stepping::Parts;
use granlift_contact::{BodyVelocity, ContactGeometry, Model, Vector};
use granlift_geom::{Obstacle as _, Point, Shape};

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
    pub(super) index: u32,
    /// Force and torque on the grain.
    pub(super) grain: [f64; 3],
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

impl ObstacleHit {
    /// This contact, of the grain stored at `index`.
    #[inline(always)]
    pub(super) fn of_grain(self, index: u32) -> Self {
        Self { index, ..self }
    }
}

impl<'a, M: Model> ObstacleKernel<'a, M> {
    /// The kernel of obstacle `e` by law `law`; `measuring`, `observing`: whether the
    /// contacts feed the measurements or an observer's log.
    pub(super) fn new(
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
    pub(super) fn hit(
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

/// Fills `touch` with the grains of the near-obstacle list of `nl` (in its order) that can
/// touch the obstacle `e` before the next rebuild, from their positions `x`, `y` now (any
/// time between two rebuilds): those whose centre is nearer its boundary than `d/2 + skin/2`
/// (plus a margin far above the closest point's rounding). The distance to a boundary
/// changes by at most the displacement, and every grain moves less than `skin/2` between
/// rebuilds, so a grain left out cannot touch before the next one: the contacts, and their
/// order, are those of the whole list, whose other grains the broad and narrow phase would
/// reject one by one at every step. `dist` gets each one's distance from the boundary now
/// (centre to closest point).
fn touch_candidates(
    e: &granlift_geom::Shape,
    nl: &crate::neighbors::VerletList,
    x: &[f64],
    y: &[f64],
    (touch, dist): (&mut Vec<u32>, &mut Vec<f64>),
) {
    let r = RADIUS + 0.5 * nl.skin + TOUCH_MARGIN;
    touch.clear();
    dist.clear();
    for &i in &nl.near_obstacle {
        let k = i as usize;
        let q = Point::new(x[k], y[k]);
        // (A NaN position is left out: the broad phase rejects it too.)
        if !e.may_touch(q, r) {
            continue;
        }
        let d = e.closest_point(q).distance;
        if d < r {
            touch.push(i);
            dist.push(d);
        }
    }
}

/// Distance (over d) added to the reach of the touch list's tests: far above the closest
/// point's rounding (≈ 1e-14 for the paper's obstacles), far below the skin.
const TOUCH_MARGIN: f64 = 1e-6;

/// Whether a grain at distance `d0` from the obstacle's boundary when the touch list was
/// built can touch it now, after moving at most `moved` since: the distance to a set changes
/// by at most the displacement, so one still `d/2` away (plus [`TOUCH_MARGIN`]) cannot. A
/// grain it rules out has no contact; the others are tried (broad and narrow phase) as
/// before, in the list's order, so the contacts and their sums are the same bits.
#[inline(always)]
fn may_touch_since(d0: f64, moved: f64) -> bool {
    let left = d0 - moved;
    // (NaN counts as may touch.)
    left < RADIUS + TOUCH_MARGIN || left.is_nan()
}

/// Grain `i`'s obstacle contact, if any, applied to it and recorded.
#[inline]
pub(super) fn apply_hit<M: Model>(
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
/// to the built-in measurements (`Measurements::record_obstacle_contact`); to `log` when an observer
/// watches (the grain named by its storage index, the step left for the caller to set); its
/// history entry to `history` when the history law writes one.
#[inline]
pub(super) fn record_hit<M: Model>(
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
            // The built-in per-contact measurements, called directly (no dynamic dispatch)
            // with the record a user's observer gets (`Measurements` as an `Observer` is
            // this same call).
            meas.record_obstacle_contact(&c);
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
    /// The grain–obstacle contacts, in the order of the near-obstacle list and then of the
    /// fresh grains. `by_slab`: those of the listed grains were found and applied in the slab
    /// phase ([`slab_pairs`]) and wait in the per-slab buffers, in list order.
    pub(super) fn obstacle_contacts<M: Model>(
        &mut self,
        law: M,
        e: Shape,
        by_slab: bool,
        stepping: bool,
    ) {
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
            let (built, touch, dist) = &mut self.scratch.obstacle_touch;
            if *built != Some(nl.rebuilds) {
                touch_candidates(&ob.e, nl, &p.x, &p.y, (touch, dist));
                *built = Some(nl.rebuilds);
            }
            let moved = nl.displacement_bound();
            for (&i, &d0) in touch.iter().zip(&*dist) {
                if !nl.fresh[i as usize] && may_touch_since(d0, moved) {
                    apply_hit(&ob, p, i as usize, self.meas, &mut total, (log, w));
                }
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use granlift_contact::{ContactLaw, Hooke};
    use granlift_geom::{Ellipse, Rectangle};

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
    /// The touch list keeps every grain of the near-obstacle list that touches the obstacle
    /// at any step up to the next rebuild, under both schemes and for a curved and a flat
    /// shape, and leaves most of the near list out; the distance test of each step
    /// (`may_touch_since`) rules some of it out, never a grain that touches.
    #[test]
    fn touch_list_keeps_every_grain_that_touches() {
        for shape in [
            crate::config::ObstacleShape::Ellipse,
            crate::config::ObstacleShape::Rectangle,
        ] {
            for ballistic in [false, true] {
                let mut cfg = crate::Config::default();
                cfg.obstacle.shape = shape;
                cfg.run.ballistic = ballistic;
                let mut s = crate::Simulation::new(cfg).unwrap();
                let ob = ObstacleKernel::new(
                    s.scene.obstacle().unwrap().clone(),
                    Hooke::from_params(ContactLaw::paper(10.0).unwrap()).unwrap(),
                    f64::INFINITY,
                    (false, false),
                    None,
                );
                let (mut hits, mut near, mut kept, mut ruled_out) = (0, 0, 0, 0);
                for _ in 0..3000 {
                    s.step().unwrap();
                    let (built, touch, dist) = &s.scratch.obstacle_touch;
                    assert_eq!(*built, Some(s.nlist.rebuilds));
                    let moved = s.nlist.displacement_bound();
                    ruled_out += dist.iter().filter(|&&d| !may_touch_since(d, moved)).count();
                    let p = &s.state.p;
                    for &i in &s.nlist.near_obstacle {
                        let k = i as usize;
                        if s.nlist.fresh[k] {
                            continue;
                        }
                        near += 1;
                        kept += touch.contains(&i) as usize;
                        if ob.hit(k, p.x[k], p.y[k], || [0.0; 3]).is_some() {
                            hits += 1;
                            let at = touch.iter().position(|&t| t == i);
                            assert!(at.is_some(), "{shape:?}, grain {i} touches");
                            let d0 = at.map(|a| dist[a]).unwrap_or_default();
                            assert!(
                                may_touch_since(d0, moved),
                                "{shape:?}, grain {i} touches but is ruled out ({d0}, {moved})"
                            );
                        }
                    }
                }
                assert!(
                    hits > 100 && 2 * kept < near && ruled_out > 0,
                    "{hits} hits, {kept} of {near}, {ruled_out} ruled out"
                );
            }
        }
    }
}
