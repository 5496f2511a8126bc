//! What reads the contacts of the current state without stepping it: the elastic energy of
//! every contact (for conservation checks) and the grain–grain pairs the force loop treats
//! as touching (for tests against a brute-force search).

use crate::config::Config;
use crate::neighbors::{min_image, VerletList};
use crate::scene::boundary::Edges;
use crate::scene::Scene;
use crate::state::grain::RADIUS;
use crate::state::history::{body_key, pair_key};
use crate::state::State;
use granlift_contact::{ContactGeometry, Model, Vector};
use granlift_geom::{Obstacle as _, Point};

/// Elastic energy of all current contacts (grain–grain, grain–obstacle and grain–wall),
/// each by the contact law's [`Model::energy`] (`½ κ δ²` for the linear laws, plus
/// `½ κ_t |ξ|²` of the tangential spring of a history law, with the displacement stored
/// for the contact; `hertz_history`: `(2/5) κ √R_eff δ^{5/2}` plus `½ κ_t √(δ R_eff) |ξ|²`),
/// for conservation checks. Builds a cell list of its own.
pub(crate) fn potential_energy(config: &Config, scene: &Scene, state: &State) -> f64 {
    let law = *scene.law();
    granlift_contact::for_law!(law, l => potential_energy_of(config, scene, state, &l))
}

/// [`potential_energy`] with the law `law`.
fn potential_energy_of<M: Model>(config: &Config, scene: &Scene, state: &State, law: &M) -> f64 {
    let diam = 2.0 * RADIUS;
    let (p, ids, table) = (&state.p, &state.ids, &state.history);
    // The stored displacement of a contact, turned to the order asked for.
    let shear = |(key, sign): (u64, f64)| {
        let [sx, sy] = table.get(key);
        Vector::new(sign * sx, sign * sy)
    };
    let id = |i: usize| ids.get(i).copied().unwrap_or(i as u32);
    let mut e = 0.0;
    if config.flow.grain_grain {
        let (s, edges) = (&config.system, Edges::of(config));
        let mut cells = crate::neighbors::cells::CellList::new(
            p.len(),
            s.lx,
            s.ly,
            diam,
            edges.x.periodic,
            edges.y.periodic,
        );
        cells.build(&p.x, &p.y);
        cells.for_each_candidate(&p.x, &p.y, |i, j, dx, dy| {
            let delta = Vector::new(dx, dy);
            if let Some(g) = ContactGeometry::disk_disk(delta, RADIUS, RADIUS, 0.5, 1.0) {
                e += law.energy(&g, shear(pair_key(id(i), id(j))));
            }
        });
    }
    let fixed = |distance: f64, normal: Vector, arm: Vector| {
        ContactGeometry::disk_surface(distance, normal, arm, RADIUS, 1.0, 1.0)
    };
    for i in 0..p.len() {
        if let Some(el) = scene.obstacle() {
            let cp = el.closest_point(Point::new(p.x[i], p.y[i]));
            if let Some(g) = fixed(cp.distance, cp.normal, cp.point - el.centre()) {
                let g = if M::USES_CURVATURE {
                    g.with_curvature(RADIUS, el.radius_of_curvature(cp.point))
                } else {
                    g
                };
                let key = body_key(id(i), crate::state::history::OBSTACLE);
                e += law.energy(&g, shear((key, 1.0)));
            }
        }
        if Edges::of(config).y.wall {
            let walls = [
                (p.y[i], 1.0, crate::state::history::WALL_LOW),
                (
                    config.system.ly - p.y[i],
                    -1.0,
                    crate::state::history::WALL_HIGH,
                ),
            ];
            for (dist, n, body) in walls {
                if let Some(g) = fixed(dist, Vector::new(0.0, n), Vector::zeros()) {
                    e += law.energy(&g, shear((body_key(id(i), body), 1.0)));
                }
            }
        }
    }
    e
}

/// The grain–grain pairs `(min, max)` that the force loop treats as touching at the
/// current positions, as found through the neighbour list (listed pairs plus the fresh
/// grains' pairs), sorted. A diagnostic for tests against a brute-force search; allocates.
pub(crate) fn touching_pairs(
    config: &Config,
    state: &State,
    nl: &VerletList,
) -> Vec<(usize, usize)> {
    let (lx, ly) = (config.system.lx, config.system.ly);
    let edges = Edges::of(config);
    let (px, py) = (edges.x.periodic, edges.y.periodic);
    let (x, y) = (&state.p.x, &state.p.y);
    let mut out = Vec::new();
    let mut visit = |i: usize, j: usize| {
        let dx = min_image(x[i] - x[j], lx, px);
        let dy = min_image(y[i] - y[j], ly, py);
        if dx * dx + dy * dy < 4.0 * RADIUS * RADIUS {
            out.push((i.min(j), i.max(j)));
        }
    };
    for &(i, j) in nl.pair_runs().flatten() {
        if !(nl.fresh[i as usize] || nl.fresh[j as usize]) {
            visit(i as usize, j as usize);
        }
    }
    nl.fresh_pairs(&mut visit);
    out.sort_unstable();
    out
}
