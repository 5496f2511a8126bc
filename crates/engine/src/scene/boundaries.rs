//! Initial placement (docs/model.md, "Initial state"): grains at uniformly random positions,
//! each accepted only if it overlaps no grain placed before it (across periodic edges too) and
//! lies outside the circle of radius `a + d/2` around the obstacle centre (the circumscribed
//! circle of any shape); all start with velocity `(U, 0)`. The reinsertion of grains that
//! leave the box is the step's (`crate::stepping`).
//!
//! Every draw comes from the run's seeded PCG64 stream, in a fixed order.

use super::Scene;
use crate::config::Config;
use crate::scene::boundary::Edges;
use crate::state::grain::RADIUS;
use crate::state::State;
use crate::EngineError;
use granlift_geom::Obstacle as _;
use rand::Rng;

/// Tries per grain during initial placement.
const PLACE_TRIES: usize = 100_000;

/// Places the `system.n` grains of `config` in `state` (module docs), drawing from its
/// generator; an error when a grain finds no free place in [`PLACE_TRIES`] tries.
pub(crate) fn place_initial(
    config: &Config,
    scene: &Scene,
    state: &mut State,
) -> Result<(), EngineError> {
    let s = &config.system;
    let n = s.n as usize;
    let edges = Edges::of(config);
    let ((x0, x1), (y0, y1)) = (edges.x.centres, edges.y.centres);
    let (periodic_x, periodic_y) = (edges.x.periodic, edges.y.periodic);
    // A placement grid of unit cells holding the grains placed so far (setup only).
    let gx = (s.lx.floor() as usize).max(1);
    let gy = (s.ly.floor() as usize).max(1);
    let (wx, wy) = (s.lx / gx as f64, s.ly / gy as f64);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); gx * gy];
    let excl = scene
        .obstacle()
        .map(|e| (e.centre(), e.circumradius() + RADIUS));
    let u = config.flow.u;
    for i in 0..n {
        let mut placed = false;
        for _ in 0..PLACE_TRIES {
            let x = x0 + (x1 - x0) * state.rng.random::<f64>();
            let y = y0 + (y1 - y0) * state.rng.random::<f64>();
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
                    let ny = if periodic_y {
                        ny.rem_euclid(gy as isize)
                    } else {
                        ny
                    };
                    if nx < 0 || ny < 0 || nx >= gx as isize || ny >= gy as isize {
                        continue;
                    }
                    for &j in &grid[ny as usize * gx + nx as usize] {
                        let j = j as usize;
                        let dx =
                            crate::scene::boundary::min_image(x - state.p.x[j], s.lx, periodic_x);
                        let dy =
                            crate::scene::boundary::min_image(y - state.p.y[j], s.ly, periodic_y);
                        if dx * dx + dy * dy < 4.0 * RADIUS * RADIUS {
                            free = false;
                            break 'search;
                        }
                    }
                }
            }
            if free {
                state.p.x[i] = x;
                state.p.y[i] = y;
                state.p.vx[i] = u;
                state.p.vy[i] = 0.0;
                state.p.omega[i] = 0.0;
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
