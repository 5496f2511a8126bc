//! The ballistic scheme (`run.ballistic`) is the stepped scheme up to rounding: from one
//! thermalised state (a shock in front of the obstacle, grains reinserted at the inlet) both
//! agree to 1e-9 in every coordinate of every grain, matched by identity, over the first 200
//! steps, and no worse than rounding's own growth over 300; it steps a minority of the grains; it misses no contact; a checkpoint of it
//! steps on bit for bit; and its own golden values are pinned (tests/golden).

use granlift::engine::{Config, ContactLawKind, Simulation};

/// A dense small stream: the shock forms within a few thousand steps.
fn config(ballistic: bool) -> Config {
    let mut cfg = Config::default();
    cfg.system.n = 900;
    cfg.system.lx = 60.0;
    cfg.system.ly = 60.0;
    cfg.obstacle.a = 6.0;
    cfg.contact.gamma_n = Some(100.0);
    cfg.run.ballistic = ballistic;
    cfg.run.thermal_steps = 0;
    cfg.run.measure_steps = 2000;
    cfg.run.block = 500;
    cfg
}

/// The largest difference of any coordinate (position, velocity, spin) of any grain between
/// two simulations, grains matched by identity (full-step state).
fn largest_difference(a: &Simulation, b: &Simulation) -> f64 {
    let (p, q) = (a.full_step_state(), b.full_step_state());
    assert_eq!(p.len(), q.len());
    let mut worst = 0.0f64;
    for i in 0..p.len() {
        for (u, v) in [
            (p.x[i], q.x[i]),
            (p.y[i], q.y[i]),
            (p.vx[i], q.vx[i]),
            (p.vy[i], q.vy[i]),
            (p.omega[i], q.omega[i]),
        ] {
            worst = worst.max((u - v).abs());
        }
    }
    worst
}

#[test]
fn ballistic_and_stepped_agree_to_rounding_from_one_state() {
    for law in [ContactLawKind::Hooke, ContactLawKind::HookeHistory] {
        let mut warm = config(false);
        warm.contact.law = law;
        let mut sim = Simulation::new(warm.clone()).unwrap();
        sim.advance(6000, &mut |_| {}).unwrap();
        let start = sim.full_step_state();
        assert!(
            sim.touching_pairs().len() > 5,
            "{law:?}: the state has a shock"
        );
        let mut stepped = Simulation::with_state(warm.clone(), start.clone()).unwrap();
        // Rounding's own growth: the stepped scheme from the state moved by one ulp.
        let mut nudged = start.clone();
        nudged
            .x
            .iter_mut()
            .for_each(|x| *x = f64::from_bits(x.to_bits() + 1));
        let mut rounding = Simulation::with_state(warm.clone(), nudged).unwrap();
        let mut cfg = warm.clone();
        cfg.run.ballistic = true;
        let mut ballistic = Simulation::with_state(cfg, start).unwrap();
        let (mut worst, mut reference, mut strict_checks) = (0.0f64, 0.0f64, 0);
        for _ in 0..6 {
            for s in [&mut stepped, &mut ballistic, &mut rounding] {
                s.advance(50, &mut |_| {}).unwrap();
            }
            worst = worst.max(largest_difference(&stepped, &ballistic));
            reference = reference.max(largest_difference(&stepped, &rounding));
            let steps = stepped.steps();
            // Over the first 200 steps: within 1e-9, and rounding's own growth (the one-ulp
            // nudge) below 1e-9 too (≈ 3e-10 at step 200), so that this state can test the
            // bound. At every check: never beyond what that growth makes of it.
            if steps <= 200 {
                strict_checks += 1;
                assert!(
                    reference < 1e-9,
                    "{law:?}: rounding alone grew to {reference:e} by step {steps}"
                );
                assert!(
                    worst < 1e-9,
                    "{law:?}: schemes differ by {worst:e} after {steps} steps"
                );
            }
            assert!(
                worst < 50.0 * reference + 1e-10,
                "{law:?}: schemes differ by {worst:e} after {steps} steps, rounding by {reference:e}"
            );
        }
        assert_eq!(
            strict_checks, 4,
            "{law:?}: the 1e-9 bound checked at steps 50 to 200"
        );
        let st = ballistic.ballistic_stats();
        assert_eq!(st.steps, 300);
        assert!(
            st.active_fraction > 0.0 && st.active_fraction < 0.5,
            "{law:?}: {st:?}"
        );
        let d = &ballistic.measurements().diagnostics;
        assert_eq!(d.missed_contacts, 0);
        // The same exits, so the same draws of the generator.
        let e = &stepped.measurements().diagnostics;
        assert_eq!(
            (d.downstream_exits, d.upstream_exits),
            (e.downstream_exits, e.upstream_exits)
        );
        assert!(e.downstream_exits > 0, "{law:?}: grains were reinserted");
    }
}

/// The same agreement with every boundary the scheme must respect: periodic x (ballistic
/// grains wrapped in closed form), walls (their band), the open y boundary (exits across y),
/// the mirrors (the edge band: no closed-form flight through a mirror), and the ideal stream
/// (no pairs at all, so a reinsertion checks every grain: they must be materialised).
#[test]
fn ballistic_and_stepped_agree_with_every_boundary() {
    use granlift::engine::{BoundaryX, BoundaryY};
    type Edit = fn(&mut Config);
    let variants: [(&str, Edit); 7] = [
        ("periodic x", |c| c.flow.boundary_x = BoundaryX::Periodic),
        ("walls", |c| c.flow.boundary_y = BoundaryY::Walls),
        ("open y", |c| c.flow.boundary_y = BoundaryY::Reinsert),
        ("mirrors", |c| c.flow.boundary_y = BoundaryY::Reflect),
        ("ideal stream, mirrors, periodic x", |c| {
            c.flow.grain_grain = false;
            (c.flow.boundary_x, c.flow.boundary_y) = (BoundaryX::Periodic, BoundaryY::Reflect);
        }),
        ("ideal stream", |c| {
            (c.flow.grain_grain, c.flow.boundary_y) = (false, BoundaryY::Reinsert)
        }),
        // No pairs, so no inlet band: a reinsertion scans every grain's position (once read
        // stale for the ballistic grains).
        ("ideal stream, x reinsertion, periodic y", |c| {
            c.flow.grain_grain = false
        }),
    ];
    for (what, edit) in variants {
        let mut warm = config(false);
        warm.flow.f = 0.4;
        edit(&mut warm);
        let mut sim = Simulation::new(warm.clone()).unwrap();
        sim.advance(3000, &mut |_| {}).unwrap();
        let start = sim.full_step_state();
        let mut stepped = Simulation::with_state(warm.clone(), start.clone()).unwrap();
        let mut cfg = warm;
        cfg.run.ballistic = true;
        let mut ballistic = Simulation::with_state(cfg, start).unwrap();
        stepped.advance(200, &mut |_| {}).unwrap();
        ballistic.advance(200, &mut |_| {}).unwrap();
        let worst = largest_difference(&stepped, &ballistic);
        assert!(
            worst < 1e-9,
            "{what}: schemes differ by {worst:e} over 200 steps"
        );
        let st = ballistic.ballistic_stats();
        assert!(st.active_fraction < 0.5, "{what}: {st:?}");
        let (d, e) = (
            &ballistic.measurements().diagnostics,
            &stepped.measurements().diagnostics,
        );
        assert_eq!(d.missed_contacts, 0, "{what}");
        let exits = |d: &granlift::engine::Diagnostics| {
            (d.downstream_exits, d.upstream_exits, d.lateral_exits)
        };
        assert_eq!(exits(d), exits(e), "{what}");
    }
}

#[test]
fn ballistic_runs_miss_no_contact_and_keep_the_measured_physics() {
    let mut sims = [false, true].map(|b| Simulation::new(config(b)).unwrap());
    for s in &mut sims {
        s.advance(5000, &mut |_| {}).unwrap();
        s.set_measuring(true);
        s.advance(8000, &mut |_| {}).unwrap();
    }
    let [stepped, ballistic] = &sims;
    assert_eq!(ballistic.measurements().diagnostics.missed_contacts, 0);
    assert!(ballistic.ballistic_stats().active_fraction < 0.5);
    assert_eq!(stepped.ballistic_stats().steps, 0);
    // Chaos has long decorrelated the two runs; their mean drag must still agree within
    // the block errors (a grain passing through the shock unstepped would not).
    let (a, b) = (
        stepped.summary(0.0).unwrap(),
        ballistic.summary(0.0).unwrap(),
    );
    let (ma, mb) = (a.drag.mean.unwrap(), b.drag.mean.unwrap());
    let se = (a.drag.sem.unwrap().powi(2) + b.drag.sem.unwrap().powi(2)).sqrt();
    assert!(se > 0.0 && se < 0.2 * ma.abs(), "{ma} ± {se}");
    assert!((ma - mb).abs() < 4.0 * se, "drag {ma} vs {mb} ± {se}");
}

#[test]
fn a_ballistic_checkpoint_steps_on_bit_for_bit() {
    let mut a = Simulation::new(config(true)).unwrap();
    a.advance(2000, &mut |_| {}).unwrap();
    a.set_measuring(true);
    a.advance(333, &mut |_| {}).unwrap();
    let mut b = Simulation::from_checkpoint(&a.checkpoint().unwrap()).unwrap();
    a.advance(517, &mut |_| {}).unwrap();
    b.advance(517, &mut |_| {}).unwrap();
    assert_eq!(
        crate::engine_checkpoint::fingerprint(&a),
        crate::engine_checkpoint::fingerprint(&b)
    );
    assert_eq!(a.ballistic_stats().steps, b.ballistic_stats().steps);
}

/// Stepping one step at a time (the public step, which materialises every grain after it)
/// and in blocks gives the same bits: materialising changes no state.
#[test]
fn materialising_changes_nothing() {
    let mut a = Simulation::new(config(true)).unwrap();
    let mut b = Simulation::new(config(true)).unwrap();
    a.advance(1500, &mut |_| {}).unwrap();
    b.advance(1000, &mut |_| {}).unwrap();
    for _ in 0..500 {
        b.step().unwrap();
    }
    assert_eq!(
        crate::engine_threads::state_bits(&a),
        crate::engine_threads::state_bits(&b)
    );
}

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/golden/small_1000_ballistic.json"
);

/// The golden case of `engine_golden` under the ballistic scheme, pinned bit for bit
/// (regenerate as that module says).
#[test]
fn golden_ballistic_forces_after_1000_steps() {
    crate::engine_golden::compare(GOLDEN, crate::engine_golden::state(true));
}
