//! A glancing collision of two free grains, with either contact law, through the engine's own
//! integrator: grain 0 at (5, 10) moving at (V, 0) with spin ω₀ hits grain 1 at rest at
//! (8, 10 + b). Prints both grains' full-step velocities and spins after the collision, as
//! one JSON line on stdout (and in words on stderr): what `benches/lammps/history.sh` sets
//! beside LAMMPS' `gran/hooke` and `gran/hooke/history` (docs/model.md, "Tangential
//! history"). Fails if the collision did not conserve momentum.
//!
//! `cargo run --release --example glancing -- law=hooke_history speed=1 impact=0.6 spin=0`
//! (all arguments optional; the defaults are those).

use granlift::engine::{BoundaryX, Config, ContactLawKind, Particles, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut law, mut speed, mut impact, mut spin) = (ContactLawKind::HookeHistory, 1.0, 0.6, 0.0);
    for arg in std::env::args().skip(1) {
        let (key, value) = arg
            .split_once('=')
            .ok_or(format!("`{arg}`: want KEY=VALUE"))?;
        match key {
            "law" => {
                law = ContactLawKind::from_name(value).ok_or_else(|| {
                    let names: Vec<_> = ContactLawKind::ALL.map(ContactLawKind::name).into();
                    format!("law `{value}`: one of {}", names.join(", "))
                })?
            }
            "speed" => speed = value.parse()?,
            "impact" => impact = value.parse()?,
            "spin" => spin = value.parse()?,
            _ => return Err(format!("unknown argument `{key}` (law, speed, impact, spin)").into()),
        }
    }
    if !(speed > 0.0 && (0.0..1.0).contains(&impact)) {
        return Err("want speed > 0 and 0 <= impact < 1 (the grains must meet)".into());
    }
    let mut cfg = Config::default();
    (cfg.system.lx, cfg.system.ly) = (20.0, 20.0);
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.obstacle.enabled = false;
    cfg.contact.law = law;
    let mut state = Particles::zeroed(2);
    (state.x[0], state.y[0], state.vx[0], state.omega[0]) = (5.0, 10.0, speed, spin);
    (state.x[1], state.y[1]) = (8.0, 10.0 + impact);
    let mut sim = Simulation::with_state(cfg, state)?;
    // Long enough to close the gap of 3 − √(1 − b²) ≥ 2 diameters and separate again.
    let steps = (4.0 / speed / sim.config().run.dt).ceil() as u64;
    sim.advance(steps, &mut |_| {})?;
    let p = sim.full_step_state();
    // The contact forces are equal and opposite: the momentum is the incoming grain's.
    let (px, py) = (p.vx[0] + p.vx[1], p.vy[0] + p.vy[1]);
    if (px - speed).abs() > 1e-12 * speed || py.abs() > 1e-12 * speed {
        return Err(format!("momentum not conserved: ({px}, {py}) after ({speed}, 0)").into());
    }
    // Words for a reader on stderr; stdout stays the one JSON line the LAMMPS script reads.
    eprintln!(
        "glancing collision, law {}: grain 0 at speed {speed} (spin {spin}) met grain 1 at rest at \
         impact parameter {impact} d; after {steps} steps grain 0 moves at ({:.6}, {:.6}) spinning \
         {:.6}, grain 1 at ({:.6}, {:.6}) spinning {:.6}; momentum conserved (JSON below)",
        law.name(),
        p.vx[0],
        p.vy[0],
        p.omega[0],
        p.vx[1],
        p.vy[1],
        p.omega[1]
    );
    println!(
        "{{\"law\": \"{}\", \"speed\": {speed}, \"impact\": {impact}, \"spin\": {spin}, \"steps\": {steps}, \
         \"v0\": [{:.17e}, {:.17e}, {:.17e}], \"v1\": [{:.17e}, {:.17e}, {:.17e}]}}",
        law.name(),
        p.vx[0],
        p.vy[0],
        p.omega[0],
        p.vx[1],
        p.vy[1],
        p.omega[1]
    );
    Ok(())
}
