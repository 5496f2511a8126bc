//! Placement and reinsertion create no overlaps above 1 % of d, every grain stays in the box
//! (a grain that left it is reinserted), and a run is a pure function of (config, seed): the
//! same seed gives the same summary.

use crate::reference::brute_force_pairs;
use granlift::engine::{Config, Simulation};

#[test]
fn initial_placement_overlaps_nothing() {
    let sim = Simulation::new(Config::default()).unwrap();
    let p = sim.particles();
    let c = Config::default();
    assert!(brute_force_pairs(&p.x, &p.y, c.system.lx, c.system.ly, 1.0, false, true).is_empty());
    let e = sim.obstacle().unwrap();
    for i in 0..p.len() {
        let r = ((p.x[i] - e.centre().x).powi(2) + (p.y[i] - e.centre().y).powi(2)).sqrt();
        assert!(r >= e.a() + 0.5);
    }
}

#[test]
fn reinsertion_keeps_count_and_creates_no_overlap_and_is_reproducible() {
    let mut cfg = Config::default();
    cfg.system.n = 900;
    cfg.system.lx = 60.0;
    cfg.system.ly = 60.0;
    cfg.obstacle.a = 6.0;
    cfg.run.thermal_steps = 2_000;
    cfg.run.measure_steps = 8_000;
    let run = |cfg: &Config| {
        let mut sim = Simulation::new(cfg.clone()).unwrap();
        sim.run(&mut |_| {}).unwrap();
        // Every grain is back in the box (none lost outside it by a missed reinsertion).
        let p = sim.particles();
        let inside = (0..p.len())
            .filter(|&i| {
                (0.0..cfg.system.lx).contains(&p.x[i]) && (0.0..cfg.system.ly).contains(&p.y[i])
            })
            .count();
        assert_eq!(inside, 900, "grains outside the box");
        let mut v = serde_json::to_value(sim.summary(0.0).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("perf");
        (v, sim.measurements().diagnostics)
    };
    let (a, d) = run(&cfg);
    assert!(
        d.downstream_exits > 100,
        "the test must exercise reinsertion"
    );
    assert!(d.max_insertion_overlap <= 0.01);
    assert_eq!(d.failed_insertions, 0);
    let (b, _) = run(&cfg);
    assert_eq!(a, b, "same seed, same summary");
    cfg.system.seed = 2;
    let (c, _) = run(&cfg);
    assert_ne!(a, c);
}
