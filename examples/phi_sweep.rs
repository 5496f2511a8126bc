//! A sweep over the tilt φ in code: one run per φ, its lift with the block-corrected standard
//! error, beside the dilute-stream theory at the measured area fraction.
//!
//! `cargo run --release --example phi_sweep` runs a small, short system (seconds); pass
//! `--paper` for the paper's small system and run length (N = 2500, 10⁵ + 10⁶ steps per φ).
//! For ensembles, many φ and SLURM, use `granlift sweep` (docs/sweeps.md) instead.

use granlift::engine::{Config, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paper = std::env::args().any(|a| a == "--paper");
    println!(
        "{:>8} {:>10} {:>9} {:>7} {:>10} {:>8}",
        "phi", "lift", "sem", "nu", "theory", "ratio"
    );
    for j in 0..=4 {
        let phi = -std::f64::consts::FRAC_PI_2 * j as f64 / 4.0 + 0.0; // + 0.0: no "-0"
        let mut cfg = if paper {
            Config::paper_system(false)
        } else {
            small()
        };
        cfg.obstacle.phi = phi;
        let mut sim = Simulation::new(cfg)?;
        let wall = sim.run(&mut |_| {})?;
        // The summary with the theory at the measured ν beside it, as summary.json has it.
        let r = granlift::report::RunReport::of(sim.summary(wall)?)?;
        let s = &r.summary;
        let show = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.3}"));
        let theory = r.theory.as_ref().map(|t| t.lift);
        // At φ = 0 and −π/2 the ellipse is symmetric about the stream and the theory's lift is
        // zero up to rounding: no ratio there.
        let ratio = match (s.lift.mean, theory) {
            (Some(l), Some(t))
                if t.abs() > 1e-9 * r.theory.as_ref().map_or(1.0, |t| t.drag.abs()) =>
            {
                Some(l / t)
            }
            _ => None,
        };
        println!(
            "{phi:>8.4} {:>10} {:>9} {:>7} {:>10} {:>8}",
            show(s.lift.mean),
            show(s.lift.sem),
            show(s.upstream_area_fraction),
            show(theory),
            show(ratio)
        );
    }
    Ok(())
}

/// A small box and a short run, so that the example finishes in seconds.
fn small() -> Config {
    let mut cfg = Config::default();
    cfg.system.n = 600;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.obstacle.a = 5.0;
    cfg.run.thermal_steps = 5_000;
    cfg.run.measure_steps = 40_000;
    cfg.run.block = 4_000;
    cfg
}
