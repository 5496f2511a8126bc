//! Cell lists: the O(N) neighbour search.
//!
//! The box `[0, L_X) × [0, L_Y)` is cut into `n_x × n_y` cells of side at least the interaction
//! range (one grain diameter), so every interacting pair sits in the same or adjacent cells.
//! The list is rebuilt every step by counting sort: `cell_of[i]`, then `start[c]..start[c+1]`
//! indexes `sorted`, the grains of cell `c` in increasing index order. Pairs are visited once,
//! over each cell and the half shell of neighbours {E, NW, N, NE}; across a periodic edge the
//! neighbour's image is shifted by ±L, so the displacement is exact without a minimum-image
//! rounding. The visiting order depends only on positions, which keeps the force sums
//! deterministic. `brute_force_pairs` (tests only) is the O(N²) reference its tests compare against.
//!
//! The neighbour list's search ([`CellList::pairs_within`]) walks the same traversal over the
//! positions copied into cell order during the sort ([`CellList::build_gathered`]), four
//! candidates at a time with the cutoff test as a lane mask: the same pairs in the same order,
//! with no branch per candidate. The slab layout searches each slab's slots the same way
//! ([`CellList::pairs_within_slots`]) over copies taken once the grains are in cell order
//! ([`CellList::gather_in_order`]).

/// A cell list over the simulation box.
#[derive(Debug, Clone)]
pub struct CellList {
    nx: usize,
    ny: usize,
    wx: f64,
    wy: f64,
    lx: f64,
    ly: f64,
    periodic_x: bool,
    periodic_y: bool,
    cell_of: Vec<u32>,
    start: Vec<u32>,
    /// The grains in cell order, then [`PAD`] entries (grain 0) that the chunked pair search
    /// ([`CellList::pairs_within`]) reads past the end of a run and masks out.
    sorted: Vec<u32>,
    /// Whether `sorted` is the identity ([`CellList::renumber_in_order`]).
    in_order: bool,
    /// The positions in cell order (`xs[k]` is the x of grain `sorted[k]`), then [`PAD`]
    /// zeros: filled by [`CellList::build_gathered`] or, once the grains are in cell order,
    /// [`CellList::gather_in_order`]; read by [`CellList::pairs_within`] and
    /// [`CellList::pairs_within_slots`].
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// Whether `xs`, `ys` hold the grains' current positions in cell order (set by the two
    /// fills above, cleared by every build without a gather, by
    /// [`CellList::renumber_in_order`] and by [`CellList::forget_gathered`]).
    gathered: bool,
}

/// Entries past the last grain of the cell-ordered arrays, and the lanes of the chunked pair
/// search, which reads up to `PAD` slots past the end of a run (`PAD` for an empty one).
const PAD: usize = 4;
// `push_within` spells out four lanes (the `f64x4`s, a four-bit mask) and takes a slot's
// lane as `c & (PAD − 1)`.
const _: () = assert!(PAD == 4);

/// The map from positions to cells of a [`CellList`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellGeometry {
    nx: usize,
    ny: usize,
    wx: f64,
    wy: f64,
}

impl CellGeometry {
    /// The cell (row-major, x fastest) of the position `(x, y)`; positions outside the box
    /// (by rounding) go to the nearest edge cell.
    #[inline(always)]
    pub(crate) fn cell(&self, x: f64, y: f64) -> u32 {
        let cx = ((x / self.wx) as isize).clamp(0, self.nx as isize - 1) as usize;
        let cy = ((y / self.wy) as isize).clamp(0, self.ny as isize - 1) as usize;
        (cy * self.nx + cx) as u32
    }
}

const HALF_SHELL: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

impl CellList {
    /// A cell list for `n` grains in an `lx × ly` box with cells of side `≥ range`.
    /// Periodic directions need at least three cells, so `lx`, `ly ≥ 3 range` there.
    pub fn new(n: usize, lx: f64, ly: f64, range: f64, periodic_x: bool, periodic_y: bool) -> Self {
        let nx = ((lx / range).floor() as usize).max(1);
        let ny = ((ly / range).floor() as usize).max(1);
        Self {
            nx,
            ny,
            wx: lx / nx as f64,
            wy: ly / ny as f64,
            lx,
            ly,
            periodic_x,
            periodic_y,
            cell_of: vec![0; n],
            start: vec![0; nx * ny + 1],
            sorted: vec![0; n + PAD],
            in_order: false,
            xs: Vec::new(),
            ys: Vec::new(),
            gathered: false,
        }
    }

    /// The number of grains.
    fn n(&self) -> usize {
        self.cell_of.len()
    }

    /// Rebuilds the list for the current positions (no allocation).
    pub fn build(&mut self, x: &[f64], y: &[f64]) {
        let g = self.geometry();
        for (c, (&xi, &yi)) in self.cell_of.iter_mut().zip(x.iter().zip(y)) {
            *c = g.cell(xi, yi);
        }
        self.build_from_cells(x.len());
    }

    /// How positions map to cells, detached from the list so that several threads can fill
    /// [`CellList::cells_mut`] at once.
    pub(crate) fn geometry(&self) -> CellGeometry {
        CellGeometry {
            nx: self.nx,
            ny: self.ny,
            wx: self.wx,
            wy: self.wy,
        }
    }

    /// The cell of every grain, to be filled (with [`CellGeometry::cell`]) before
    /// [`CellList::build_from_cells`].
    pub(crate) fn cells_mut(&mut self) -> &mut [u32] {
        &mut self.cell_of
    }

    /// [`CellList::build`] for `n` grains whose cells are already in [`CellList::cells_mut`]:
    /// the counting sort.
    pub(crate) fn build_from_cells(&mut self, n: usize) {
        self.sort_cells::<false>(n, &[], &[]);
    }

    /// [`CellList::build`], and the positions copied into cell order in the same pass (for
    /// [`CellList::pairs_within`]).
    pub(crate) fn build_gathered(&mut self, x: &[f64], y: &[f64]) {
        let g = self.geometry();
        for (c, (&xi, &yi)) in self.cell_of.iter_mut().zip(x.iter().zip(y)) {
            *c = g.cell(xi, yi);
        }
        self.sort_cells::<true>(x.len(), x, y);
    }

    /// The counting sort of the `n` grains' cells; `GATHER`: `x`, `y` (`n` long) are copied
    /// into cell order as each grain is placed.
    fn sort_cells<const GATHER: bool>(&mut self, n: usize, x: &[f64], y: &[f64]) {
        let m = self.nx * self.ny;
        self.in_order = false;
        self.gathered = GATHER;
        if GATHER {
            self.xs.resize(n + PAD, 0.0);
            self.ys.resize(n + PAD, 0.0);
        }
        // Every array sliced to its length once and each cell clamped to the last (which
        // `CellGeometry::cell` already does), so that the loops carry no bounds checks.
        let start = &mut self.start[..m + 1];
        let (cells, sorted) = (&self.cell_of[..n], &mut self.sorted[..n]);
        start.fill(0);
        for &c in cells {
            start[(c as usize).min(m - 1) + 1] += 1;
        }
        let mut sum = 0;
        for s in &mut start[1..] {
            sum += *s;
            *s = sum;
        }
        // Fill by a moving cursor per cell; reuses `start` shifted by one as the cursor.
        if GATHER {
            let (x, y) = (&x[..n], &y[..n]);
            let (xs, ys) = (&mut self.xs[..n], &mut self.ys[..n]);
            for (i, &c) in cells.iter().enumerate() {
                let c = (c as usize).min(m - 1);
                let k = start[c] as usize;
                if let (Some(s), Some(sx), Some(sy)) =
                    (sorted.get_mut(k), xs.get_mut(k), ys.get_mut(k))
                {
                    *s = i as u32;
                    *sx = x[i];
                    *sy = y[i];
                }
                start[c] += 1;
            }
        } else {
            for (i, &c) in cells.iter().enumerate() {
                let c = (c as usize).min(m - 1);
                if let Some(s) = sorted.get_mut(start[c] as usize) {
                    *s = i as u32;
                }
                start[c] += 1;
            }
        }
        for c in (1..=m).rev() {
            start[c] = start[c - 1];
        }
        start[0] = 0;
    }

    /// Calls `f(i, j, dx, dy)` once for every pair closer than `range` in the cell sense
    /// (candidates; the caller applies the exact cutoff), with `(dx, dy) = r_i − r_j` including
    /// the periodic image shift.
    #[inline]
    pub fn for_each_candidate(
        &self,
        x: &[f64],
        y: &[f64],
        mut f: impl FnMut(usize, usize, f64, f64),
    ) {
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        for cy in 0..ny {
            for cx in 0..nx {
                let c = (cy * nx + cx) as usize;
                let own = &self.sorted[self.start[c] as usize..self.start[c + 1] as usize];
                if own.is_empty() {
                    continue;
                }
                for (k, &i) in own.iter().enumerate() {
                    let i = i as usize;
                    for &j in &own[k + 1..] {
                        let j = j as usize;
                        f(i, j, x[i] - x[j], y[i] - y[j]);
                    }
                }
                for &(ox, oy) in &HALF_SHELL {
                    let (mut ncx, mut ncy) = (cx + ox, cy + oy);
                    let (mut sx, mut sy) = (0.0, 0.0);
                    if ncx < 0 || ncx >= nx {
                        if !self.periodic_x {
                            continue;
                        }
                        sx = if ncx < 0 { -self.lx } else { self.lx };
                        ncx = ncx.rem_euclid(nx);
                    }
                    if ncy >= ny {
                        if !self.periodic_y {
                            continue;
                        }
                        sy = self.ly;
                        ncy -= ny;
                    }
                    let nc = (ncy * nx + ncx) as usize;
                    let other = &self.sorted[self.start[nc] as usize..self.start[nc + 1] as usize];
                    for &i in own {
                        let i = i as usize;
                        for &j in other {
                            let j = j as usize;
                            f(i, j, x[i] - (x[j] + sx), y[i] - (y[j] + sy));
                        }
                    }
                }
            }
        }
    }
}

impl CellList {
    /// The same candidate pairs as [`CellList::for_each_candidate`], grouped by their first
    /// grain: for every grain `i` (cells in row-major order, grains of a cell in index order)
    /// `f(i, j, dx, dy)` for each candidate `j`.
    ///
    /// Away from the box edges the candidates of `i` are two contiguous runs of `sorted`: the
    /// grains after `i` in its own cell followed by the east cell, and the three cells of the
    /// row above (NW, N, NE). Two loops of a few grains each instead of five loops over cells
    /// that hold about one grain each (cells of side `d + skin` in a stream of area fraction
    /// ≈ 0.2) leave far fewer mispredicted loop exits; edge cells take the general path with
    /// image shifts.
    #[inline]
    pub fn for_each_candidate_by_grain(
        &self,
        x: &[f64],
        y: &[f64],
        f: impl FnMut(usize, usize, f64, f64),
    ) {
        self.for_each_candidate_of_slots(x, y, 0..x.len().min(self.n()), f);
    }

    /// [`CellList::for_each_candidate_by_grain`] for the grains at positions `slots` of the
    /// cell order only (a slab, the engine's `slabs` module), in the same order: the calls for
    /// consecutive ranges, concatenated, are the calls for their union.
    #[inline]
    // `slot` is needed as a position (the runs start after it), and the enumerate form costs
    // 1 % more instructions per step here.
    #[allow(clippy::needless_range_loop)]
    pub fn for_each_candidate_of_slots(
        &self,
        x: &[f64],
        y: &[f64],
        slots: std::ops::Range<usize>,
        f: impl FnMut(usize, usize, f64, f64),
    ) {
        if self.in_order {
            self.candidates_of_slots::<true>(x, y, slots, f)
        } else {
            self.candidates_of_slots::<false>(x, y, slots, f)
        }
    }

    /// The traversal; `IN_ORDER`: `sorted` is the identity, so a slot is its grain and the
    /// runs are read straight from the position arrays.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn candidates_of_slots<const IN_ORDER: bool>(
        &self,
        x: &[f64],
        y: &[f64],
        slots: std::ops::Range<usize>,
        mut f: impl FnMut(usize, usize, f64, f64),
    ) {
        let n = x.len();
        let (x, y) = (&x[..n], &y[..n]);
        let sorted = &self.sorted[..self.n()];
        let mut run = |i: usize, range: std::ops::Range<usize>, sx: f64, sy: f64| {
            if IN_ORDER {
                let (xi, yi) = (x[i], y[i]);
                let range = range.start..range.end.min(n);
                for j in range.clone() {
                    f(i, j, xi - (x[j] + sx), yi - (y[j] + sy));
                }
            } else {
                for &j in &sorted[range] {
                    let j = j as usize;
                    if j < n {
                        f(i, j, x[i] - (x[j] + sx), y[i] - (y[j] + sy));
                    }
                }
            }
        };
        self.runs_of_slots(slots, |_, i, range, sx, sy| run(i, range, sx, sy));
    }

    /// The candidate runs of the grains at positions `slots` of the cell order, in the order
    /// of the traversal ([`CellList::for_each_candidate_by_grain`]): for each slot, in order,
    /// `run(slot, grain, range, sx, sy)` for each run `range` of slots of its candidate
    /// partners (the rest of its own cell and the cell to the east, then the three cells of
    /// the row above), `(sx, sy)` the image shift of that run across a periodic edge. Only the
    /// cells from the first slot's to the last slot's are visited.
    #[inline(always)]
    // `slot` is needed as a position (the runs start after it), as in the traversal it serves.
    #[allow(clippy::needless_range_loop)]
    fn runs_of_slots(
        &self,
        slots: std::ops::Range<usize>,
        mut run: impl FnMut(usize, usize, std::ops::Range<usize>, f64, f64),
    ) {
        let (nx, ny) = (self.nx, self.ny);
        let start = &self.start[..nx * ny + 1];
        let sorted = &self.sorted[..self.n()];
        let slots = slots.start..slots.end.min(sorted.len());
        if slots.is_empty() {
            return;
        }
        // The cells holding the first and last slot.
        let cell_of_slot = |s: usize| start.partition_point(|&b| b as usize <= s) - 1;
        let (c0, c1) = (cell_of_slot(slots.start), cell_of_slot(slots.end - 1));
        for cy in c0 / nx..=c1 / nx {
            // The row above, and its image shift across a periodic top edge.
            let up = if cy + 1 < ny {
                Some(((cy + 1) * nx, 0.0))
            } else if self.periodic_y {
                Some((0, self.ly))
            } else {
                None
            };
            let cx0 = if cy == c0 / nx { c0 % nx } else { 0 };
            let cx1 = if cy == c1 / nx { c1 % nx + 1 } else { nx };
            for cx in cx0..cx1 {
                let c = cy * nx + cx;
                let s0 = (start[c] as usize).max(slots.start);
                let s1 = (start[c + 1] as usize).min(slots.end);
                for slot in s0..s1 {
                    let i = sorted[slot] as usize;
                    let own_end = start[c + 1] as usize;
                    if cx + 1 < nx {
                        run(slot, i, slot + 1..start[c + 2] as usize, 0.0, 0.0);
                    } else {
                        run(slot, i, slot + 1..own_end, 0.0, 0.0);
                        if self.periodic_x {
                            let e = cy * nx;
                            run(
                                slot,
                                i,
                                start[e] as usize..start[e + 1] as usize,
                                self.lx,
                                0.0,
                            );
                        }
                    }
                    let Some((r0, sy)) = up else { continue };
                    if cx >= 1 && cx + 1 < nx {
                        let range = start[r0 + cx - 1] as usize..start[r0 + cx + 2] as usize;
                        run(slot, i, range, 0.0, sy);
                        continue;
                    }
                    for ox in [-1isize, 0, 1] {
                        let mut ncx = cx as isize + ox;
                        let mut sx = 0.0;
                        if ncx < 0 || ncx >= nx as isize {
                            if !self.periodic_x {
                                continue;
                            }
                            sx = if ncx < 0 { -self.lx } else { self.lx };
                            ncx = ncx.rem_euclid(nx as isize);
                        }
                        let nc = r0 + ncx as usize;
                        run(slot, i, start[nc] as usize..start[nc + 1] as usize, sx, sy);
                    }
                }
            }
        }
    }

    /// Appends to `out` every candidate pair of [`CellList::for_each_candidate_by_grain`]
    /// closer than `sqrt(cut2)` (`dx² + dy² < cut2`), in the same order, as `(i, j)`: the pairs
    /// that `for_each_candidate_by_grain` with that test and a push would list, bit for bit.
    /// Needs the last build to be [`CellList::build_gathered`] of the same `x`, `y` (or of
    /// the grains before they were permuted into its order,
    /// [`CellList::renumber_gathered_in_order`]): it falls back to that traversal when the
    /// last build was another or gathered another number of grains; positions changed since,
    /// at the same count, it cannot see (its callers, the rebuilds, gather and search the same
    /// grains back to back).
    ///
    /// Each run of candidate slots is read from the gathered positions in order (no gather
    /// through `sorted` per candidate) four slots at a time, at least once per run: the slots
    /// past the run's end (at most [`PAD`] − 1, inside the padding) are computed and masked
    /// out. Each accepted candidate is written at a cursor that advances by the test's
    /// outcome, so neither the cutoff test nor the end of a run of one to four candidates is
    /// a branch (most runs are that short: cells of side `d + skin` hold about one grain in
    /// the free stream).
    pub(crate) fn pairs_within(&self, x: &[f64], y: &[f64], cut2: f64, out: &mut Vec<(u32, u32)>) {
        let n = self.n();
        let copies = self.xs.len() == n + PAD && self.sorted.len() >= n + PAD;
        if !self.gathered || x.len() != n || y.len() != n || !copies {
            self.for_each_candidate_by_grain(x, y, |i, j, dx, dy| {
                if dx * dx + dy * dy < cut2 {
                    out.push((i as u32, j as u32));
                }
            });
            return;
        }
        self.gathered_pairs_of_slots(0..n, cut2, out);
    }

    /// [`CellList::pairs_within`] of the grains at the slots `slots` only (a slab of grains
    /// in cell order, [`CellList::renumber_in_order`]): the pairs that
    /// [`CellList::for_each_candidate_of_slots`] with the test `dx² + dy² < cut2` and a push
    /// would list, bit for bit and in the same order. Reads the copies of
    /// [`CellList::gather_in_order`] (or of [`CellList::build_gathered`]); without them, that
    /// traversal.
    pub(crate) fn pairs_within_slots(
        &self,
        x: &[f64],
        y: &[f64],
        slots: std::ops::Range<usize>,
        cut2: f64,
        out: &mut Vec<(u32, u32)>,
    ) {
        let n = self.n();
        let copies = self.xs.len() == n + PAD && self.sorted.len() >= n + PAD;
        if !self.gathered || x.len() != n || y.len() != n || !copies {
            self.for_each_candidate_of_slots(x, y, slots, |i, j, dx, dy| {
                if dx * dx + dy * dy < cut2 {
                    out.push((i as u32, j as u32));
                }
            });
            return;
        }
        self.gathered_pairs_of_slots(slots, cut2, out);
    }

    /// The chunked search over the gathered copies, for the grains at `slots`. Inlined into
    /// each caller, as the search was before it served two.
    #[inline(always)]
    fn gathered_pairs_of_slots(
        &self,
        slots: std::ops::Range<usize>,
        cut2: f64,
        out: &mut Vec<(u32, u32)>,
    ) {
        let n = self.n();
        // The callers checked the lengths (they fall back to the traversal otherwise).
        debug_assert!(self.sorted.len() >= n + PAD && self.xs.len() == n + PAD);
        if n == 0 || self.sorted.len() < n + PAD || self.xs.len() != n + PAD {
            return;
        }
        let (sorted, xs, ys) = (
            &self.sorted[..n + PAD],
            &self.xs[..n + PAD],
            &self.ys[..n + PAD],
        );
        self.runs_of_slots(slots, |slot, _, r, sx, sy| {
            push_within(sorted, (xs, ys), slot, r, (sx, sy), cut2, out)
        });
    }

    /// After [`CellList::renumber_in_order`] (the grains permuted into cell order, `x`, `y`
    /// their positions now): copies them into the padded arrays that the chunked search
    /// ([`CellList::pairs_within_slots`]) reads, as [`CellList::build_gathered`] does in its
    /// sort. Nothing is copied when the grains are not in order or the lengths do not fit
    /// (the search then falls back to the traversal).
    pub(crate) fn gather_in_order(&mut self, x: &[f64], y: &[f64]) {
        let n = self.n();
        if !self.in_order || x.len() != n || y.len() != n {
            self.gathered = false;
            return;
        }
        for (dst, src) in [(&mut self.xs, x), (&mut self.ys, y)] {
            // The vector copy of the neighbour list (no `memcpy`), then the padding.
            super::copy_positions(dst, src);
            dst.resize(n + PAD, 0.0);
        }
        self.gathered = true;
    }

    /// The positions copied into cell order by the last [`CellList::build_gathered`] or
    /// [`CellList::gather_in_order`] (`n` each), or `None` when there are no current copies.
    pub(crate) fn gathered_positions(&self) -> Option<(&[f64], &[f64])> {
        let n = self.n();
        (self.gathered && self.xs.len() == n + PAD).then(|| (&self.xs[..n], &self.ys[..n]))
    }

    /// Declares the copies of the last [`CellList::build_gathered`] or
    /// [`CellList::gather_in_order`] stale (the positions move on): the searches and
    /// [`CellList::gathered_positions`] then no longer use them.
    pub(crate) fn forget_gathered(&mut self) {
        self.gathered = false;
    }

    /// [`CellList::renumber_in_order`] after a [`CellList::build_gathered`] whose copies
    /// ([`CellList::gathered_positions`]) the caller made the grains' positions: the copies
    /// are then the positions of the grains in their new order, and
    /// [`CellList::pairs_within`] reads them as they are.
    pub(crate) fn renumber_gathered_in_order(&mut self) {
        let gathered = self.gathered;
        self.renumber_in_order();
        self.gathered = gathered;
    }

    /// The grains in cell order after [`CellList::build`]: position `k` of the order holds
    /// grain `order()[k]`.
    pub fn order(&self) -> &[u32] {
        &self.sorted[..self.n()]
    }

    /// Declares that the grains have just been permuted into the order of the last
    /// [`CellList::build`] (grain `k` is now the one that was `order()[k]`), so the list stays
    /// valid for the new indices without a second build.
    pub fn renumber_in_order(&mut self) {
        let n = self.n();
        for (k, s) in self.sorted[..n].iter_mut().enumerate() {
            *s = k as u32;
        }
        self.in_order = true;
        // The gathered positions stay those of the slots, but the caller rebuilds from the
        // permuted arrays: they are not read again unless the caller says they are the
        // positions now (`renumber_gathered_in_order`) or copies them again
        // (`gather_in_order`).
        self.gathered = false;
        // `cell_of` is build's scratch and is rewritten by the next build.
    }
}

/// The pairs of [`CellList::pairs_within`] between the grain at slot `si` and the slots `r`,
/// shifted by `(sx, sy)`, appended to `out`: four slots at a time in SIMD lanes (each lane the
/// scalar traversal's arithmetic, `d = (x_i − (x_j + s_x), y_i − (y_j + s_y))`, `d_x² + d_y² <
/// cut2`, the same bits), at least once; lanes past the run's end are masked out (they read
/// the padding at worst).
#[inline(always)]
fn push_within(
    sorted: &[u32],
    (xs, ys): (&[f64], &[f64]),
    si: usize,
    r: std::ops::Range<usize>,
    (sx, sy): (f64, f64),
    cut2: f64,
    out: &mut Vec<(u32, u32)>,
) {
    use wide::{f64x4, CmpLt};
    let (Some(&i), Some(&xi), Some(&yi)) = (sorted.get(si), xs.get(si), ys.get(si)) else {
        debug_assert!(false, "slot {si} past the gathered grains");
        return;
    };
    let (xi, yi) = (f64x4::splat(xi), f64x4::splat(yi));
    let (sx, sy, cut2) = (f64x4::splat(sx), f64x4::splat(sy), f64x4::splat(cut2));
    let mut k = r.start;
    loop {
        let (Some(xw), Some(yw), Some(jw)) = (
            xs.get(k..k + PAD),
            ys.get(k..k + PAD),
            sorted.get(k..k + PAD),
        ) else {
            debug_assert!(false, "run {r:?} reads past the padding");
            return;
        };
        let dx = xi - (f64x4::new([xw[0], xw[1], xw[2], xw[3]]) + sx);
        let dy = yi - (f64x4::new([yw[0], yw[1], yw[2], yw[3]]) + sy);
        let near = (dx * dx + dy * dy).cmp_lt(cut2).move_mask() as u32;
        let valid = (1u32 << r.end.saturating_sub(k).min(PAD)) - 1;
        let keep = near & valid;
        // Each slot written at the cursor, which advances if the pair is kept.
        let mut chunk = [(i, 0u32); PAD];
        let mut c = 0;
        for (l, &j) in jw.iter().enumerate() {
            chunk[c & (PAD - 1)].1 = j;
            c += (keep >> l & 1) as usize;
        }
        let base = out.len();
        out.extend_from_slice(&chunk);
        out.truncate(base + c);
        k += PAD;
        if k >= r.end {
            return;
        }
    }
}

#[cfg(test)]
/// O(N²) reference: every pair `(i < j)` closer than `range` under the minimum image
/// convention in the periodic directions, with `r_i − r_j`.
pub(crate) fn brute_force_pairs(
    x: &[f64],
    y: &[f64],
    lx: f64,
    ly: f64,
    range: f64,
    periodic_x: bool,
    periodic_y: bool,
) -> Vec<(usize, usize, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            // Written out, not `neighbors::min_image`: this is the tests' independent reference.
            let mut dx = x[i] - x[j];
            let mut dy = y[i] - y[j];
            if periodic_x {
                dx -= lx * (dx / lx).round();
            }
            if periodic_y {
                dy -= ly * (dy / ly).round();
            }
            if dx * dx + dy * dy < range * range {
                out.push((i, j, dx, dy));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The candidates that `visit` reports closer than 1, as `(i < j, r_i − r_j)`, sorted.
    fn touching(
        visit: impl FnOnce(&mut dyn FnMut(usize, usize, f64, f64)),
    ) -> Vec<(usize, usize, f64, f64)> {
        let mut out = Vec::new();
        visit(&mut |i, j, dx, dy| {
            if dx * dx + dy * dy < 1.0 {
                let (a, b, s) = if i < j { (i, j, 1.0) } else { (j, i, -1.0) };
                out.push((a, b, s * dx, s * dy));
            }
        });
        out.sort_by_key(|p| (p.0, p.1));
        out
    }

    #[test]
    fn cell_list_finds_exactly_the_brute_force_pairs() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        for &(lx, ly, px, py, n) in &[
            (10.0, 10.0, true, true, 300),
            (10.5, 7.3, false, true, 200),
            (9.7, 12.0, true, false, 250),
            (8.0, 8.0, false, false, 150),
            (3.0, 3.2, true, true, 40),
        ] {
            let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * lx).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * ly).collect();
            let mut cl = CellList::new(n, lx, ly, 1.0, px, py);
            cl.build(&x, &y);
            let got = touching(|f| cl.for_each_candidate(&x, &y, f));
            let by_grain = touching(|f| cl.for_each_candidate_by_grain(&x, &y, f));
            assert_eq!(by_grain, got, "by grain, {lx} {ly} {px} {py}");
            // Slot ranges, concatenated, give the whole traversal in the same order.
            let mut whole = Vec::new();
            cl.for_each_candidate_by_grain(&x, &y, |i, j, dx, dy| whole.push((i, j, dx, dy)));
            let cuts = [0, 1, n / 3, n / 3, n / 2 + 1, n - 1, n];
            let mut joined = Vec::new();
            for w in cuts.windows(2) {
                cl.for_each_candidate_of_slots(&x, &y, w[0]..w[1], |i, j, dx, dy| {
                    joined.push((i, j, dx, dy))
                });
            }
            assert_eq!(joined, whole, "slot ranges, {lx} {ly} {px} {py}");
            // The chunked search lists the pairs of the traversal with the cutoff test, in
            // its order, for cutoffs below the cell side and at (about) it.
            for cut in [0.6, 0.999, 1.0] {
                let mut want = Vec::new();
                cl.for_each_candidate_by_grain(&x, &y, |i, j, dx, dy| {
                    if dx * dx + dy * dy < cut * cut {
                        want.push((i as u32, j as u32));
                    }
                });
                let mut gathered = CellList::new(n, lx, ly, 1.0, px, py);
                gathered.build_gathered(&x, &y);
                let mut got = vec![(7, 7)];
                gathered.pairs_within(&x, &y, cut * cut, &mut got);
                assert_eq!(got[0], (7, 7), "appends");
                assert_eq!(
                    &got[1..],
                    &want[..],
                    "chunked, cut {cut}, {lx} {ly} {px} {py}"
                );
                assert!(!want.is_empty());
            }
            // Grains permuted into cell order (the slab layout): the chunked search over slot
            // ranges of the copies of `gather_in_order` lists, range by range, the pairs of
            // the traversal of those ranges with the cutoff test, in its order.
            let order = cl.order().to_vec();
            let xo: Vec<f64> = order.iter().map(|&o| x[o as usize]).collect();
            let yo: Vec<f64> = order.iter().map(|&o| y[o as usize]).collect();
            let mut sorted = CellList::new(n, lx, ly, 1.0, px, py);
            sorted.build(&xo, &yo);
            sorted.renumber_in_order();
            for cut in [0.6, 1.0] {
                let mut want = Vec::new();
                sorted.for_each_candidate_of_slots(&xo, &yo, 0..n, |i, j, dx, dy| {
                    if dx * dx + dy * dy < cut * cut {
                        want.push((i as u32, j as u32));
                    }
                });
                sorted.gather_in_order(&xo, &yo);
                assert!(
                    sorted.gathered_positions().is_some(),
                    "the chunked search runs"
                );
                let mut got = Vec::new();
                for w in cuts.windows(2) {
                    let at = got.len();
                    sorted.pairs_within_slots(&xo, &yo, w[0]..w[1], cut * cut, &mut got);
                    assert!(got[at..]
                        .iter()
                        .all(|&(i, _)| (w[0]..w[1]).contains(&(i as usize))));
                }
                assert_eq!(got, want, "slabs, cut {cut}, {lx} {ly} {px} {py}");
                assert!(!want.is_empty());
                // Without the copies (forgotten), the traversal: the same pairs.
                sorted.forget_gathered();
                assert!(sorted.gathered_positions().is_none());
                let mut plain = Vec::new();
                sorted.pairs_within_slots(&xo, &yo, 0..n, cut * cut, &mut plain);
                assert_eq!(plain, want, "fallback, cut {cut}");
            }
            let want = brute_force_pairs(&x, &y, lx, ly, 1.0, px, py);
            assert_eq!(got.len(), want.len(), "{lx} {ly} {px} {py}");
            for (g, w) in got.iter().zip(&want) {
                assert_eq!((g.0, g.1), (w.0, w.1));
                assert!((g.2 - w.2).abs() < 1e-12 && (g.3 - w.3).abs() < 1e-12);
            }
        }
    }

    /// The chunked search over slot ranges against the traversal, in depth: six boxes, from no
    /// grain to dense cells (runs longer than the four lanes), grains on the edges, every single
    /// slot (and slots past the end), random cuts into slabs (some empty), three cutoffs, and
    /// the whole against the O(N²) reference.
    #[test]
    fn chunked_slot_search_equals_the_traversal() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(99);
        let mut pairs = 0usize;
        for &(lx, ly, px, py) in &[
            (10.0, 10.0, true, true),
            (10.5, 7.3, false, true),
            (9.7, 12.0, true, false),
            (8.0, 8.0, false, false),
            (3.0, 3.2, true, true),
            (3.0, 3.0, false, false),
        ] {
            for &n in &[0usize, 1, 2, 3, 4, 5, 6, 9, 17, 40, 300, 900] {
                let mut x: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * lx).collect();
                let mut y: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * ly).collect();
                // Some grains at 0, at the far edges (clamped) and on a cell edge.
                for k in 0..n.min(6) {
                    (x[k], y[k]) = match k % 3 {
                        0 => (0.0, ly * 0.999_999_999),
                        1 => (lx, 0.0),
                        _ => ((lx / lx.floor()) * 2.0, ly),
                    };
                }
                let mut cl = CellList::new(n, lx, ly, 1.0, px, py);
                cl.build(&x, &y);
                let order = cl.order().to_vec();
                let xo: Vec<f64> = order.iter().map(|&o| x[o as usize]).collect();
                let yo: Vec<f64> = order.iter().map(|&o| y[o as usize]).collect();
                let mut sorted = CellList::new(n, lx, ly, 1.0, px, py);
                sorted.build(&xo, &yo);
                assert!(sorted
                    .order()
                    .iter()
                    .enumerate()
                    .all(|(k, &o)| o as usize == k));
                sorted.renumber_in_order();
                for cut in [0.6, 0.999, 1.0] {
                    let c2 = cut * cut;
                    let trav =
                        |s: &CellList, r: std::ops::Range<usize>, out: &mut Vec<(u32, u32)>| {
                            s.for_each_candidate_of_slots(&xo, &yo, r, |i, j, dx, dy| {
                                if dx * dx + dy * dy < c2 {
                                    out.push((i as u32, j as u32));
                                }
                            })
                        };
                    let mut want = Vec::new();
                    trav(&sorted, 0..n, &mut want);
                    sorted.gather_in_order(&xo, &yo);
                    assert!(
                        sorted.gathered_positions().is_some(),
                        "the chunked search runs"
                    );
                    let mut got = Vec::new();
                    sorted.pairs_within_slots(&xo, &yo, 0..n, c2, &mut got);
                    assert_eq!(got, want, "whole, {n} {lx} {ly} {px} {py} {cut}");
                    let mut single = Vec::new();
                    for k in 0..n + 2 {
                        let (mut a, mut b) = (Vec::new(), Vec::new());
                        trav(&sorted, k..k + 1, &mut a);
                        sorted.pairs_within_slots(&xo, &yo, k..k + 1, c2, &mut b);
                        assert_eq!(a, b, "slot {k}");
                        single.extend(b);
                    }
                    assert_eq!(single, want);
                    for _ in 0..20 {
                        let m = rng.random_range(1..6usize);
                        let mut cuts: Vec<usize> =
                            (0..m).map(|_| rng.random_range(0..=n)).collect();
                        cuts.extend([0, n]);
                        cuts.sort();
                        let mut joined = Vec::new();
                        for w in cuts.windows(2) {
                            let mut a = Vec::new();
                            trav(&sorted, w[0]..w[1], &mut a);
                            let at = joined.len();
                            sorted.pairs_within_slots(&xo, &yo, w[0]..w[1], c2, &mut joined);
                            assert_eq!(&joined[at..], &a[..]);
                        }
                        assert_eq!(joined, want);
                    }
                    pairs += want.len();
                }
                let mut got = Vec::new();
                sorted.pairs_within_slots(&xo, &yo, 0..n, 1.0, &mut got);
                let mut g: Vec<(usize, usize)> = got
                    .iter()
                    .map(|&(i, j)| (i.min(j) as usize, i.max(j) as usize))
                    .collect();
                g.sort();
                let b: Vec<(usize, usize)> = brute_force_pairs(&xo, &yo, lx, ly, 1.0, px, py)
                    .iter()
                    .map(|p| (p.0, p.1))
                    .collect();
                assert_eq!(g, b, "brute force, {n} {lx} {ly} {px} {py}");
                sorted.forget_gathered();
                assert!(sorted.gathered_positions().is_none());
            }
        }
        assert!(pairs > 1000, "{pairs} pairs");
    }
}
