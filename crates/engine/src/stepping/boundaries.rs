//! The boundaries along the flow in the step (docs/model.md, "Boundaries"): what the drift
//! does not do itself, the reinsertion of the grains that left the box.
//!
//! - A grain with `x ≥ L_X` (downstream exit) or `x < 0` (upstream exit, counted) is put at
//!   `x = d/2` at a random `y` where it overlaps no other grain, with velocity `(U, u_y)`,
//!   `u_y` uniform in `[−fU, fU]`, and no spin. After `run.insert_tries` failed tries it goes
//!   to the freest position tried and the failure is counted.
//! - Open y boundary (`boundary_y = "reinsert"`): a grain leaving through y = 0 or y = L_Y is
//!   reinserted the same way (counted as a lateral exit).
//!
//! Every draw comes from the run's seeded PCG64 stream, in a fixed order. The initial
//! placement is the scene's (`crate::scene::boundaries`).

use super::Parts;
use crate::scene::boundary::{min_image, Edges};
use crate::state::grain::RADIUS;
use rand::Rng;

impl Parts<'_> {
    /// Reinserts the grains that left through an edge they exit by (`Boundary::EXITS`; the
    /// drift has done what the other boundaries do): lateral exits first, then those along x,
    /// each in order of identity ([`crate::Simulation::ids`]), so that which grain gets which
    /// draw does not depend on the storage order (sorted by cell under the ballistic scheme
    /// and `run.reorder`).
    /// The grains looked at come from the neighbour list's edge band when it is current (every
    /// grain outside the box is in it), else from all grains; sorted, they are visited in the
    /// same order either way, so the random draws and the result do not depend on the choice.
    pub(crate) fn apply_boundaries(&mut self) {
        let (lx, ly) = (self.config.system.lx, self.config.system.ly);
        let edges = Edges::of(self.config);
        let (lateral, along) = (edges.y.exits, edges.x.exits);
        let mut exits = std::mem::take(&mut self.scratch.exits);
        exits.clear();
        {
            let (x, y) = (&self.state.p.x, &self.state.p.y);
            let out = |i: usize| {
                (lateral && (y[i] < 0.0 || y[i] >= ly)) || (along && (x[i] < 0.0 || x[i] >= lx))
            };
            match self.nlist.exit_candidates() {
                Some(c) => {
                    exits.extend(c.filter(|&i| out(i)).map(|i| i as u32));
                    exits.sort_unstable();
                    exits.dedup();
                }
                None => exits.extend((0..x.len()).filter(|&i| out(i)).map(|i| i as u32)),
            }
            let ids = &self.state.ids;
            if exits.len() > 1 && ids.len() == x.len() {
                exits.sort_unstable_by_key(|&i| ids[i as usize]);
            }
        }
        // A reinsertion without the inlet band (no grain–grain contacts, so no band: the ideal
        // stream) scans every grain's position, so under the ballistic scheme the ballistic
        // grains must be where they are, not where they were at the last rebuild.
        if !exits.is_empty() && self.nlist.inlet_candidates().is_none() && self.ballistic_on() {
            self.materialise_all();
        }
        if lateral {
            for &i in &exits {
                let y = self.state.p.y[i as usize];
                if y < 0.0 || y >= ly {
                    self.meas.diagnostics.lateral_exits += 1;
                    self.reinsert(i as usize);
                }
            }
        }
        if along {
            for &i in &exits {
                let x = self.state.p.x[i as usize];
                if x >= lx {
                    self.meas.diagnostics.downstream_exits += 1;
                    self.reinsert(i as usize);
                } else if x < 0.0 {
                    self.meas.diagnostics.upstream_exits += 1;
                    self.reinsert(i as usize);
                }
            }
        }
        self.scratch.exits = exits;
    }

    /// Reinserts grain `i` at the inlet (module docs) and marks it fresh in the neighbour list.
    fn reinsert(&mut self, i: usize) {
        let x_new = RADIUS;
        // Grains that could touch a grain at x = d/2: from the neighbour list's inlet band
        // when it is current (every such grain is in it), else by scanning all grains. Either
        // way the same set passes the test below, and only its minimum distance is used, so
        // the choice does not change the result.
        self.scratch.inlet.clear();
        let x = &self.state.p.x;
        let near = |j: usize| j != i && x[j] < x_new + 2.0 * RADIUS && x[j] >= 0.0;
        match self.nlist.inlet_candidates() {
            Some(band) => self
                .scratch
                .inlet
                .extend(band.filter(|&j| near(j)).map(|j| j as u32)),
            None => self
                .scratch
                .inlet
                .extend((0..x.len()).filter(|&j| near(j)).map(|j| j as u32)),
        }
        let (y0, y1) = Edges::of(self.config).y.centres;
        let periodic_y = Edges::of(self.config).y.periodic;
        let mut best = (f64::MIN, 0.0);
        let tries = self.config.run.insert_tries as usize;
        let mut found = false;
        for _ in 0..tries {
            let y = y0 + (y1 - y0) * self.state.rng.random::<f64>();
            let mut min_d2 = f64::MAX;
            for &j in &self.scratch.inlet {
                let j = j as usize;
                let dx = x_new - self.state.p.x[j];
                let dy = min_image(y - self.state.p.y[j], self.config.system.ly, periodic_y);
                min_d2 = min_d2.min(dx * dx + dy * dy);
            }
            if min_d2 > best.0 {
                best = (min_d2, y);
            }
            if min_d2 >= 4.0 * RADIUS * RADIUS {
                found = true;
                break;
            }
        }
        if !found {
            self.meas.diagnostics.failed_insertions += 1;
            let overlap = 2.0 * RADIUS - best.0.sqrt();
            let d = &mut self.meas.diagnostics;
            d.max_insertion_overlap = d.max_insertion_overlap.max(overlap);
        }
        let f = self.config.flow.f;
        let u = self.config.flow.u;
        let uy = f * u * (2.0 * self.state.rng.random::<f64>() - 1.0);
        let p = &mut self.state.p;
        p.x[i] = x_new;
        p.y[i] = best.1;
        p.vx[i] = u;
        p.vy[i] = uy;
        p.omega[i] = 0.0;
        p.fx[i] = 0.0;
        p.fy[i] = 0.0;
        p.torque[i] = 0.0;
        self.nlist.mark_fresh(i);
    }
}

#[cfg(test)]
mod tests {
    use crate::config::{BoundaryY, Config};
    use crate::Simulation;

    /// The edge and inlet bands of the neighbour list only narrow down which grains the
    /// boundaries look at: with them and with a scan of all grains, the run is the same to the
    /// last bit, for every y boundary and for the ideal stream.
    #[test]
    fn bands_give_the_same_run_as_scanning_all_grains() {
        for (by, grain_grain) in [
            (BoundaryY::Periodic, true),
            (BoundaryY::Reinsert, true),
            (BoundaryY::Walls, true),
            (BoundaryY::Reinsert, false),
        ] {
            let run = |no_bands: bool| {
                let mut cfg = Config::default();
                cfg.system.n = 400;
                cfg.system.lx = 40.0;
                cfg.system.ly = 40.0;
                cfg.obstacle.a = 4.0;
                cfg.flow.boundary_y = by;
                cfg.flow.grain_grain = grain_grain;
                cfg.flow.f = 0.3;
                let mut sim = Simulation::new(cfg).unwrap();
                sim.nlist.no_bands = no_bands;
                sim.advance(3000, &mut |_| {}).unwrap();
                let d = &sim.meas.diagnostics;
                let exits = d.downstream_exits + d.lateral_exits + d.upstream_exits;
                (sim.state.p.clone(), exits)
            };
            let (banded, exits) = run(false);
            assert!(
                exits > 100,
                "{by:?}: only {exits} exits, the test needs many"
            );
            assert_eq!(banded, run(true).0, "{by:?}, grain_grain = {grain_grain}");
        }
    }
}
