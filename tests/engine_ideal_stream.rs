//! The central check of the collision code: with grain–grain contacts off (the ideal stream),
//! f = 0, the measured drag equals the dilute-stream theory at the measured upstream area
//! fraction and the grain–obstacle restitution within 3 %, and the lift within three standard
//! errors, the error itself below 1.5 % of the drag. Grain centres hit the curve parallel to the ellipse at d/2, so
//! the theory is that of the enlarged obstacle (which has the same lift).
//!
//! The y boundary is open (`boundary_y = "reinsert"`): in a periodic box the grains reflected
//! off the obstacle (from a 45° face they leave almost vertically) wrap round in y and strike
//! the obstacle's top again, which at k = 0.8, φ = −π/4 lowers the lift 16 % below the theory
//! while the drag still agrees to 0.5 % — a property of that box, not of the dilute limit.

use granlift::contact::restitution::{restitution, RestitutionFormula};
use granlift::engine::{BoundaryY, Config, Simulation};
use granlift::theory::{dilute_force, Obstacle, Stream};
use std::f64::consts::FRAC_PI_4;

/// The theory crate's drag and lift for the enlarged obstacle of the run `s`, at its measured
/// upstream area fraction and at the grain–obstacle restitution of its contact law, computed
/// here from the configuration (not read from the engine's summary).
fn theory(s: &granlift::engine::Summary) -> granlift::theory::DiluteForce {
    let c = &s.config;
    let gamma_n = c.gamma_n().unwrap();
    let e = restitution(
        c.contact.kappa,
        gamma_n,
        1.0,
        RestitutionFormula::Exact,
        c.contact.clip,
    )
    .unwrap();
    let o = Obstacle {
        a: c.obstacle.a,
        k: c.obstacle.k,
        phi: c.obstacle.phi,
    };
    let stream = Stream {
        nu: s.upstream_area_fraction.unwrap(),
        u: c.flow.u,
        m: 1.0,
        d: 1.0,
        e,
    };
    dilute_force(&o, &stream, 0.5).unwrap()
}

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
        let t = theory(&s);
        let (drag, lift) = (s.drag.mean.unwrap(), s.lift.mean.unwrap());
        let drag_err = (drag - t.drag) / t.drag;
        assert!(
            s.drag.sem.unwrap() < 0.01 * t.drag,
            "run too short for the test"
        );
        assert!(
            drag_err.abs() < 0.03,
            "k={k} phi={phi}: drag {drag} vs theory {} ({:+.2} %)",
            t.drag,
            100.0 * drag_err
        );
        // The lift within 3σ, with σ bounded so that 3σ is a test: below 1.5 % of the drag
        // (the lift of k = 0.8, φ = −π/4 is about a third of the drag).
        let sem = s.lift.sem.unwrap();
        assert!(
            sem < 0.015 * t.drag,
            "k={k} phi={phi}: lift error {sem} too large for the test"
        );
        assert!(
            (lift - t.lift).abs() < 3.0 * sem,
            "k={k} phi={phi}: lift {lift} ± {sem} vs theory {}",
            t.lift
        );
        assert_eq!(s.diagnostics.inside_contacts, 0);
    }
}
