//! `contact.law = "hertz_history"` (LAMMPS `gran/hertz/history`) through the engine: a
//! two-grain head-on collision conserves momentum exactly and, undamped, energy (kinetic plus
//! the law's elastic energy) to the integrator's accuracy; the damped law's restitution falls
//! with the impact speed as its `v^{1/5}` scaling says (no closed form); Newton's third law
//! holds for the pair kernel; the obstacle contact uses the ellipse's local curvature; and a
//! stream runs with its contacts' history held and no closed-form restitution in its summary.
//! (The comparison with LAMMPS' numbers is in `contact_history.rs`.)

use granlift::contact::{BodyVelocity, ContactGeometry, HertzHistory, Model, NormalLaw, Vector};
use granlift::engine::{BoundaryX, Config, ContactLawKind, Particles, Simulation};

fn head_on_config(gamma_n: f64) -> Config {
    let mut cfg = Config::default();
    (cfg.system.lx, cfg.system.ly) = (20.0, 20.0);
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.obstacle.enabled = false;
    cfg.contact.law = ContactLawKind::HertzHistory;
    cfg.contact.gamma_n = Some(gamma_n);
    cfg
}

/// Two grains at ±v/2 along x; returns (momentum before, after, restitution, largest relative
/// energy error during the collision).
fn head_on(speed: f64, gamma_n: f64, dt: f64) -> (f64, f64, f64, f64) {
    let mut cfg = head_on_config(gamma_n);
    cfg.run.dt = dt;
    let mut p = Particles::zeroed(2);
    (p.x[0], p.x[1], p.y[0], p.y[1]) = (5.0, 6.0 + 0.3 * speed * dt, 10.0, 10.0);
    (p.vx[0], p.vx[1]) = (0.5 * speed, -0.5 * speed);
    let before = p.vx[0] + p.vx[1];
    let mut sim = Simulation::with_state(cfg, p).unwrap();
    let e0 = 0.25 * speed * speed;
    let mut worst = 0.0f64;
    let mut touched = false;
    for _ in 0..((4.0 / speed / dt) as usize) {
        sim.step().unwrap();
        let s = sim.full_step_state();
        let kin: f64 = (0..2)
            .map(|k| 0.5 * (s.vx[k].powi(2) + s.vy[k].powi(2)))
            .sum();
        worst = worst.max((kin + sim.potential_energy() - e0).abs() / e0);
        touched |= sim.particles().fx[0] != 0.0;
    }
    assert!(touched);
    let s = sim.full_step_state();
    (
        before,
        s.vx[0] + s.vx[1],
        (s.vx[1] - s.vx[0]) / speed,
        worst,
    )
}

#[test]
fn head_on_collision_conserves_momentum_and_energy() {
    let (before, after, e, worst) = head_on(5.0, 0.0, 1e-4);
    assert_eq!(before, 0.0);
    assert!(after.abs() < 1e-13, "momentum {after}");
    assert!((e - 1.0).abs() < 1e-3, "undamped restitution {e}");
    assert!(worst < 2e-3, "energy error {worst}");
    // Damped: momentum still exact, restitution below 1 and lower at higher speed (v^{1/5}).
    let (_, after, slow, _) = head_on(1.0, 10.0, 1e-4);
    let (_, _, fast, _) = head_on(10.0, 10.0, 1e-4);
    assert!(after.abs() < 1e-13);
    assert!(0.9 < fast && fast < slow && slow < 1.0, "{fast} {slow}");
}

/// The pair seen from either side: opposite forces, torques swapped, same sliding state.
#[test]
fn pair_force_obeys_newtons_third_law() {
    let law = HertzHistory::new(NormalLaw::new(5e4, 10.0, false).unwrap(), 0.1, 0.3, 1e4).unwrap();
    let delta = Vector::new(0.6, 0.77);
    let a = BodyVelocity {
        v: Vector::new(0.3, -1.0),
        omega: 2.0,
    };
    let b = BodyVelocity {
        v: Vector::new(-0.5, 0.2),
        omega: -4.0,
    };
    let xi = Vector::new(2e-3, -1e-3);
    let ij = ContactGeometry::disk_disk(delta, 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
    let ji = ContactGeometry::disk_disk(-delta, 0.5, 0.5, 0.5, f64::INFINITY).unwrap();
    let (f, s) = law.force(&ij, &a, &b, xi, 1e-3, true);
    let (g, t) = law.force(&ji, &b, &a, -xi, 1e-3, true);
    assert!((f.force + g.force).norm() < 1e-12 * f.force.norm());
    assert!((f.torque_i - g.torque_j).abs() < 1e-12 && (f.torque_j - g.torque_i).abs() < 1e-12);
    assert!((s + t).norm() < 1e-15);
    // Angular momentum about any point: τ_i + τ_j + (x_i − x_j) × F_i = 0.
    let orbital = delta.x * f.force.y - delta.y * f.force.x;
    assert!((f.torque_i + f.torque_j + orbital).abs() < 1e-10 * f.force.norm());
}

/// A grain resting on the obstacle's vertex feels κ √R_eff δ^{3/2} with R_eff = r ρ/(r + ρ), ρ
/// the ellipse's radius of curvature b²/a there; the engine's potential energy is the law's.
#[test]
fn obstacle_contact_uses_the_local_curvature() {
    let mut cfg = head_on_config(0.0);
    (cfg.system.lx, cfg.system.ly) = (40.0, 40.0);
    cfg.obstacle.enabled = true;
    (cfg.obstacle.a, cfg.obstacle.k, cfg.obstacle.phi) = (5.0, 0.5, 0.0);
    let delta = 0.01;
    let mut p = Particles::zeroed(1);
    (p.x[0], p.y[0]) = (20.0 + 5.0 + 0.5 - delta, 20.0);
    let mut sim = Simulation::with_state(cfg, p).unwrap();
    sim.refresh_forces();
    let rho = 2.5f64 * 2.5 / 5.0;
    let r_eff = 0.5 * rho / (0.5 + rho);
    let want = 5e4 * r_eff.sqrt() * delta.powf(1.5);
    let fx = sim.particles().fx[0];
    assert!((fx - want).abs() < 1e-9 * want, "{fx} vs {want}");
    let energy = 0.4 * 5e4 * r_eff.sqrt() * delta.powf(2.5);
    assert!((sim.potential_energy() - energy).abs() < 1e-9 * energy);
}

/// A short stream under the law: contacts hold their history, forces are finite, and the
/// summary has no closed-form restitution (None, not NaN).
#[test]
fn stream_runs_with_history_and_no_closed_form_restitution() {
    let mut cfg = Config::paper_system(false);
    cfg.contact.law = ContactLawKind::HertzHistory;
    let mut sim = Simulation::new(cfg).unwrap();
    crate::engine_threads::stir(&mut sim);
    sim.set_measuring(true);
    sim.advance(300, &mut |_| {}).unwrap();
    assert!(sim.history_contacts() > 50, "{}", sim.history_contacts());
    let s = sim.summary(1.0).unwrap();
    assert!(s.lift.mean.is_some_and(f64::is_finite));
    assert!(
        s.restitution.grain_obstacle.exact.is_none() && s.restitution.grain_grain.approx.is_none()
    );
    assert!(granlift::report::theory_beside(&s).unwrap().is_none());
}
