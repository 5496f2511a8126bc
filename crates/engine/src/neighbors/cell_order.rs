//! The ballistic scheme's memory order: at every neighbour-list rebuild the grains are
//! permuted into the cell list's order (cells in row-major order, the grains of a cell by
//! their previous index), so that index order is space order. The active grains, their
//! partners, the checked pairs and the rebuild's own passes then walk the arrays nearly in
//! order, where in placement order every grain visited is a cache line of its own in each
//! array (docs/performance.md, "Grains in cell order").
//!
//! Each grain keeps its identity in [`crate::Simulation::ids`] (the contact history, the
//! observers and every output in identity order name grains by it), as in the slab layout
//! ([`crate::neighbors::slabs`]), which sorts the same way for the stepped scheme. The order
//! is a function of the positions and the previous order only, so a run stays a pure
//! function of its configuration and seed, for any thread count.
//!
//! The sort costs one gather per array at a rebuild: the positions come from the cell
//! build's own copies ([`CellList::build_gathered`]), which the pair search then reads as
//! they are ([`VerletList::rebuild_in_cell_order`]).
//!
//! [`CellList::build_gathered`]: crate::neighbors::cells::CellList::build_gathered

use super::VerletList;
use crate::state::grain::RADIUS;
use crate::state::particles::Particles;
use crate::state::State;

/// Permutes the grains of `state` into the cell order of their positions and rebuilds `nl`
/// for the new indices; `also(order)` permutes whatever else is kept per grain
/// (`order[k]` is the old index of the grain now at `k`). Called when the list is stale, every
/// position current and the forces zero (they need no permuting); `scratch` holds the arrays
/// being filled, swapped in afterwards.
pub(crate) fn sort_into_cells(
    state: &mut State,
    nl: &mut VerletList,
    (scratch, id_scratch): &mut (Particles, Vec<u32>),
    also: impl FnOnce(&[u32]),
) {
    let n = state.p.len();
    if state.ids.len() != n {
        // A state saved before grain identities were kept: they were the indices.
        state.ids = (0..n as u32).collect();
    }
    let p = &mut state.p;
    nl.cells.build_gathered(&p.x[..n], &p.y[..n]);
    for a in [&mut scratch.vx, &mut scratch.vy, &mut scratch.omega] {
        a.resize(n, 0.0);
    }
    id_scratch.resize(n, 0);
    {
        let order = &nl.cells.order()[..n];
        let (vx, vy, om, ids) = (&p.vx[..n], &p.vy[..n], &p.omega[..n], &state.ids[..n]);
        let dest = scratch.vx[..n]
            .iter_mut()
            .zip(&mut scratch.vy[..n])
            .zip(&mut scratch.omega[..n])
            .zip(&mut id_scratch[..n]);
        for ((((svx, svy), som), sid), &o) in dest.zip(order) {
            let o = o as usize;
            *svx = vx[o];
            *svy = vy[o];
            *som = om[o];
            *sid = ids[o];
        }
        also(order);
    }
    if let Some((xs, ys)) = nl.cells.gathered_positions() {
        p.x[..n].copy_from_slice(xs);
        p.y[..n].copy_from_slice(ys);
    } else {
        // Not reached (the build gathers): the positions through the order, as the rest.
        for a in [&mut scratch.x, &mut scratch.y] {
            a.resize(n, 0.0);
        }
        let order = &nl.cells.order()[..n];
        for ((sx, sy), &o) in scratch.x[..n]
            .iter_mut()
            .zip(&mut scratch.y[..n])
            .zip(order)
        {
            *sx = p.x[o as usize];
            *sy = p.y[o as usize];
        }
        std::mem::swap(&mut p.x, &mut scratch.x);
        std::mem::swap(&mut p.y, &mut scratch.y);
    }
    super::slabs::swap_sorted_in(state, (scratch, id_scratch));
    nl.cells.renumber_gathered_in_order();
    nl.rebuild_in_cell_order(&state.p.x, &state.p.y, 2.0 * RADIUS);
}

#[cfg(test)]
mod tests {
    use crate::{Config, Simulation};

    /// Under the ballistic scheme, after every rebuild the grains are stored in the cell order
    /// of their positions at it (the ballistic references), the identities stay a permutation
    /// that names the same grains (each identity's velocity follows it: between rebuilds a
    /// ballistic grain's velocity does not change), and the scheme's flags followed them (no
    /// missed contact is counted).
    #[test]
    fn the_ballistic_scheme_keeps_the_grains_in_cell_order() {
        let mut cfg = Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly) = (625, 50.0, 50.0);
        cfg.obstacle.a = 5.0;
        let mut s = Simulation::new(cfg).unwrap();
        let n = s.state.p.len();
        let (mut rebuilds, mut sorted_checks, mut moved) = (s.nlist.rebuilds, 0, 0);
        for _ in 0..1500 {
            let before: Vec<(u32, u64)> = s
                .state
                .ids
                .iter()
                .zip(&s.state.p.vx)
                .map(|(&id, v)| (id, v.to_bits()))
                .collect();
            let was_ballistic: Vec<bool> = s.ballistic.active.iter().map(|a| !a).collect();
            s.step().unwrap();
            if s.nlist.rebuilds == rebuilds {
                continue;
            }
            rebuilds = s.nlist.rebuilds;
            let saved = s.ballistic.saved().expect("engaged after a rebuild");
            let g = s.nlist.cells.geometry();
            let cells: Vec<u32> = (0..n).map(|k| g.cell(saved.x0[k], saved.y0[k])).collect();
            assert!(
                cells.windows(2).all(|w| w[0] <= w[1]),
                "stored in cell order after rebuild {rebuilds}"
            );
            sorted_checks += 1;
            let mut by_id = vec![None; n];
            for (k, &id) in s.state.ids.iter().enumerate() {
                assert!(by_id[id as usize].replace(k).is_none(), "ids a permutation");
            }
            // A grain ballistic through the step kept its velocity: its identity names it.
            for (k, &(id, v)) in before.iter().enumerate() {
                if was_ballistic[k] {
                    let now = by_id[id as usize].unwrap();
                    assert_eq!(s.state.p.vx[now].to_bits(), v, "grain {id}");
                    moved += (now != k) as usize;
                }
            }
        }
        assert!(sorted_checks > 20, "{sorted_checks} rebuilds seen");
        assert!(moved > 0, "the sort moved grains");
        assert_eq!(s.meas.diagnostics.missed_contacts, 0);
    }
}
