//! The central check of the collision code: with grain–grain contacts off (the ideal stream),
//! f = 0, the measured drag equals the dilute-stream theory at the measured upstream area
//! fraction and the grain–obstacle restitution within 3 %, and the lift within its
//! statistical error (or 5 %). Grain centres hit the curve parallel to the ellipse at d/2, so
//! the theory is that of the enlarged obstacle (which has the same lift).
//!
//! The y boundary is open (`boundary_y = "reinsert"`): in a periodic box the grains reflected
//! off the obstacle (from a 45° face they leave almost vertically) wrap round in y and strike
//! the obstacle's top again, which at k = 0.8, φ = −π/4 lowers the lift 16 % below the theory
//! while the drag still agrees to 0.5 % — a property of that box, not of the dilute limit.

use granlift::engine::{BoundaryY, Config, Simulation};
use std::f64::consts::FRAC_PI_4;

fn ideal(k: f64, phi: f64, seed: u64) -> granlift::engine::Summary {
    let mut cfg = Config::default();
    cfg.system.seed = seed;
    cfg.obstacle.k = k;
    cfg.obstacle.phi = phi;
    cfg.flow.grain_grain = false;
    cfg.flow.f = 0.0;
    cfg.flow.boundary_y = BoundaryY::Reinsert;
    cfg.run.thermal_steps = 10_000;
    // Long enough that the drag's standard error is below 1 %, so 3 % is a real test.
    cfg.run.measure_steps = 150_000;
    let mut sim = Simulation::new(cfg).unwrap();
    let wall = sim.run(&mut |_| {}).unwrap();
    sim.summary(wall).unwrap()
}

#[test]
fn ideal_stream_matches_dilute_theory() {
    for (k, phi) in [(0.8, -FRAC_PI_4), (0.8, 0.0), (1.0, -FRAC_PI_4), (1.0, 0.0)] {
        let s = ideal(k, phi, 7);
        let t = s.theory.unwrap();
        let drag_err = (s.drag.mean - t.drag_enlarged) / t.drag_enlarged;
        assert!(
            s.drag.sem.unwrap() < 0.01 * t.drag_enlarged,
            "run too short for the test"
        );
        assert!(
            drag_err.abs() < 0.03,
            "k={k} phi={phi}: drag {} vs theory {} ({:+.2} %)",
            s.drag.mean,
            t.drag_enlarged,
            100.0 * drag_err
        );
        let sem = s.lift.sem.unwrap();
        let lift_ok = (s.lift.mean - t.lift).abs() < 3.0 * sem
            || (s.lift.mean - t.lift).abs() < 0.05 * t.lift.abs();
        assert!(
            lift_ok,
            "k={k} phi={phi}: lift {} ± {sem} vs theory {}",
            s.lift.mean, t.lift
        );
        assert_eq!(s.diagnostics.inside_contacts, 0);
    }
}
