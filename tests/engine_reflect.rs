//! The mirror y boundary (`flow.boundary_y = "reflect"`: specular, frictionless mirrors at
//! y = 0 and y = L_Y acting on the grain centre) by its bookkeeping, step by step, under both
//! schemes (`run.ballistic`):
//!
//! - a grain gas with nothing else to touch (grain–grain contacts off, no obstacle, periodic
//!   x): at every step each grain's v_x and ω keep their bits and v_y keeps them or changes
//!   sign, and it changes sign exactly when the drift carried the centre past a mirror, which
//!   then puts it back inside by its overshoot; so the kinetic energy (translational and
//!   rotational), the x momentum and Σ|v_y| keep their bits over thousands of reflections, and
//!   no centre is ever outside `[0, L_Y]` (a ballistic grain's closed-form flight never
//!   crosses a mirror unreflected);
//! - the ideal stream on the obstacle, periodic x (no grain leaves): at every step the
//!   stream's momentum change is the impulse of the obstacle's recorded force in x, and that
//!   plus the mirrors' reflections in y; the mirrors record no force and no overlap;
//! - a dense stream with grain–grain contacts: no grain outside the mirrors, no exit across
//!   them, placement inside them, and the schemes' agreement (tests/engine_ballistic.rs) and
//!   the thread-count independence (tests/engine_threads.rs) are checked there.

use granlift::engine::{BoundaryX, BoundaryY, Config, Particles, Simulation};
use rand::{Rng, SeedableRng};

const DT: f64 = 1e-3;

/// `y` after the mirrors of a box `[0, ly]`, as the boundary's documentation gives it.
fn mirrored(y: f64, ly: f64) -> (f64, bool) {
    if y < 0.0 {
        (-y, true)
    } else if y > ly {
        (2.0 * ly - y, true)
    } else {
        (y, false)
    }
}

/// A gas of free grains with random velocities and spins between the mirrors (periodic x).
fn gas(ballistic: bool) -> Simulation {
    let mut cfg = Config::default();
    (cfg.system.n, cfg.system.lx, cfg.system.ly) = (300, 60.0, 12.0);
    cfg.obstacle.enabled = false;
    cfg.flow.grain_grain = false;
    cfg.flow.boundary_x = BoundaryX::Periodic;
    cfg.flow.boundary_y = BoundaryY::Reflect;
    cfg.run.ballistic = ballistic;
    let mut sim = Simulation::new(cfg).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let p = sim.particles_mut();
    for i in 0..p.len() {
        p.vx[i] = 20.0 * rng.random::<f64>() - 10.0;
        p.vy[i] = 40.0 * rng.random::<f64>() - 20.0;
        p.omega[i] = 2.0 * rng.random::<f64>() - 1.0;
    }
    sim.refresh_forces();
    sim
}

/// The stored grains (half-step velocities, forces) in identity order: the storage order
/// follows the cells under the ballistic scheme, so grains are matched across steps by
/// identity.
fn by_identity(sim: &Simulation) -> Particles {
    sim.particles().in_identity_order(sim.ids()).unwrap()
}

/// Σ ½ m v² + ½ I ω² in index order (m = 1, I = 1/8), Σ v_x and Σ |v_y|.
fn sums(p: &Particles) -> (f64, f64, f64) {
    let mut e = 0.0;
    for i in 0..p.len() {
        e += 0.5 * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.0625 * p.omega[i] * p.omega[i];
    }
    (e, p.vx.iter().sum(), p.vy.iter().map(|v| v.abs()).sum())
}

#[test]
fn mirrors_conserve_energy_and_x_momentum_exactly_over_many_reflections() {
    for ballistic in [false, true] {
        let mut sim = gas(ballistic);
        let ly = sim.config().system.ly;
        let start = sums(&by_identity(&sim));
        let mut reflections = 0u64;
        let mut reflected = vec![0u32; sim.particles().len()];
        for step in 0..6000 {
            let before = by_identity(&sim);
            sim.step().unwrap();
            let p = &by_identity(&sim);
            for (i, count) in reflected.iter_mut().enumerate() {
                assert_eq!(p.vx[i].to_bits(), before.vx[i].to_bits());
                assert_eq!(p.omega[i].to_bits(), before.omega[i].to_bits());
                assert_eq!((p.fx[i], p.fy[i], p.torque[i]), (0.0, 0.0, 0.0));
                // The drift the stepped scheme does, then the mirrors (the closed form of a
                // ballistic grain is that drift to rounding).
                let (want, flipped) = mirrored(before.y[i] + DT * before.vy[i], ly);
                assert!(
                    (0.0..=ly).contains(&p.y[i]),
                    "ballistic {ballistic}: grain {i} at y = {} after step {step}",
                    p.y[i]
                );
                assert!(
                    (p.y[i] - want).abs() < 1e-12,
                    "ballistic {ballistic}: grain {i} at y = {} after step {step}, not {want}",
                    p.y[i]
                );
                if flipped {
                    assert_eq!(p.vy[i].to_bits(), (-before.vy[i]).to_bits());
                    reflections += 1;
                    *count += 1;
                } else {
                    assert_eq!(p.vy[i].to_bits(), before.vy[i].to_bits());
                }
            }
            assert_eq!(sums(p), start, "ballistic {ballistic}: after step {step}");
        }
        // |v_y| uniform in [0, 20]: about 1500 reflections in 6 time units across 12 d, and
        // about 15 grains (|v_y| < 2, far from the wall ahead) that reach none.
        assert!(reflections > 1000, "only {reflections} reflections");
        let never = reflected.iter().filter(|&&r| r == 0).count();
        assert!(never < 40, "{never} grains never reflected");
        let d = &sim.measurements().diagnostics;
        assert_eq!(d.lateral_exits + d.downstream_exits + d.upstream_exits, 0);
        assert_eq!(sim.obstacle_force(), [0.0; 6], "a mirror records no force");
        assert_eq!((d.max_overlap_wall, d.max_overlap_obstacle), (0.0, 0.0));
        if ballistic {
            let st = sim.ballistic_stats();
            assert!(st.active_fraction < 0.6, "the scheme ran: {st:?}");
        }
    }
}

/// The ideal stream (grain–grain contacts off) on the obstacle between the mirrors, periodic
/// x: no grain leaves or enters, so the stream's momentum changes only by the obstacle's force
/// (recorded, the reaction on the obstacle) and by the mirrors (not recorded, flips of v_y).
#[test]
fn the_obstacle_force_balances_the_stream_s_momentum_change() {
    for ballistic in [false, true] {
        let mut cfg = Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly) = (500, 40.0, 30.0);
        cfg.obstacle.a = 5.0;
        cfg.flow.grain_grain = false;
        cfg.flow.boundary_x = BoundaryX::Periodic;
        cfg.flow.boundary_y = BoundaryY::Reflect;
        cfg.run.ballistic = ballistic;
        let mut sim = Simulation::new(cfg).unwrap();
        let (mut impulse, mut mirror, mut reflections) = ([0.0f64; 2], 0.0f64, 0u64);
        let (mut px, mut py) = (0.0f64, 0.0f64);
        let (mut scale, mut contact_steps) = (0.0f64, 0u64);
        for step in 0..4000 {
            let before = by_identity(&sim);
            let on_obstacle = sim.obstacle_force();
            sim.step().unwrap();
            let p = &by_identity(&sim);
            // The grains' forces at the step before are the obstacle's, reversed.
            let (fx, fy): (f64, f64) = (before.fx.iter().sum(), before.fy.iter().sum());
            assert!(
                (fx + on_obstacle[0]).abs() < 1e-9 * (1.0 + fx.abs())
                    && (fy + on_obstacle[1]).abs() < 1e-9 * (1.0 + fy.abs()),
                "step {step}: grains get ({fx}, {fy}), the obstacle {on_obstacle:?}"
            );
            contact_steps += (on_obstacle[0] != 0.0) as u64;
            impulse[0] -= DT * on_obstacle[0];
            impulse[1] -= DT * on_obstacle[1];
            for i in 0..p.len() {
                let (u, v) = (
                    before.vx[i] + DT * before.fx[i],
                    before.vy[i] + DT * before.fy[i],
                );
                assert_eq!(p.vx[i].to_bits(), u.to_bits(), "no mirror acts on v_x");
                if p.vy[i].to_bits() != v.to_bits() {
                    assert_eq!(p.vy[i].to_bits(), (-v).to_bits(), "step {step}, grain {i}");
                    mirror -= 2.0 * v;
                    reflections += 1;
                }
                px += p.vx[i] - before.vx[i];
                py += p.vy[i] - before.vy[i];
                scale += DT * (before.fx[i].abs() + before.fy[i].abs());
            }
        }
        assert!(
            contact_steps > 1000 && reflections > 50,
            "{contact_steps} {reflections}"
        );
        assert!(
            impulse[0] < -1.0,
            "the obstacle slowed the stream: {impulse:?}"
        );
        let tol = 1e-9 * (scale + mirror.abs());
        assert!((px - impulse[0]).abs() < tol, "x: {px} vs {}", impulse[0]);
        assert!(
            (py - impulse[1] - mirror).abs() < tol,
            "y: {py} vs {} + {mirror}",
            impulse[1]
        );
        assert_eq!(sim.measurements().diagnostics.max_overlap_wall, 0.0);
    }
}

/// A dense stream with grain–grain contacts and the obstacle between the mirrors: grains are
/// placed and reinserted inside them, none is ever outside or leaves across y, and the
/// obstacle's force is measured.
#[test]
fn a_dense_stream_stays_between_the_mirrors() {
    for ballistic in [false, true] {
        let mut cfg = Config::default();
        (cfg.system.n, cfg.system.lx, cfg.system.ly) = (900, 60.0, 40.0);
        cfg.obstacle.a = 6.0;
        cfg.flow.f = 0.4;
        cfg.flow.boundary_y = BoundaryY::Reflect;
        cfg.run.ballistic = ballistic;
        let mut sim = Simulation::new(cfg).unwrap();
        let inside = |s: &Simulation| s.particles().y.iter().all(|&y| (0.0..=40.0).contains(&y));
        assert!(inside(&sim), "placed inside the mirrors");
        sim.set_measuring(true);
        for _ in 0..30 {
            sim.advance(100, &mut |_| {}).unwrap();
            assert!(inside(&sim));
        }
        let d = &sim.measurements().diagnostics;
        assert_eq!(d.lateral_exits, 0);
        assert!(d.downstream_exits > 100, "grains were reinserted: {d:?}");
        assert_eq!((d.missed_contacts, d.inside_contacts), (0, 0));
        assert_eq!(d.max_overlap_wall, 0.0);
        assert!(d.max_overlap_grain > 0.0 && d.max_overlap_obstacle > 0.0);
        assert!(sim.summary(0.0).unwrap().drag.mean.unwrap() > 0.0);
    }
}
