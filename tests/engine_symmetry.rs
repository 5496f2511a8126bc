//! Symmetry of the full simulation (grain–grain contacts on): a circle feels no mean lift
//! (within 3 standard errors), and tilts φ and −φ give opposite lifts within their errors.

use granlift::engine::{Config, Simulation, Summary};

fn small(k: f64, phi: f64, seed: u64) -> Summary {
    let mut cfg = Config::default();
    cfg.system.n = 625;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.system.seed = seed;
    cfg.obstacle.a = 5.0;
    cfg.obstacle.k = k;
    cfg.obstacle.phi = phi;
    cfg.run.thermal_steps = 5_000;
    cfg.run.measure_steps = 40_000;
    cfg.run.block = 500;
    let mut sim = Simulation::new(cfg).unwrap();
    let wall = sim.run(&mut |_| {}).unwrap();
    sim.summary(wall).unwrap()
}

#[test]
fn circle_has_no_lift_and_mirror_tilts_have_opposite_lift() {
    let c = small(1.0, 0.3, 3);
    let circle = c.lift.mean.unwrap();
    assert!(
        circle.abs() < 3.0 * c.lift.sem.unwrap(),
        "circle lift {circle} ± {:?}",
        c.lift.sem
    );
    let p = small(0.5, -0.6, 4);
    let m = small(0.5, 0.6, 5);
    let err = (p.lift.sem.unwrap().powi(2) + m.lift.sem.unwrap().powi(2)).sqrt();
    let (lp, lm) = (p.lift.mean.unwrap(), m.lift.mean.unwrap());
    assert!(
        lp > 3.0 * p.lift.sem.unwrap(),
        "lift at φ=−0.6 should be clearly positive: {lp}"
    );
    assert!((lp + lm).abs() < 3.0 * err, "{lp} vs {lm} ± {err}");
}
