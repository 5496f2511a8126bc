//! Initial placement and the boundaries along the flow (docs/model.md).
//!
//! - Initial state: grains at uniformly random positions, each accepted only if it overlaps no
//!   grain placed before it (across periodic edges too) and lies outside the circle of radius
//!   `a + d/2` around the obstacle centre; all start with velocity `(U, 0)`.
//! - Reinsertion: a grain with `x ≥ L_X` (downstream exit) or `x < 0` (upstream exit,
//!   counted) is put at `x = d/2` at a random `y` where it overlaps no other grain, with
//!   velocity `(U, u_y)`, `u_y` uniform in `[−fU, fU]`, and no spin. After `run.insert_tries`
//!   failed tries it goes to the freest position tried and the failure is counted.
//!
//! - Open y boundary (`boundary_y = "reinsert"`): a grain leaving through y = 0 or y = L_Y is
//!   reinserted the same way (counted as a lateral exit).
//!
//! Every draw comes from the simulation's seeded PCG64 stream, in a fixed order.

use crate::config::{BoundaryX, BoundaryY};
use crate::sim::{Simulation, RADIUS};
use crate::EngineError;
use granlift_geom::Obstacle as _;
use rand::Rng;

/// Tries per grain during initial placement.
const PLACE_TRIES: usize = 100_000;

impl Simulation {
    fn y_range(&self) -> (f64, f64) {
        let ly = self.config.system.ly;
        match self.config.flow.boundary_y {
            BoundaryY::Periodic | BoundaryY::Reinsert => (0.0, ly),
            BoundaryY::Walls => (RADIUS, ly - RADIUS),
        }
    }

    #[inline]
    fn min_image_dy(&self, dy: f64) -> f64 {
        crate::neighbors::min_image(
            dy,
            self.config.system.ly,
            self.config.flow.boundary_y == BoundaryY::Periodic,
        )
    }

    pub(crate) fn place_initial(&mut self) -> Result<(), EngineError> {
        let s = self.config.system.clone();
        let n = s.n as usize;
        let (y0, y1) = self.y_range();
        let (x0, x1) = match self.config.flow.boundary_x {
            BoundaryX::Periodic => (0.0, s.lx),
            BoundaryX::Reinsert => (RADIUS, s.lx - RADIUS),
        };
        let periodic_x = self.config.flow.boundary_x == BoundaryX::Periodic;
        // A placement grid of unit cells holding the grains placed so far (setup only).
        let gx = (s.lx.floor() as usize).max(1);
        let gy = (s.ly.floor() as usize).max(1);
        let (wx, wy) = (s.lx / gx as f64, s.ly / gy as f64);
        let mut grid: Vec<Vec<u32>> = vec![Vec::new(); gx * gy];
        let excl = self
            .scene
            .obstacle
            .as_ref()
            .map(|e| (e.centre(), e.circumradius() + RADIUS));
        let u = self.config.flow.u;
        for i in 0..n {
            let mut placed = false;
            for _ in 0..PLACE_TRIES {
                let x = x0 + (x1 - x0) * self.state.rng.random::<f64>();
                let y = y0 + (y1 - y0) * self.state.rng.random::<f64>();
                if let Some((c, r)) = excl {
                    if (x - c.x).powi(2) + (y - c.y).powi(2) < r * r {
                        continue;
                    }
                }
                let cx = ((x / wx) as isize).clamp(0, gx as isize - 1);
                let cy = ((y / wy) as isize).clamp(0, gy as isize - 1);
                let mut free = true;
                'search: for oy in -1..=1 {
                    for ox in -1..=1 {
                        let (nx, ny) = (cx + ox, cy + oy);
                        let nx = if periodic_x {
                            nx.rem_euclid(gx as isize)
                        } else {
                            nx
                        };
                        let ny = if self.config.flow.boundary_y == BoundaryY::Periodic {
                            ny.rem_euclid(gy as isize)
                        } else {
                            ny
                        };
                        if nx < 0 || ny < 0 || nx >= gx as isize || ny >= gy as isize {
                            continue;
                        }
                        for &j in &grid[ny as usize * gx + nx as usize] {
                            let j = j as usize;
                            let dx = crate::neighbors::min_image(
                                x - self.state.p.x[j],
                                s.lx,
                                periodic_x,
                            );
                            let dy = self.min_image_dy(y - self.state.p.y[j]);
                            if dx * dx + dy * dy < 4.0 * RADIUS * RADIUS {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
                if free {
                    self.state.p.x[i] = x;
                    self.state.p.y[i] = y;
                    self.state.p.vx[i] = u;
                    self.state.p.vy[i] = 0.0;
                    self.state.p.omega[i] = 0.0;
                    grid[cy as usize * gx + cx as usize].push(i as u32);
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(EngineError::Placement {
                    placed: i,
                    n,
                    tries: PLACE_TRIES,
                });
            }
        }
        Ok(())
    }

    /// Reinserts the grains that left through a non-periodic edge (the periodic directions are
    /// wrapped during the drift): lateral exits first, then those along x, each in index order.
    /// The grains looked at come from the neighbour list's edge band when it is current (every
    /// grain outside the box is in it), else from all grains; sorted, they are visited in the
    /// same order either way, so the random draws and the result do not depend on the choice.
    pub(crate) fn apply_boundaries(&mut self) {
        let (lx, ly) = (self.config.system.lx, self.config.system.ly);
        let lateral = self.config.flow.boundary_y == BoundaryY::Reinsert;
        let along = self.config.flow.boundary_x == BoundaryX::Reinsert;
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
        let (y0, y1) = self.y_range();
        let mut best = (f64::MIN, 0.0);
        let tries = self.config.run.insert_tries as usize;
        let mut found = false;
        for _ in 0..tries {
            let y = y0 + (y1 - y0) * self.state.rng.random::<f64>();
            let mut min_d2 = f64::MAX;
            for &j in &self.scratch.inlet {
                let j = j as usize;
                let dx = x_new - self.state.p.x[j];
                let dy = self.min_image_dy(y - self.state.p.y[j]);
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
