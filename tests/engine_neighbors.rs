//! The Verlet list (with its skin, its rebuild rule and the "fresh" handling of reinserted
//! grains) finds exactly the touching pairs that an O(N²) search finds, at every step of a
//! run with frequent reinsertions, periodic y, and also periodic x; no pair is visited twice;
//! likewise with the grains sorted into slabs.

use crate::reference::brute_force_pairs;
use granlift::engine::{BoundaryX, BoundaryY, Config, Simulation};

fn check(cfg: Config, steps: usize) {
    let px = cfg.flow.boundary_x == BoundaryX::Periodic;
    let py = cfg.flow.boundary_y == BoundaryY::Periodic;
    let (lx, ly) = (cfg.system.lx, cfg.system.ly);
    let mut sim = Simulation::new(cfg).unwrap();
    let mut touching = 0;
    for step in 0..steps {
        sim.step().unwrap();
        let p = sim.particles();
        let want: Vec<(usize, usize)> = brute_force_pairs(&p.x, &p.y, lx, ly, 1.0, px, py)
            .into_iter()
            .map(|(i, j, _, _)| (i, j))
            .collect();
        let got = sim.touching_pairs();
        assert_eq!(got, want, "step {step}");
        touching += got.len();
    }
    assert!(touching > 100, "the run must exercise contacts");
}

#[test]
fn verlet_list_finds_exactly_the_touching_pairs() {
    let mut cfg = Config::default();
    cfg.system.n = 700;
    cfg.system.lx = 40.0;
    cfg.system.ly = 40.0;
    cfg.obstacle.a = 6.0;
    check(cfg.clone(), 3000);
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.flow.boundary_y = BoundaryY::Reinsert;
    cfg.flow.f = 0.5;
    check(cfg.clone(), 2000);
}

/// The same with the grains sorted by cell into three slabs at every rebuild
/// (`run.reorder`): the pairs found slab by slab are still exactly the touching ones.
#[test]
fn sorted_slabs_find_exactly_the_touching_pairs() {
    let mut cfg = Config::default();
    cfg.system.n = 700;
    cfg.system.lx = 40.0;
    cfg.system.ly = 40.0;
    cfg.obstacle.a = 6.0;
    cfg.run.reorder = true;
    cfg.run.threads = 3;
    check(cfg.clone(), 2000);
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.flow.boundary_y = BoundaryY::Reinsert;
    cfg.flow.f = 0.5;
    check(cfg, 1500);
}
