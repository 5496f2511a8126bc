//! The ballistic scheme (`run.ballistic = true`): grains that provably touch nothing before
//! the next neighbour-list rebuild are not stepped; each keeps its position at the last
//! rebuild and is advanced in closed form, `x(n₀ + k) = x(n₀) + (kΔt) v`, only where
//! something reads it (docs/model.md, "Ballistic stepping").
//!
//! **Why a free grain moves in a straight line.** In the leapfrog, a grain with no force at
//! steps n₀ … n₀+k−1 keeps its half-step velocity, and its drifts add `Δt v` each step: the
//! closed form is the same trajectory up to rounding (one product against k additions).
//!
//! **Who is stepped (active).** At every rebuild (positions current), a grain is *active* if
//! it is near the obstacle, in the inlet band, near a non-periodic edge or a wall (the
//! neighbour list's bands, each wide enough that a grain outside cannot reach its body
//! before the next rebuild), or if it and a listed partner that is not active yet would come
//! within `d` (plus `MARGIN`) of each other on straight lines within the horizon (the most
//! drifts before the next rebuild, `Ballistic::horizon`); pairs are taken in list order,
//! and a pair one of whose grains is already active is not predicted. The rest are ballistic.
//!
//! **No propagation.** A ballistic grain listed with an active one stays ballistic: the pair
//! is *checked* each step, the ballistic grain's position materialised (it is *watched*), and
//! the force loop evaluates it like any pair. A grain that receives a force is *woken*
//! (materialised at that step and stepped from then on, until the next rebuild), and its
//! listed pairs with ballistic partners become checked. That is exact: a ballistic grain's
//! force is zero at every step it stays ballistic, so it moves as the stepped scheme would
//! move it, and the step it first gets a force is the step the stepped scheme would.
//!
//! **Unlisted pairs.** The displacement bound of the Verlet list ([`crate::neighbors`]) adds
//! each step Δt times the larger of the active grains' largest speed and the ballistic grains'
//! (fixed until the next rebuild), so the guarantee that no unlisted pair touches before the
//! rebuild holds as in the stepped scheme. The list is also rebuilt after `horizon` drifts.
//!
//! **Checked.** At each rebuild, a listed pair of grains both ballistic through the interval
//! just ended that overlaps is a missed contact (the prediction promised it apart); it is
//! counted in `diagnostics.missed_contacts` (expected 0), which the run's checks report.
//!
//! **Memory order.** Before each classification the grains are permuted into cell order
//! ([`crate::neighbors::cell_order`]); of this bookkeeping only the flags of who was stepped
//! outlive it and follow the grains ([`Ballistic::permute`]), the rest is made afresh.
//!
//! The slab layout (`run.reorder = true`) steps every grain: its pair loop, obstacle contacts
//! and drift are split by owner. This bookkeeping split the same way gave the same bits but no
//! speed-up on two threads (its serial phases touch both slabs' grains; docs/performance.md,
//! "Two threads for one run").

use crate::config::Config;
use crate::neighbors::VerletList;
use crate::scene::boundary::{wrap1 as wrap, Edges};
use crate::state::particles::Particles;
use serde::{Deserialize, Serialize};

/// What a checkpoint keeps of [`Ballistic`] while it is engaged
/// ([`Ballistic::saved`], [`Ballistic::restore`]): the rest follows from the neighbour list
/// (the pairs of each grain) and from the positions at the last rebuild, which are the
/// references `x0`, `y0` (the classification follows every rebuild).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Saved<'a> {
    /// The references: the positions at the last rebuild.
    pub(crate) x0: &'a [f64],
    pub(crate) y0: &'a [f64],
    pub(crate) since: u64,
    pub(crate) horizon: u64,
    pub(crate) vmax2: f64,
    pub(crate) active_list: &'a [u32],
    pub(crate) watch_list: &'a [u32],
    pub(crate) watch_woken: usize,
    pub(crate) checked: &'a [(u32, u32)],
}

/// Distance (over d) added to the contact distance when predicting a pair's straight-line
/// approach: far above the rounding of the closed form (≈ 1e-13), far below a grain's
/// motion in one step (≈ 1e-2).
pub(crate) const MARGIN: f64 = 1e-6;

/// Drifts after which the list is rebuilt whatever the displacement bound says (and the
/// longest horizon a prediction covers): bounds the prediction when the ballistic grains are
/// nearly at rest.
pub(crate) const MAX_HORIZON: u64 = 1000;

/// The ballistic grains' references and the bookkeeping of who is stepped. State: its active
/// and checked sets fix which pairs are evaluated and in what order.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Ballistic {
    /// Whether the references hold: false until the first classification and after the state
    /// was edited from outside (then every grain's stored position is current and it is
    /// stepped).
    pub(crate) engaged: bool,
    /// Drifts since the classification.
    pub(crate) since: u64,
    /// The number of drifts the classification's prediction covers; the list is rebuilt no
    /// later.
    pub(crate) horizon: u64,
    /// Positions at the classification (every grain's; only the ballistic ones are read).
    x0: Vec<f64>,
    y0: Vec<f64>,
    /// Whether each grain is stepped.
    pub(crate) active: Vec<bool>,
    /// The flags of the interval before (scratch of the classification).
    was_active: Vec<bool>,
    /// The active grains, in index order for those of the classification, then in order of
    /// waking.
    pub(crate) active_list: Vec<u32>,
    /// Whether each grain is ballistic and in a checked pair (materialised every step).
    watched: Vec<bool>,
    /// The watched grains (entries that have since woken are skipped).
    watch_list: Vec<u32>,
    /// How many entries of `watch_list` have woken since the classification.
    watch_woken: usize,
    /// The listed pairs with an active grain: the pairs the force loop evaluates (list order,
    /// then those added by wakes).
    pub(crate) checked: Vec<(u32, u32)>,
    /// The listed pairs of two grains ballistic at the classification, by grain:
    /// `pairs_of[start[i]..start[i + 1]]` indexes the list (in list order). Only these can
    /// become checked when a grain wakes: a pair with an active grain is checked from the
    /// classification on, and active grains stay active.
    start: Vec<u32>,
    pairs_of: Vec<u32>,
    /// The value of `since` at which every grain was last materialised (a cache flag: the
    /// stored positions of all ballistic grains are current while it equals `since`).
    all_at: Option<u64>,
    /// The ballistic grains' largest squared speed.
    pub(crate) vmax2: f64,
    /// Σ over steps of the number of active grains, and the steps counted.
    pub(crate) active_sum: u64,
    pub(crate) watched_sum: u64,
    pub(crate) checked_sum: u64,
    pub(crate) counted_steps: u64,
    /// Grains woken so far.
    pub(crate) wakes: u64,
    /// Tests only: skip the course prediction, so that grains about to collide stay
    /// ballistic (an injected missed contact).
    #[cfg(test)]
    pub(crate) no_prediction: bool,
}

/// What the classification needs from the neighbour list and the box.
pub(crate) struct Classify<'a> {
    pub(crate) pairs: &'a [(u32, u32)],
    /// The bands whose grains are stepped (near obstacle, inlet band, edges, fresh).
    pub(crate) bands: [&'a [u32]; 4],
    /// Walls along y (`Boundary::WALL`): the grains within `d/2 + skin` of either are stepped
    /// (those near any other edge that is not periodic are in the edge band).
    pub(crate) walls: Option<f64>,
    pub(crate) skin: f64,
    pub(crate) dt: f64,
    pub(crate) lx: f64,
    pub(crate) ly: f64,
    /// Whether x and y are periodic (`Boundary::PERIODIC`): the closed form wraps.
    pub(crate) px: bool,
    pub(crate) py: bool,
}

impl<'a> Classify<'a> {
    /// What the classification reads of the configuration `cfg` (the box and its
    /// boundaries, Δt) and of the neighbour list `nl` (its pairs, bands and skin).
    pub(crate) fn of(cfg: &Config, nl: &'a VerletList) -> Self {
        let edges = Edges::of(cfg);
        Self {
            pairs: &nl.pairs,
            bands: [&nl.near_obstacle, &nl.band, &nl.edge, &nl.fresh_list],
            walls: edges.y.wall.then_some(cfg.system.ly),
            skin: nl.skin,
            dt: cfg.run.dt,
            lx: cfg.system.lx,
            ly: cfg.system.ly,
            px: edges.x.periodic,
            py: edges.y.periodic,
        }
    }
}

/// Whether two grains at relative position `(dx, dy)` moving at relative velocity `(wx, wy)`
/// come closer than `reach` at some time in `[0, t]` (the closest approach of two straight
/// lines, clamped to the interval).
#[inline]
pub(crate) fn on_course(dx: f64, dy: f64, wx: f64, wy: f64, t: f64, reach: f64) -> bool {
    let w2 = wx * wx + wy * wy;
    let s = if w2 > 0.0 {
        (-(dx * wx + dy * wy) / w2).clamp(0.0, t)
    } else {
        0.0
    };
    let (cx, cy) = (dx + s * wx, dy + s * wy);
    // A NaN (non-finite velocity) must count as on course.
    let r2 = cx * cx + cy * cy;
    r2.is_nan() || r2 < reach * reach
}

impl Ballistic {
    /// Bookkeeping for `n` grains, not engaged.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            x0: vec![0.0; n],
            y0: vec![0.0; n],
            active: vec![true; n],
            watched: vec![false; n],
            ..Default::default()
        }
    }

    /// Gives up the references: every grain's stored position is current (the caller has
    /// materialised them) and every grain is stepped until the next classification.
    pub(crate) fn disengage(&mut self) {
        self.engaged = false;
    }

    /// Follows the grains into a new order (`order[k]`: the old index of the grain now at
    /// `k`, [`crate::neighbors::cell_order`]) at a rebuild, before the classification: of
    /// what outlives it, only the flags of who was stepped (the missed-contact check reads
    /// them).
    pub(crate) fn permute(&mut self, order: &[u32]) {
        let n = order.len();
        if self.active.len() != n {
            // Not the grains' flags: the classification starts them afresh.
            return;
        }
        self.was_active.resize(n, true);
        let active = &self.active[..n];
        for (w, &o) in self.was_active[..n].iter_mut().zip(order) {
            *w = active.get(o as usize).copied().unwrap_or(true);
        }
        std::mem::swap(&mut self.active, &mut self.was_active);
    }

    /// Writes the current position of every ballistic grain (`all`) or of the watched ones
    /// into `p`. Idempotent: the references do not change.
    pub(crate) fn materialise(&mut self, p: &mut Particles, all: bool, c: &Classify<'_>) {
        if !self.engaged || self.since == 0 || self.all_at == Some(self.since) {
            return;
        }
        let s = self.since as f64 * c.dt;
        let n = p.len().min(self.active.len());
        let (x, y, vx, vy) = (&mut p.x[..n], &mut p.y[..n], &p.vx[..n], &p.vy[..n]);
        let (x0, y0, active) = (&self.x0[..n], &self.y0[..n], &self.active[..n]);
        let mut one = |i: usize| {
            let xi = x0[i] + s * vx[i];
            let yi = y0[i] + s * vy[i];
            x[i] = if c.px { wrap(xi, c.lx) } else { xi };
            y[i] = if c.py { wrap(yi, c.ly) } else { yi };
        };
        if all {
            // Every grain, the active ones keeping their value: no branch per grain, so that
            // the loop vectorises.
            let grains = x
                .iter_mut()
                .zip(y.iter_mut())
                .zip(x0.iter().zip(y0))
                .zip(vx.iter().zip(vy))
                .zip(active);
            for (((x, y), (&x0, &y0)), (&vx, &vy)) in grains.filter_map(|(g, &a)| (!a).then_some(g))
            {
                let xi = x0 + s * vx;
                let yi = y0 + s * vy;
                *x = if c.px { wrap(xi, c.lx) } else { xi };
                *y = if c.py { wrap(yi, c.ly) } else { yi };
            }
            self.all_at = Some(self.since);
        } else {
            for &i in &self.watch_list {
                let i = i as usize;
                if i < n && !active[i] {
                    one(i);
                }
            }
        }
    }

    /// After a rebuild, with every position current: counts the missed contacts of the
    /// interval just ended (returned), then sorts the grains into active and ballistic,
    /// predicts the listed pairs' courses and lists the checked pairs.
    pub(crate) fn classify(&mut self, p: &Particles, c: &Classify<'_>) -> u64 {
        let n = p.len();
        let (x, y, vx, vy) = (&p.x[..n], &p.y[..n], &p.vx[..n], &p.vy[..n]);
        let rel = |i: usize, j: usize| {
            (
                crate::neighbors::min_image(x[i] - x[j], c.lx, c.px),
                crate::neighbors::min_image(y[i] - y[j], c.ly, c.py),
            )
        };
        // The last interval's flags, for the missed-contact check (in the prediction's pass).
        std::mem::swap(&mut self.active, &mut self.was_active);
        let check_missed = self.engaged && self.was_active.len() == n;
        self.active.clear();
        self.active.resize(n, false);
        for band in c.bands {
            for &i in band {
                self.active[i as usize] = true;
            }
        }
        if let Some(ly) = c.walls {
            let m = 0.5 + c.skin;
            for (a, &yi) in self.active.iter_mut().zip(y) {
                if yi < m || yi > ly - m {
                    *a = true;
                }
            }
        }
        // Every grain moves less than skin/2 before the next rebuild, and at least Δt times
        // the ballistic grains' largest speed is added to the bound per drift: the rebuild
        // comes within `h` drifts (one more for rounding in the sum).
        let active = &mut self.active[..n];
        let mut vmax2 = 0.0f64;
        for ((&a, &u), &v) in active.iter().zip(vx).zip(vy) {
            if !a {
                vmax2 = vmax2.max(u * u + v * v);
            }
        }
        let h = if vmax2 > 0.0 {
            ((0.5 * c.skin / (c.dt * vmax2.sqrt())).ceil() as u64).saturating_add(1)
        } else {
            MAX_HORIZON
        };
        self.horizon = h.clamp(1, MAX_HORIZON);
        let t = self.horizon as f64 * c.dt;
        let predict = {
            #[cfg(test)]
            {
                !self.no_prediction
            }
            #[cfg(not(test))]
            {
                true
            }
        };
        // The old flags are read only when `check_missed`, and then they are `n` long.
        if self.was_active.len() != n {
            self.was_active.resize(n, true);
        }
        let was_active = &self.was_active[..n];
        let mut missed = 0;
        for &(i, j) in c.pairs {
            let (i, j) = (i as usize, j as usize);
            if i >= n || j >= n {
                continue;
            }
            let was_apart = check_missed && !was_active[i] && !was_active[j];
            let unsure = predict && !active[i] && !active[j];
            if !(was_apart || unsure) {
                continue;
            }
            let (dx, dy) = rel(i, j);
            if was_apart && dx * dx + dy * dy < 1.0 {
                missed += 1;
            }
            if unsure && on_course(dx, dy, vx[i] - vx[j], vy[i] - vy[j], t, 1.0 + MARGIN) {
                active[i] = true;
                active[j] = true;
            }
        }
        // The active grains in index order, and the speeds of the grains left ballistic (one
        // pass; the largest of the same values in any order).
        self.active_list.clear();
        let mut vmax2 = 0.0f64;
        for (i, ((&a, &u), &v)) in active.iter().zip(vx).zip(vy).enumerate() {
            if a {
                self.active_list.push(i as u32);
            } else {
                vmax2 = vmax2.max(u * u + v * v);
            }
        }
        self.vmax2 = vmax2;
        self.watched.clear();
        self.watched.resize(n, false);
        self.watch_list.clear();
        self.watch_woken = 0;
        self.checked.clear();
        // The checked pairs and watched grains, and in the same pass the number of listed
        // pairs of two ballistic grains of each grain (the counting sort of `fill_index`).
        self.start.clear();
        self.start.resize(n + 1, 0);
        {
            let (start, watched) = (&mut self.start[..n + 1], &mut self.watched[..n]);
            let (checked, watch_list) = (&mut self.checked, &mut self.watch_list);
            for &(i, j) in c.pairs {
                let (iu, ju) = (i as usize, j as usize);
                if iu >= n || ju >= n {
                    continue;
                }
                let (a, b) = (active[iu], active[ju]);
                if !(a || b) {
                    start[iu + 1] += 1;
                    start[ju + 1] += 1;
                } else {
                    checked.push((i, j));
                    if !a && !watched[iu] {
                        watched[iu] = true;
                        watch_list.push(i);
                    }
                    if !b && !watched[ju] {
                        watched[ju] = true;
                        watch_list.push(j);
                    }
                }
            }
        }
        Self::fill_index(
            &mut self.start,
            &mut self.pairs_of,
            &self.active,
            c.pairs,
            n,
        );
        crate::neighbors::copy_positions(&mut self.x0, x);
        crate::neighbors::copy_positions(&mut self.y0, y);
        self.since = 0;
        self.all_at = None;
        self.engaged = true;
        missed
    }

    /// The pairs of two grains ballistic at the classification (`active` its flags), by
    /// grain, for waking: a counting sort of those of the listed `pairs`.
    fn index_pairs(&mut self, active: &[bool], pairs: &[(u32, u32)], n: usize) {
        self.start.clear();
        self.start.resize(n + 1, 0);
        let (start, active) = (&mut self.start[..n + 1], &active[..n]);
        for &(i, j) in pairs {
            let (i, j) = (i as usize, j as usize);
            if i < n && j < n && !(active[i] || active[j]) {
                start[i + 1] += 1;
                start[j + 1] += 1;
            }
        }
        Self::fill_index(&mut self.start, &mut self.pairs_of, active, pairs, n);
    }

    /// The counting sort of [`Ballistic::index_pairs`] once `start[g + 1]` holds the number of
    /// listed `pairs` of two ballistic grains (not `active`) of grain `g`: the running sums,
    /// then each such pair's index under both its grains, in list order (`start[g]` serves as
    /// grain `g`'s cursor and is restored after).
    fn fill_index(
        start: &mut [u32],
        pairs_of: &mut Vec<u32>,
        active: &[bool],
        pairs: &[(u32, u32)],
        n: usize,
    ) {
        let (start, active) = (&mut start[..n + 1], &active[..n]);
        for k in 0..n {
            start[k + 1] += start[k];
        }
        // Every slot is written below: no need to clear the old contents.
        pairs_of.resize(start[n] as usize, 0);
        let pairs_of = &mut pairs_of[..];
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            if i >= n || j >= n || active[i] || active[j] {
                continue;
            }
            for g in [i, j] {
                if let Some(s) = pairs_of.get_mut(start[g] as usize) {
                    *s = k as u32;
                }
                start[g] += 1;
            }
        }
        // The cursors end at the next grain's start: shift them back.
        for g in (1..=n).rev() {
            start[g] = start[g - 1];
        }
        start[0] = 0;
    }

    /// Wakes every watched ballistic grain that received a force at this evaluation: it is
    /// stepped from now on (its position is current: it was materialised for this step), and
    /// its listed pairs with ballistic partners become checked (their partners watched).
    pub(crate) fn wake_touched(&mut self, p: &Particles, pairs: &[(u32, u32)]) {
        let n = self.active.len();
        if p.len() != n || self.start.len() != n + 1 {
            return;
        }
        let (fx, fy, tq) = (&p.fx[..n], &p.fy[..n], &p.torque[..n]);
        let Self {
            active,
            active_list,
            watched,
            watch_list,
            watch_woken,
            checked,
            start,
            pairs_of,
            wakes,
            ..
        } = self;
        let (active, watched) = (&mut active[..n], &mut watched[..n]);
        let start = &start[..n + 1];
        let mut k = 0;
        while k < watch_list.len() {
            let i = watch_list[k] as usize;
            k += 1;
            if i >= n || active[i] {
                continue;
            }
            // No force (each component ±0, exactly what `== 0.0` tests) in one test of the
            // bits with the signs shifted out.
            if (fx[i].to_bits() | fy[i].to_bits() | tq[i].to_bits()) << 1 == 0 {
                continue;
            }
            active[i] = true;
            active_list.push(i as u32);
            *wakes += 1;
            *watch_woken += 1;
            let (s, e) = (start[i] as usize, start[i + 1] as usize);
            for &q in pairs_of.get(s..e).unwrap_or_default() {
                let Some(&(a, b)) = pairs.get(q as usize) else {
                    continue;
                };
                let other = if a as usize == i { b } else { a } as usize;
                if other < n && !active[other] {
                    checked.push((a, b));
                    if !watched[other] {
                        watched[other] = true;
                        watch_list.push(other as u32);
                    }
                }
            }
        }
    }

    /// Counts this step's active, watched and checked sizes.
    pub(crate) fn count(&mut self) {
        self.active_sum += self.active_list.len() as u64;
        self.watched_sum += (self.watch_list.len() - self.watch_woken) as u64;
        self.checked_sum += self.checked.len() as u64;
        self.counted_steps += 1;
    }

    /// Whether every grain's stored position is current (no ballistic grain waits to be
    /// materialised).
    pub(crate) fn is_materialised(&self) -> bool {
        !self.engaged || self.since == 0 || self.all_at == Some(self.since)
    }

    /// Tests: whether `o` holds the same bookkeeping (its scratch aside).
    #[cfg(test)]
    pub(crate) fn same_as(&self, o: &Self) -> bool {
        (
            self.engaged,
            self.since,
            self.horizon,
            self.vmax2.to_bits(),
            self.watch_woken,
        ) == (
            o.engaged,
            o.since,
            o.horizon,
            o.vmax2.to_bits(),
            o.watch_woken,
        ) && (&self.x0, &self.y0, &self.active, &self.active_list)
            == (&o.x0, &o.y0, &o.active, &o.active_list)
            && (&self.watched, &self.watch_list, &self.checked)
                == (&o.watched, &o.watch_list, &o.checked)
            && (&self.start, &self.pairs_of) == (&o.start, &o.pairs_of)
            && (
                self.active_sum,
                self.watched_sum,
                self.checked_sum,
                self.counted_steps,
                self.wakes,
            ) == (
                o.active_sum,
                o.watched_sum,
                o.checked_sum,
                o.counted_steps,
                o.wakes,
            )
    }

    /// What a checkpoint keeps while the references hold; `None` when they do not (every
    /// grain is stepped until the next classification).
    pub(crate) fn saved(&self) -> Option<Saved<'_>> {
        self.engaged.then_some(Saved {
            x0: &self.x0,
            y0: &self.y0,
            since: self.since,
            horizon: self.horizon,
            vmax2: self.vmax2,
            active_list: &self.active_list,
            watch_list: &self.watch_list,
            watch_woken: self.watch_woken,
            checked: &self.checked,
        })
    }

    /// Makes this new bookkeeping (of [`Ballistic::new`]) the one that was `saved` (its
    /// references the positions at the last rebuild), with the neighbour list's `pairs`; an
    /// error naming what does not fit.
    pub(crate) fn restore(&mut self, saved: Saved<'_>, pairs: &[(u32, u32)]) -> Result<(), String> {
        let (x0, y0) = (saved.x0, saved.y0);
        let n = self.active.len();
        let flags = |list: &[u32], what: &str| {
            let mut on = vec![false; n];
            for &i in list {
                match on.get_mut(i as usize) {
                    Some(f) if !*f => *f = true,
                    _ => return Err(format!("{what} grain slot {i} out of range or repeated")),
                }
            }
            Ok(on)
        };
        self.active = flags(saved.active_list, "active")?;
        self.watched = flags(saved.watch_list, "watched")?;
        let woken = saved
            .watch_list
            .iter()
            .filter(|&&i| self.active[i as usize])
            .count();
        if woken != saved.watch_woken {
            return Err(format!(
                "{} watched grains woken, {woken} of them active",
                saved.watch_woken
            ));
        }
        if !(1..=MAX_HORIZON).contains(&saved.horizon) || !(0.0..=f64::MAX).contains(&saved.vmax2) {
            return Err(format!(
                "horizon {} drifts, largest squared speed {}",
                saved.horizon, saved.vmax2
            ));
        }
        (self.since, self.horizon, self.vmax2) = (saved.since, saved.horizon, saved.vmax2);
        self.active_list = saved.active_list.to_vec();
        self.watch_list = saved.watch_list.to_vec();
        self.watch_woken = saved.watch_woken;
        self.checked = saved.checked.to_vec();
        (self.x0, self.y0) = (x0.to_vec(), y0.to_vec());
        // The classification's active grains: the list less the grains woken since (each
        // woken grain was watched, and is counted in `watch_woken`).
        let classified = saved
            .active_list
            .len()
            .checked_sub(saved.watch_woken)
            .ok_or_else(|| {
                format!(
                    "{} watched grains woken, more than the {} active",
                    saved.watch_woken,
                    saved.active_list.len()
                )
            })?;
        let was = flags(&saved.active_list[..classified], "active")?;
        self.index_pairs(&was, pairs, n);
        self.engaged = true;
        self.all_at = None;
        self.check(n, pairs.len())
    }

    /// Checks restored bookkeeping against `n` grains and `pairs` listed pairs.
    pub(crate) fn check(&self, n: usize, pairs: usize) -> Result<(), String> {
        if !self.engaged {
            return Ok(());
        }
        let ok = |l: &[u32]| l.iter().all(|&i| (i as usize) < n);
        let lens = [
            self.x0.len(),
            self.y0.len(),
            self.active.len(),
            self.watched.len(),
        ];
        if lens.iter().any(|&l| l != n)
            || self.start.len() != n + 1
            || self.pairs_of.len() > 2 * pairs
            || self.start.last().map(|&s| s as usize) != Some(self.pairs_of.len())
            || self.start.windows(2).any(|w| w[0] > w[1])
        {
            return Err("its ballistic bookkeeping does not fit its grains".into());
        }
        let pairs_ok = self
            .checked
            .iter()
            .all(|&(i, j)| (i as usize) < n && (j as usize) < n);
        if !(ok(&self.active_list) && ok(&self.watch_list) && pairs_ok)
            || self.pairs_of.iter().any(|&k| k as usize >= pairs)
            || self.active_list.iter().any(|&i| !self.active[i as usize])
            || self.since > self.horizon
            || self.watch_woken > self.watch_list.len()
        {
            return Err("its ballistic bookkeeping has an index out of range".into());
        }
        Ok(())
    }
}

/// How much of the work the ballistic scheme did, per step, over the steps it ran
/// ([`crate::Simulation::ballistic_stats`]); all zero when it did not run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BallisticStats {
    /// Steps counted (those stepped by the ballistic scheme).
    pub steps: u64,
    /// Mean fraction of the grains stepped (active).
    pub active_fraction: f64,
    /// Mean fraction of the grains ballistic but materialised every step (listed with an
    /// active grain).
    pub watched_fraction: f64,
    /// Mean number of pairs evaluated per grain and step (the listed pairs with an active
    /// grain).
    pub checked_pairs_per_grain: f64,
    /// Mean number of ballistic grains woken (touched) per step.
    pub wakes_per_step: f64,
}

impl Ballistic {
    /// The counters as means over `n` grains.
    pub(crate) fn stats(&self, n: usize) -> BallisticStats {
        let per = |s: u64| s as f64 / (self.counted_steps.max(1) as f64 * n.max(1) as f64);
        BallisticStats {
            steps: self.counted_steps,
            active_fraction: per(self.active_sum),
            watched_fraction: per(self.watched_sum),
            checked_pairs_per_grain: per(self.checked_sum),
            wakes_per_step: self.wakes as f64 / self.counted_steps.max(1) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::on_course;
    use crate::{Config, Simulation};

    /// A dense small stream: grains collide upstream every few hundred steps.
    fn sim(predict: bool) -> Simulation {
        let mut cfg = Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly, cfg.obstacle.a) = (900, 60.0, 60.0, 6.0);
        cfg.flow.f = 0.4;
        cfg.run.ballistic = true;
        let mut s = Simulation::new(cfg).unwrap();
        s.ballistic.no_prediction = !predict;
        s
    }

    /// The guard of the scheme: with the course prediction switched off, grains about to
    /// collide are left ballistic, pass into each other unseen, and the rebuild's check counts
    /// them (and the run's checks report them); with it on, none.
    #[test]
    fn an_injected_missed_contact_is_counted() {
        for predict in [true, false] {
            let mut s = sim(predict);
            s.advance(3000, &mut |_| {}).unwrap();
            let d = &s.meas.diagnostics;
            if predict {
                assert_eq!(d.missed_contacts, 0);
            } else {
                assert!(d.missed_contacts > 0, "{d:?}");
                let f = crate::sanity::after(&s.config, d);
                assert!(f
                    .iter()
                    .any(|f| f.code == "missed_contacts"
                        && f.severity == crate::sanity::Severity::Error));
            }
        }
    }

    /// Head-on, passing, receding and resting pairs against the closest approach worked by
    /// hand.
    #[test]
    fn course_is_the_closest_approach_of_two_lines() {
        // 3 apart, closing at 1: within reach 1 at t = 2.
        assert!(on_course(3.0, 0.0, -1.0, 0.0, 2.001, 1.0));
        assert!(!on_course(3.0, 0.0, -1.0, 0.0, 1.999, 1.0));
        // Receding: the closest approach is now.
        assert!(!on_course(1.5, 0.0, 1.0, 0.0, 100.0, 1.0));
        assert!(on_course(0.9, 0.0, 1.0, 0.0, 100.0, 1.0));
        // Passing at impact parameter 1.2 or 0.8.
        assert!(!on_course(5.0, 1.2, -1.0, 0.0, 100.0, 1.0));
        assert!(on_course(5.0, 0.8, -1.0, 0.0, 100.0, 1.0));
        // At rest relative to each other.
        assert!(!on_course(1.1, 0.0, 0.0, 0.0, 100.0, 1.0));
        // A non-finite velocity is on course (stepped, so that the step reports it).
        assert!(on_course(5.0, 0.0, f64::NAN, 0.0, 1.0, 1.0));
    }
}
