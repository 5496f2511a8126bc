//! Conservation without dissipation: with γ_n = γ_t = 0, no obstacle and a periodic box,
//! total energy (kinetic + elastic) drifts by less than 1e-4 relative over 10⁴ steps, and total
//! momentum is conserved to rounding (pair forces are exactly antisymmetric).

use granlift::engine::{BoundaryX, Config, Simulation};
use rand::{Rng, SeedableRng};

fn gas(dt: f64) -> Simulation {
    let mut cfg = Config::default();
    cfg.system.n = 1000;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.obstacle.enabled = false;
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.contact.gamma_n = Some(0.0);
    cfg.contact.gamma_t = 0.0;
    cfg.run.dt = dt;
    let mut sim = Simulation::new(cfg).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    let p = sim.particles_mut();
    for i in 0..p.len() {
        p.vx[i] = 2.0 * rng.random::<f64>() - 1.0;
        p.vy[i] = 2.0 * rng.random::<f64>() - 1.0;
        p.omega[i] = 2.0 * rng.random::<f64>() - 1.0;
    }
    sim.refresh_forces();
    sim
}

#[test]
fn energy_and_momentum_are_conserved() {
    // Δt = 1e-4 resolves a contact in ~100 steps; at the paper's 1e-3 each contact's switch-on
    // within a step costs O((ω₀Δt)²) of the pair's energy, which random-walks past 1e-4.
    let mut sim = gas(1e-4);
    let e0 = sim.kinetic_energy() + sim.potential_energy();
    let (px0, py0) = sim.momentum();
    let mut collisions_seen = false;
    for _ in 0..10_000 {
        sim.step().unwrap();
        collisions_seen |= sim.measurements().diagnostics.max_overlap_grain > 0.0;
    }
    assert!(collisions_seen);
    let e1 = sim.kinetic_energy() + sim.potential_energy();
    assert!(((e1 - e0) / e0).abs() < 1e-4, "energy {e0} -> {e1}");
    let (px1, py1) = sim.momentum();
    assert!(
        (px1 - px0).abs() < 1e-10 && (py1 - py0).abs() < 1e-10,
        "momentum ({px0}, {py0}) -> ({px1}, {py1})"
    );
}
