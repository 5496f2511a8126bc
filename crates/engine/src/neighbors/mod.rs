//! Verlet neighbour list with a skin, rebuilt only when some grain has moved far enough to
//! make it stale.
//!
//! At a rebuild every pair closer than `d + skin` is stored (found with the cell list of
//! [`crate::neighbors::cells`], cells of side ≥ `d + skin`). From then on the drift adds up Δt times the
//! largest speed of each step, a bound on every grain's displacement that needs no per-grain
//! bookkeeping (the stream moves nearly uniformly, so it is hardly looser than the exact
//! maximum). As long as that bound stays below `skin/2`, no pair can have come closer than
//! `d` without being listed, so the force loop only visits the listed pairs (Allen & Tildesley,
//! *Computer Simulation of Liquids*, §5.3). Displacements use the minimum image across periodic
//! edges, and so does the force loop, so wrapping round a periodic edge does not invalidate the
//! list.
//!
//! Reinsertion teleports a grain: its listed pairs become meaningless and its new neighbours
//! are unlisted. Rather than rebuilding (a grain is reinserted every few steps), such a grain
//! is marked *fresh* until the next rebuild: the listed pairs that involve a fresh grain are
//! skipped, and each step the fresh grains are paired directly with every grain near them in x
//! ([`VerletList::fresh_pairs`]). A fresh grain has moved no more than the bound since its
//! insertion, so it stays within `skin/2` of the inlet until the next rebuild.
//!
//! The pair order is that of the cell traversal at the rebuild (grain by grain, cells in
//! row-major order), so the force sums stay a deterministic function of the state.
//!
//! What the list is between rebuilds follows from a few values, which a checkpoint keeps
//! instead of the list (`VerletList::reference`, `VerletList::restore`): the positions
//! at the last rebuild (the pairs, bands and cells are a function of them), the displacement
//! bound accumulated since (it decides when the next rebuild comes), and the grains
//! reinserted since, in order. A list rebuilt from those is the list that was saved, so a
//! restored run rebuilds when the saved one would and sums its forces in the same order.

pub(crate) mod cell_order;
pub mod cells;
pub mod slabs;

use cells::CellList;
use slabs::{over_slabs, owner, slab_bounds, PerSlab};

/// How a rebuild has its cells ([`VerletList::rebuild`]).
#[derive(Debug, Clone, Copy)]
enum Search {
    /// Builds them from the positions (gathered), then searches.
    Build,
    /// The grains were just permuted into the cells' gathered order
    /// ([`VerletList::rebuild_in_cell_order`]): searches them as they are.
    Gathered,
    /// The grains are sorted into slabs and the cells built
    /// ([`VerletList::rebuild_sorted`]); each slab searched on its own thread when `true`.
    Slabs(bool),
}

/// The listed pairs of one slab when the grains are sorted into slabs ([`crate::neighbors::slabs`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct SlabPairs {
    /// The listed pairs whose first grain is in this slab, in list order.
    pub(crate) own: Vec<(u32, u32)>,
    /// `cross[t]`: those of `own` whose second grain is in slab `t` (empty for this slab).
    pub(crate) cross: Vec<Vec<(u32, u32)>>,
    /// This slab's part of the near-obstacle, inlet-band and edge lists (scratch).
    pub(crate) lists: [Vec<u32>; 3],
}

/// The neighbour list.
#[derive(Debug, Clone)]
pub struct VerletList {
    pub(crate) skin: f64,
    pub(crate) cells: CellList,
    /// Listed pairs `(i, j)` (when the grains are not sorted into slabs).
    pub(crate) pairs: Vec<(u32, u32)>,
    /// Grain index bounds of the slabs (`slabs.len() + 1` of them), empty when the grains are
    /// not sorted into slabs.
    pub(crate) bounds: Vec<usize>,
    /// The listed pairs, slab by slab, when the grains are sorted into slabs.
    pub(crate) slabs: Vec<SlabPairs>,
    /// Bound on every grain's displacement since the last rebuild: the sum over steps of
    /// Δt times the largest speed in that step's drift.
    moved: f64,
    /// The positions the list was last built from (storage order of the rebuild, which the
    /// grains keep until the next one): what [`VerletList::restore`] rebuilds it from. Empty
    /// when another part keeps them ([`VerletList::positions_kept_elsewhere`]).
    x_ref: Vec<f64>,
    y_ref: Vec<f64>,
    keep_positions: bool,
    /// Whether each grain was reinserted since the last rebuild.
    pub(crate) fresh: Vec<bool>,
    /// The fresh grains, in order of reinsertion.
    pub(crate) fresh_list: Vec<u32>,
    lx: f64,
    ly: f64,
    periodic_x: bool,
    periodic_y: bool,
    valid: bool,
    /// Whether grain–grain pairs are listed (false for the ideal stream).
    grain_pairs: bool,
    /// Obstacle centre and contact reach `a + d/2`, if there is an obstacle.
    obstacle: Option<(f64, f64, f64)>,
    /// Grains that may touch the obstacle before the next rebuild (index order).
    pub(crate) near_obstacle: Vec<u32>,
    /// Grains that may touch a grain reinserted at the inlet before the next rebuild.
    pub(crate) band: Vec<u32>,
    /// Grains within `skin` of a non-periodic edge: the only ones (with the fresh grains) that
    /// can leave the box before the next rebuild.
    pub(crate) edge: Vec<u32>,
    /// Rebuilds so far.
    pub rebuilds: u64,
    /// Tests only: make [`VerletList::exit_candidates`] and [`VerletList::inlet_candidates`]
    /// answer `None`, so that the callers scan all grains.
    #[cfg(test)]
    pub(crate) no_bands: bool,
}

/// What a valid [`VerletList`] follows from ([`VerletList::reference`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ListReference<'a> {
    /// Positions at the last rebuild, in storage order.
    pub(crate) x: &'a [f64],
    /// Positions at the last rebuild, in storage order.
    pub(crate) y: &'a [f64],
    /// The displacement bound accumulated since.
    pub(crate) moved: f64,
    /// The grains reinserted since, in order of reinsertion (storage slots).
    pub(crate) fresh: &'a [u32],
}

/// `dst` becomes a copy of `src`, four values per SIMD load and store (a plain copy is a
/// `memcpy`, whose `rep movsb` costs a counted instruction per byte).
pub(crate) fn copy_positions(dst: &mut Vec<f64>, src: &[f64]) {
    use wide::f64x4;
    dst.resize(src.len(), 0.0);
    let full = src.len() - src.len() % 4;
    for (d, s) in dst[..full]
        .chunks_exact_mut(4)
        .zip(src[..full].chunks_exact(4))
    {
        let v = f64x4::new([s[0], s[1], s[2], s[3]]);
        d.copy_from_slice(&v.to_array());
    }
    dst[full..].copy_from_slice(&src[full..]);
}

pub(crate) use crate::scene::boundary::min_image;

/// Slab `t`'s pairs (of `bounds`) at positions `x`, `y` into `sp.own`, by the chunked search
/// over its slots (over the positions copied at the sort; the traversal after a restore, which
/// copies none), then those whose second grain another slab owns into `sp.cross` of that
/// slab, in order.
fn search_slab(
    cells: &CellList,
    (x, y): (&[f64], &[f64]),
    (bounds, t): (&[usize], usize),
    cut2: f64,
    sp: &mut SlabPairs,
) {
    let (own, cross) = (&mut sp.own, &mut sp.cross);
    let (b0, b1) = (bounds[t], bounds[t + 1]);
    cells.pairs_within_slots(x, y, b0..b1, cut2, own);
    for &(i, j) in own.iter() {
        debug_assert!((b0..b1).contains(&(i as usize)));
        let j = j as usize;
        if j < b0 || j >= b1 {
            cross[owner(bounds, j)].push((i, j as u32));
        }
    }
}

/// What the band lists of a rebuild need: the grains near the obstacle, near the inlet, and
/// near a non-periodic edge.
#[derive(Clone, Copy)]
struct Bands {
    obstacle: Option<(f64, f64, f64)>,
    skin: f64,
    range: f64,
    grain_pairs: bool,
    periodic_x: bool,
    periodic_y: bool,
    lx: f64,
    ly: f64,
}

impl Bands {
    fn of(l: &VerletList, range: f64) -> Self {
        Self {
            obstacle: l.obstacle,
            skin: l.skin,
            range,
            grain_pairs: l.grain_pairs,
            periodic_x: l.periodic_x,
            periodic_y: l.periodic_y,
            lx: l.lx,
            ly: l.ly,
        }
    }

    /// Appends the grains of `grains` (in index order) to the near-obstacle, inlet-band and
    /// edge lists. Every grain moves less than skin/2 before the next rebuild, so the lists
    /// stay complete: within reach + skin/2 of the obstacle centre now, or (inlet band)
    /// within d + skin of a grain reinserted at x = d/2 (which itself stays within skin/2 of
    /// it), or within skin of a non-periodic edge.
    fn collect(
        &self,
        x: &[f64],
        y: &[f64],
        grains: std::ops::Range<usize>,
        [near, band, edge]: &mut [Vec<u32>; 3],
    ) {
        let b0 = grains.start;
        let (x, y) = (&x[grains.clone()], &y[grains]);
        let ids = (b0 as u32..).zip(x.iter().zip(y));
        if let Some((cx, cy, reach)) = self.obstacle {
            let r = reach + 0.5 * self.skin;
            let r2 = r * r;
            for (i, (&xi, &yi)) in ids.clone() {
                let (dx, dy) = (xi - cx, yi - cy);
                if dx * dx + dy * dy < r2 {
                    near.push(i);
                }
            }
        }
        if self.grain_pairs {
            let e = 0.5 * self.range + self.range + self.skin;
            for (i, (&xi, _)) in ids.clone() {
                if xi < e || (self.periodic_x && xi > self.lx - e) {
                    band.push(i);
                }
            }
        }
        let (sx, sy) = (!self.periodic_x, !self.periodic_y);
        if sx || sy {
            let (lx, ly, m) = (self.lx, self.ly, self.skin);
            for (i, (&xi, &yi)) in ids {
                if (sx && (xi < m || xi >= lx - m)) || (sy && (yi < m || yi >= ly - m)) {
                    edge.push(i);
                }
            }
        }
    }
}

impl VerletList {
    /// A list for `n` grains with interaction range `range` and the given skin.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        n: usize,
        lx: f64,
        ly: f64,
        range: f64,
        skin: f64,
        periodic_x: bool,
        periodic_y: bool,
        grain_pairs: bool,
        obstacle: Option<(f64, f64, f64)>,
    ) -> Self {
        Self {
            grain_pairs,
            obstacle,
            near_obstacle: Vec::with_capacity(n),
            band: Vec::with_capacity(n),
            edge: Vec::with_capacity(n),
            skin,
            cells: CellList::new(n, lx, ly, range + skin, periodic_x, periodic_y),
            pairs: Vec::with_capacity(4 * n),
            bounds: Vec::new(),
            slabs: Vec::new(),
            moved: 0.0,
            x_ref: Vec::with_capacity(n),
            y_ref: Vec::with_capacity(n),
            keep_positions: true,
            fresh: vec![false; n],
            fresh_list: Vec::new(),
            lx,
            ly,
            periodic_x,
            periodic_y,
            valid: false,
            rebuilds: 0,
            #[cfg(test)]
            no_bands: false,
        }
    }

    /// Keeps the pairs slab by slab for grains sorted into `slabs` slabs of index
    /// (the engine's `slabs` module); the caller sorts the grains before every rebuild
    /// ([`VerletList::is_valid`]; `Simulation` does both under `run.reorder`).
    pub fn with_slabs(mut self, n: usize, slabs: usize) -> Self {
        let slabs = slabs.max(1);
        self.bounds = slab_bounds(n, slabs);
        self.slabs = (0..slabs)
            .map(|_| SlabPairs {
                own: Vec::with_capacity(4 * n / slabs),
                cross: vec![Vec::new(); slabs],
                lists: Default::default(),
            })
            .collect();
        self.pairs = Vec::new();
        self
    }

    /// Keeps no copy of the positions at each rebuild: the caller keeps them (the ballistic
    /// scheme's references are those positions), and [`VerletList::reference`] gives none.
    pub(crate) fn positions_kept_elsewhere(&mut self) {
        self.keep_positions = false;
        self.x_ref = Vec::new();
        self.y_ref = Vec::new();
    }

    /// Whether the list is up to date (no rebuild needed before the next force evaluation).
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// The listed pairs, in list order, as consecutive runs (one per slab, or one).
    pub(crate) fn pair_runs(&self) -> impl Iterator<Item = &[(u32, u32)]> + '_ {
        let single = self.bounds.is_empty().then_some(&self.pairs[..]);
        single
            .into_iter()
            .chain(self.slabs.iter().map(|s| &s.own[..]))
    }

    /// Marks the list stale (e.g. after the state was edited from outside).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Marks grain `i` as reinserted since the last rebuild.
    pub fn mark_fresh(&mut self, i: usize) {
        if !self.fresh[i] {
            self.fresh[i] = true;
            self.fresh_list.push(i as u32);
        }
    }

    /// Adds one drift's displacement bound (Δt × the largest speed); marks the list stale
    /// once the total exceeds `skin/2`.
    pub fn add_displacement_bound(&mut self, d: f64) {
        self.moved += d;
        if self.moved > 0.5 * self.skin || self.moved.is_nan() {
            self.valid = false;
        }
    }

    /// The bound on every grain's displacement since the last rebuild.
    pub(crate) fn displacement_bound(&self) -> f64 {
        self.moved
    }

    /// Rebuilds the list if it is stale.
    pub fn update(&mut self, x: &[f64], y: &[f64], range: f64) {
        if !self.valid {
            self.rebuild(x, y, range, Search::Build);
        }
    }

    /// Rebuilds the list of grains sorted into slabs: the caller has just built
    /// [`VerletList::cells`] and permuted the grains into its order
    /// ([`CellList::renumber_in_order`]), and may have copied the positions for the chunked
    /// search ([`CellList::gather_in_order`]; without the copies the traversal finds the same
    /// pairs). Each slab's pairs are found on its own thread when `parallel` (on the current
    /// rayon pool).
    pub(crate) fn rebuild_sorted(&mut self, x: &[f64], y: &[f64], range: f64, parallel: bool) {
        self.rebuild(x, y, range, Search::Slabs(parallel));
    }

    /// Rebuilds the list of grains just permuted into the cell order of
    /// [`VerletList::cells`]' last [`CellList::build_gathered`], whose copies are now their
    /// positions `x`, `y` ([`CellList::renumber_gathered_in_order`]; [`cell_order`]): the
    /// pairs of the search over them, without a second build.
    pub(crate) fn rebuild_in_cell_order(&mut self, x: &[f64], y: &[f64], range: f64) {
        self.rebuild(x, y, range, Search::Gathered);
    }

    /// `search`: how the cells are had (module [`Search`]).
    fn rebuild(&mut self, x: &[f64], y: &[f64], range: f64, search: Search) {
        let cut = range + self.skin;
        let cut2 = cut * cut;
        self.pairs.clear();
        let bands = Bands::of(self, range);
        if let Search::Slabs(parallel) = search {
            // Each slab's pairs and band lists on its own thread; the band lists are then
            // joined in slab order, which is index order.
            let (cells, bounds, grain_pairs) = (&self.cells, &self.bounds[..], self.grain_pairs);
            // Copies, if any, are these positions (the sort just made them).
            debug_assert!(cells
                .gathered_positions()
                .is_none_or(|(xs, ys)| xs == x && ys == y));
            let each = |t: usize, s: PerSlab<SlabPairs>| {
                let sp = &mut s.0[0];
                sp.own.clear();
                sp.cross.iter_mut().for_each(Vec::clear);
                let (b0, b1) = (bounds[t], bounds[t + 1]);
                if grain_pairs {
                    search_slab(cells, (x, y), (bounds, t), cut2, sp);
                }
                sp.lists.iter_mut().for_each(Vec::clear);
                bands.collect(x, y, b0..b1, &mut sp.lists);
            };
            over_slabs(
                PerSlab(&mut self.slabs[..]),
                bounds,
                0,
                parallel,
                &each,
                &|(), ()| (),
            );
            // The copies are not read again before the next sort.
            self.cells.forget_gathered();
            let mut lists = [&mut self.near_obstacle, &mut self.band, &mut self.edge];
            lists.iter_mut().for_each(|l| l.clear());
            for sp in &self.slabs {
                for (l, part) in lists.iter_mut().zip(&sp.lists) {
                    l.extend_from_slice(part);
                }
            }
        } else {
            if self.grain_pairs {
                // The traversal of `for_each_candidate_by_grain` over positions copied into
                // cell order, without a branch per candidate: the same pairs in the same order.
                match search {
                    Search::Build => self.cells.build_gathered(x, y),
                    // The copies are the positions (the caller permuted the grains into them).
                    _ => debug_assert!(matches!(
                        self.cells.gathered_positions(),
                        Some((xs, ys)) if xs == x && ys == y
                    )),
                }
                self.cells.pairs_within(x, y, cut2, &mut self.pairs);
            }
            // The copies are not read again before the next build.
            self.cells.forget_gathered();
            let mut lists = [
                std::mem::take(&mut self.near_obstacle),
                std::mem::take(&mut self.band),
                std::mem::take(&mut self.edge),
            ];
            lists.iter_mut().for_each(Vec::clear);
            bands.collect(x, y, 0..x.len(), &mut lists);
            let [near, band, edge] = lists;
            (self.near_obstacle, self.band, self.edge) = (near, band, edge);
        }
        self.moved = 0.0;
        for &f in &self.fresh_list {
            self.fresh[f as usize] = false;
        }
        self.fresh_list.clear();
        if self.keep_positions {
            copy_positions(&mut self.x_ref, x);
            copy_positions(&mut self.y_ref, y);
        }
        self.valid = true;
        self.rebuilds += 1;
    }

    /// What the list follows from while it is valid (module docs): the positions it was built
    /// from (empty when kept elsewhere), the displacement bound since, and the grains
    /// reinserted since in order of reinsertion; `None` while it is stale (the next force evaluation rebuilds it from the
    /// grains as they are then).
    pub(crate) fn reference(&self) -> Option<ListReference<'_>> {
        self.valid.then_some(ListReference {
            x: &self.x_ref,
            y: &self.y_ref,
            moved: self.moved,
            fresh: &self.fresh_list,
        })
    }

    /// Makes this new list (of [`VerletList::new`], with slabs if the saved one had them)
    /// the one whose [`VerletList::reference`] was `r`: rebuilt from its positions as its
    /// last rebuild built it, then its displacement bound and fresh grains restored, and the
    /// rebuild count set to `rebuilds`. With slabs, the positions must be in the order of
    /// their cells, as the sorting at every rebuild leaves them; an error otherwise, or when
    /// an array does not fit the list's grains.
    pub(crate) fn restore(
        &mut self,
        r: ListReference<'_>,
        range: f64,
        rebuilds: u64,
    ) -> Result<(), String> {
        let n = self.fresh.len();
        if r.x.len() != n || r.y.len() != n {
            return Err(format!(
                "{} and {} reference positions for {n} grains",
                r.x.len(),
                r.y.len()
            ));
        }
        if !(0.0..=0.5 * self.skin).contains(&r.moved) {
            return Err(format!(
                "displacement bound {} since the last rebuild, past skin/2 = {}",
                r.moved,
                0.5 * self.skin
            ));
        }
        if self.bounds.is_empty() {
            self.rebuild(r.x, r.y, range, Search::Build);
        } else {
            // Without copies for the chunked search: the slabs' pairs come from the traversal,
            // so that a checkpoint's continuation also checks that the two searches agree.
            self.cells.build(r.x, r.y);
            if self
                .cells
                .order()
                .iter()
                .enumerate()
                .any(|(k, &o)| o as usize != k)
            {
                return Err("the grains are not in the cell order of their last rebuild".into());
            }
            self.cells.renumber_in_order();
            self.rebuild(r.x, r.y, range, Search::Slabs(false));
        }
        self.moved = r.moved;
        for &i in r.fresh {
            if i as usize >= n || self.fresh[i as usize] {
                return Err(format!("fresh grain slot {i} out of range or repeated"));
            }
            self.mark_fresh(i as usize);
        }
        self.rebuilds = rebuilds;
        Ok(())
    }

    fn bands_usable(&self) -> bool {
        #[cfg(test)]
        if self.no_bands {
            return false;
        }
        self.valid
    }

    /// Every grain that can have left the box through a non-periodic edge since the last
    /// rebuild — those within `skin` of such an edge at the rebuild (every grain has moved less
    /// than `skin/2` since) and the grains reinserted since — or `None` when the list is stale
    /// (then the caller scans all grains). Grains may repeat.
    pub fn exit_candidates(&self) -> Option<impl Iterator<Item = usize> + '_> {
        self.bands_usable().then(|| {
            self.edge
                .iter()
                .chain(&self.fresh_list)
                .map(|&j| j as usize)
        })
    }

    /// Every grain that can lie within `d + skin/2` of the inlet line x = d/2 now — the inlet
    /// band listed at the last rebuild plus the grains reinserted since — or `None` when the
    /// list is stale or keeps no band (then the caller scans all grains). Grains may repeat.
    pub fn inlet_candidates(&self) -> Option<impl Iterator<Item = usize> + '_> {
        (self.bands_usable() && self.grain_pairs).then(|| {
            self.band
                .iter()
                .chain(&self.fresh_list)
                .map(|&j| j as usize)
        })
    }

    /// Calls `f(i, j)` for every pair involving a fresh grain that may interact: each fresh
    /// grain with every non-fresh grain of the inlet band, then the pairs of fresh grains
    /// (each once).
    pub fn fresh_pairs(&self, mut f: impl FnMut(usize, usize)) {
        for (k, &i) in self.fresh_list.iter().enumerate() {
            let i = i as usize;
            for &j in &self.band {
                let j = j as usize;
                if !self.fresh[j] {
                    f(i, j);
                }
            }
            for &j in &self.fresh_list[k + 1..] {
                f(i, j as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::min_image;

    /// The minimum image lies in [−l/2, l/2] and differs from the input by a multiple of l
    /// (for inputs within 1.5 l, the range the engine gives it); without periodicity it is the
    /// input.
    #[test]
    fn min_image_is_the_nearest_image() {
        let l = 7.0;
        for k in -100..=100 {
            let d = 1.49 * l * k as f64 / 100.0;
            let m = min_image(d, l, true);
            assert!(m.abs() <= 0.5 * l, "{d} -> {m}");
            let shift = (d - m) / l;
            assert!((shift - shift.round()).abs() < 1e-12, "{d} -> {m}");
            assert_eq!(min_image(d, l, false), d);
        }
    }
}
