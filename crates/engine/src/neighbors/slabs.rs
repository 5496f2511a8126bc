//! Domain decomposition for `run.reorder = true`: the grains kept sorted by cell and cut into
//! `T = run.threads` contiguous slabs of index, each slab worked on by one thread
//! (owner computes).
//!
//! At every neighbour-list rebuild the grains are permuted into the cell list's order (cells in
//! row-major order, grains of a cell by their previous index), so that a range of indices is a
//! band of cell rows: slab `t` holds the grains `bounds[t]..bounds[t+1]` (equal counts, cut at
//! multiples of 4 for the SIMD integrator). Each grain keeps its identity in
//! [`crate::Simulation::ids`].
//!
//! Why the results do not depend on `T`: the serial run sums the force on a grain over the
//! listed pairs in list order, `F_g = Σ_{p ∋ g} F_p` in the order of `p`. The list is
//! generated grain by grain in index order, so it is the concatenation of the slabs' lists
//! `G_0, G_1, …` (pairs whose first grain is in slab `s`). Thread `t` walks `G_t` and, from
//! every other slab `s`, the pairs of `G_s` whose second grain is in slab `t` (`cross[s][t]`),
//! in the order of `s`: for each of its grains that is the serial list filtered to the pairs
//! touching it, in the same order. It adds the contact force only to its own grains, so a
//! pair across a slab boundary is evaluated by both threads with the same arithmetic, and
//! each grain's sum has the same terms in the same order as with one thread. The integrator
//! acts grain by grain, and the reductions (largest speed, counts) are maxima and integer
//! sums, which do not depend on the order either.
//!
//! Rayon's `join` runs its first closure on the calling thread, so with two threads slab 0
//! stays on the thread that drives the run and slab 1 on the other in every phase: each
//! core keeps its grains in its own cache, and only the pairs across a slab boundary read the
//! other core's lines (docs/performance.md, step 15).

use super::VerletList;
use crate::state::grain::RADIUS;
use crate::state::particles::Particles;
use crate::state::State;

/// Runs `work` on the current thread while the other workers of the current rayon pool (one
/// per other core at most) poll for jobs instead of going to sleep, and returns what `work`
/// returns.
///
/// A rayon worker that finds no job sleeps after a few dozen rounds, and waking it takes
/// 20–30 µs here (`cargo bench --bench threads`), longer than half a slab phase of the large
/// case: the caller would then run the other slab too, and the slab would change cores. Polling
/// keeps each slab's job on its own worker.
pub(crate) fn keeping_workers_awake<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    use std::sync::atomic::AtomicBool;
    let done = AtomicBool::new(false);
    // No more pollers than there are other cores: with more threads than cores they would
    // take turns with the working threads.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let others = rayon::current_num_threads().min(cores).saturating_sub(1);
    let poll = || poll_until(&done);
    let mut out = None;
    rayon::scope(|s| {
        for _ in 0..others {
            s.spawn(|_| poll());
        }
        // Set when `work` returns or unwinds: a panic in it (an observer's, say) must stop
        // the pollers, or the scope would wait for them for ever instead of passing the panic on.
        let _stop = SetOnDrop(&done);
        out = Some(work());
    });
    out.expect("the scope ran `work`")
}

/// Sets its flag when dropped, on return or while unwinding from a panic, so that whoever
/// polls the flag ([`poll_until`]) stops either way.
struct SetOnDrop<'a>(&'a std::sync::atomic::AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, std::sync::atomic::Ordering::Release);
    }
}

/// Spins until `done` is set, running any pending rayon job meanwhile (the job that will set
/// it among them, when no other worker has taken it). Every few hundred idle rounds (≈ 10 µs)
/// it also yields to the operating system, so that with more threads than cores a spinning
/// thread does not hold a core that a working one needs for a whole time slice.
fn poll_until(done: &std::sync::atomic::AtomicBool) {
    let mut idle = 0u32;
    while !done.load(std::sync::atomic::Ordering::Acquire) {
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle = 0;
            continue;
        }
        idle += 1;
        if idle % 256 == 0 {
            std::thread::yield_now();
        } else {
            std::hint::spin_loop();
        }
    }
}

/// Something that can be cut at a slab boundary into two pieces for two threads.
pub(crate) trait Piece: Send + Sized {
    /// Splits off the first `slabs` slabs, which hold `grains` grains.
    fn split(self, slabs: usize, grains: usize) -> (Self, Self);
}

/// A slice indexed by grain: cut at the grain count.
impl<T: Send> Piece for &mut [T] {
    fn split(self, _slabs: usize, grains: usize) -> (Self, Self) {
        self.split_at_mut(grains)
    }
}

/// A slice with one element per slab: cut at the slab count.
pub(crate) struct PerSlab<'a, T>(pub &'a mut [T]);

impl<T: Send> Piece for PerSlab<'_, T> {
    fn split(self, slabs: usize, _grains: usize) -> (Self, Self) {
        let (a, b) = self.0.split_at_mut(slabs);
        (PerSlab(a), PerSlab(b))
    }
}

impl<A: Piece, B: Piece> Piece for (A, B) {
    fn split(self, slabs: usize, grains: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split(slabs, grains);
        let (b0, b1) = self.1.split(slabs, grains);
        ((a0, b0), (a1, b1))
    }
}

/// Runs `f(t, piece of slab t)` for every slab described by `bounds` (grain index bounds,
/// `bounds.len() − 1` slabs, the first numbered `first`), halving recursively with
/// `rayon::join` when `parallel`, in slab order otherwise, and folds the results with
/// `combine`. `combine` must not depend on the order of its operands' evaluation (a maximum,
/// an integer sum), so the result is the same either way.
pub(crate) fn over_slabs<P: Piece, R: Send>(
    piece: P,
    bounds: &[usize],
    first: usize,
    parallel: bool,
    f: &(impl Fn(usize, P) -> R + Sync),
    combine: &(impl Fn(R, R) -> R + Sync),
) -> R {
    let slabs = bounds.len() - 1;
    if slabs == 1 {
        return f(first, piece);
    }
    let m = slabs / 2;
    let (a, b) = piece.split(m, bounds[m] - bounds[0]);
    let (lo, hi) = (&bounds[..=m], &bounds[m..]);
    let (ra, rb) = if parallel {
        // The first half on this thread, which then polls until the second half is done
        // rather than waiting inside `join`: a rayon worker waiting there falls asleep after
        // a few dozen idle rounds, and waking it took 8–25 µs per phase here.
        let done = std::sync::atomic::AtomicBool::new(false);
        rayon::join(
            || {
                let r = over_slabs(a, lo, first, parallel, f, combine);
                poll_until(&done);
                r
            },
            || {
                // Set on return and on a panic, which `join` then passes to the caller
                // once the first half has stopped polling.
                let _done = SetOnDrop(&done);
                over_slabs(b, hi, first + m, parallel, f, combine)
            },
        )
    } else {
        (
            over_slabs(a, lo, first, parallel, f, combine),
            over_slabs(b, hi, first + m, parallel, f, combine),
        )
    };
    combine(ra, rb)
}

/// Slab bounds for `n` grains in `slabs` slabs: equal counts, interior bounds rounded to
/// multiples of 4.
pub(crate) fn slab_bounds(n: usize, slabs: usize) -> Vec<usize> {
    let slabs = slabs.max(1);
    (0..=slabs)
        .map(|t| {
            if t == slabs {
                n
            } else {
                ((t * n / slabs) / 4 * 4).min(n)
            }
        })
        .collect()
}

/// The slab holding grain `j` (`bounds` increasing, `bounds[0] = 0`, `j < n`).
#[inline(always)]
pub(crate) fn owner(bounds: &[usize], j: usize) -> usize {
    bounds[1..].partition_point(|&b| b <= j)
}

/// Sorts the grains of `state` by cell (the order of a fresh [`crate::neighbors::cells::CellList::build`]) and
/// rebuilds the neighbour list `nl` for the new indices (`sort`: the arrays being filled), slab by slab on the current pool when
/// `parallel`. Called when the list is stale, with the forces zeroed (so they need no
/// permuting).
pub(crate) fn sort_into_slabs(
    state: &mut State,
    nl: &mut VerletList,
    (scratch, id_scratch): &mut (Particles, Vec<u32>),
    parallel: bool,
) {
    let n = state.p.len();
    if state.ids.len() != n {
        // A state saved before grain identities were kept: they were the indices.
        state.ids = (0..n as u32).collect();
    }
    // The cells of the grains, slab by slab (each thread its own grains, which are still
    // the ones it sorted at the last rebuild, nearly all in its own cache), then the
    // counting sort on this thread.
    {
        let (cells, bounds) = (&mut nl.cells, &nl.bounds[..]);
        let g = cells.geometry();
        let (x, y) = (&state.p.x[..n], &state.p.y[..n]);
        let fill = |t: usize, cell: &mut [u32]| {
            let (x, y) = (&x[bounds[t]..], &y[bounds[t]..]);
            for ((c, &xi), &yi) in cell.iter_mut().zip(x).zip(y) {
                *c = g.cell(xi, yi);
            }
        };
        over_slabs(
            &mut cells.cells_mut()[..n],
            bounds,
            0,
            parallel,
            &fill,
            &|(), ()| (),
        );
        cells.build_from_cells(n);
    }
    for a in [
        &mut scratch.x,
        &mut scratch.y,
        &mut scratch.vx,
        &mut scratch.vy,
        &mut scratch.omega,
    ] {
        a.resize(n, 0.0);
    }
    id_scratch.resize(n, 0);
    {
        let order = nl.cells.order();
        let p = &state.p;
        let ids = &state.ids[..n];
        let (x, y, vx, vy, om) = (&p.x[..n], &p.y[..n], &p.vx[..n], &p.vy[..n], &p.omega[..n]);
        let piece = (
            &mut scratch.x[..n],
            (
                &mut scratch.y[..n],
                (
                    &mut scratch.vx[..n],
                    (
                        &mut scratch.vy[..n],
                        (&mut scratch.omega[..n], &mut id_scratch[..n]),
                    ),
                ),
            ),
        );
        type Dest<'a> = (
            &'a mut [f64],
            (
                &'a mut [f64],
                (
                    &'a mut [f64],
                    (&'a mut [f64], (&'a mut [f64], &'a mut [u32])),
                ),
            ),
        );
        let bounds = &nl.bounds;
        // Each thread gathers its own slab: its grains land in its cache.
        let gather = |t: usize, (sx, (sy, (svx, (svy, (som, sid))))): Dest<'_>| {
            let order = &order[bounds[t]..bounds[t + 1]];
            for (k, &o) in order.iter().enumerate() {
                let o = o as usize;
                sx[k] = x[o];
                sy[k] = y[o];
                svx[k] = vx[o];
                svy[k] = vy[o];
                som[k] = om[o];
                sid[k] = ids[o];
            }
        };
        over_slabs(piece, bounds, 0, parallel, &gather, &|(), ()| ());
    }
    std::mem::swap(&mut state.p.x, &mut scratch.x);
    std::mem::swap(&mut state.p.y, &mut scratch.y);
    swap_sorted_in(state, (scratch, id_scratch));
    let p = &state.p;
    nl.cells.renumber_in_order();
    // The positions as the chunked search reads them (padded copies), when pairs are listed.
    if nl.grain_pairs {
        nl.cells.gather_in_order(&p.x, &p.y);
    }
    nl.rebuild_sorted(&p.x, &p.y, 2.0 * RADIUS, parallel);
}

/// Swaps the velocities, spins and identities gathered into `scratch` (the new order) into
/// `state`, the old ones into `scratch`: the end of a sort by cell, here and in
/// [`crate::neighbors::cell_order`] (each places the positions itself). The forces are zero at
/// a sort and need no permuting.
pub(crate) fn swap_sorted_in(
    state: &mut State,
    (scratch, id_scratch): (&mut Particles, &mut Vec<u32>),
) {
    let p = &mut state.p;
    std::mem::swap(&mut p.vx, &mut scratch.vx);
    std::mem::swap(&mut p.vy, &mut scratch.vy);
    std::mem::swap(&mut p.omega, &mut scratch.omega);
    std::mem::swap(&mut state.ids, id_scratch);
    debug_assert!(p.fx.iter().chain(&p.fy).chain(&p.torque).all(|&f| f == 0.0));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_cover_every_grain_once_and_owner_inverts_them() {
        for n in [0usize, 1, 5, 17, 1000, 10_001] {
            for slabs in 1..=5 {
                let b = slab_bounds(n, slabs);
                assert_eq!(b.len(), slabs + 1);
                assert_eq!((b[0], b[slabs]), (0, n));
                assert!(b.windows(2).all(|w| w[0] <= w[1]));
                for j in 0..n {
                    let t = owner(&b, j);
                    assert!(b[t] <= j && j < b[t + 1], "n {n} slabs {slabs} j {j}");
                }
            }
        }
    }

    /// Runs `f` on a thread of its own inside a two-thread pool and returns its panic's
    /// message, or `None` if it returned; a run that hangs fails the test (after a generous
    /// limit) instead of the suite.
    fn panic_of(f: impl FnOnce() + Send + 'static) -> Option<String> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap();
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pool.install(f)));
            let _ = tx.send(r.err().map(|p| match p.downcast::<&str>() {
                Ok(s) => s.to_string(),
                Err(p) => p.downcast::<String>().map(|s| *s).unwrap_or_default(),
            }));
        });
        rx.recv_timeout(std::time::Duration::from_secs(120))
            .expect("the parallel phase hung instead of passing the panic on")
    }

    /// A panic in either half of a parallel slab phase, or in the work that
    /// `keeping_workers_awake` runs, reaches the caller: the half or the pollers that wait
    /// for a flag are released by it (they spun for ever when the second half panicked).
    #[test]
    fn a_panic_in_a_slab_phase_reaches_the_caller() {
        for bad in [0usize, 1] {
            let got = panic_of(move || {
                let b = slab_bounds(100, 2);
                let mut v = [0u8; 100];
                over_slabs(
                    &mut v[..],
                    &b,
                    0,
                    true,
                    &|t, _: &mut [u8]| {
                        if t == bad {
                            panic!("slab {t} panics");
                        }
                    },
                    &|(), ()| (),
                );
            });
            assert_eq!(got.as_deref(), Some(format!("slab {bad} panics").as_str()));
        }
        let got = panic_of(|| {
            keeping_workers_awake(|| panic!("the work panics"));
        });
        assert_eq!(got.as_deref(), Some("the work panics"));
    }

    #[test]
    fn over_slabs_hands_each_slab_its_own_piece() {
        let b = slab_bounds(103, 4);
        for parallel in [false, true] {
            let mut v = vec![usize::MAX; 103];
            let mut seen = [0usize; 4];
            let piece = (&mut v[..], PerSlab(&mut seen[..]));
            let total = over_slabs(
                piece,
                &b,
                0,
                parallel,
                &|t, (grains, slab): (&mut [usize], PerSlab<usize>)| {
                    grains.iter_mut().for_each(|g| *g = t);
                    slab.0[0] = grains.len();
                    grains.len()
                },
                &|a, b| a + b,
            );
            assert_eq!(total, 103);
            for (j, &t) in v.iter().enumerate() {
                assert_eq!(t, owner(&b, j));
            }
            for t in 0..4 {
                assert_eq!(seen[t], b[t + 1] - b[t]);
            }
        }
    }
}
