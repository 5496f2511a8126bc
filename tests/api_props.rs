//! The library API cannot be made to panic or to report a NaN: random configurations (valid,
//! out of range, non-finite) and random sequences of calls — stepping, stopping, editing the
//! grains, checkpointing, summarising, watching with an observer — give errors as values or
//! results whose numbers are all finite (or absent), for the ellipse and the rectangle.

use granlift::engine::Summary;
use granlift::engine::{Config, Simulation};
use proptest::prelude::*;

/// A number from a wide range, now and then one of the values that break naive code.
fn wild(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        40 => lo..hi,
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
    ]
}

#[derive(Debug, Clone)]
enum Op {
    Advance(u64),
    Measure(bool),
    StopAfter(u64),
    Kick(usize, f64, f64),
    Move(usize, f64, f64),
    Checkpoint,
    Summary,
    Refresh,
    Observe(u64),
}

/// Counts the obstacle contacts and steps it is shown with a non-finite number in them.
#[derive(Default)]
struct Finite {
    bad: u64,
}

impl granlift::engine::Observer for Finite {
    fn on_obstacle_contact(&mut self, c: &granlift::engine::ObstacleContact) {
        let v = [
            c.alpha,
            c.nx,
            c.ny,
            c.vx,
            c.vy,
            c.normal_force,
            c.tangential_force,
            c.fx,
            c.fy,
            c.overlap,
        ];
        self.bad += !v.iter().all(|x| x.is_finite()) as u64;
    }
    fn on_block(&mut self, b: &granlift::engine::BlockEnd) {
        self.bad += !(b.mean.fx.is_finite() && b.mean.fy.is_finite()) as u64;
    }
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (1u64..150).prop_map(Op::Advance),
        1 => any::<bool>().prop_map(Op::Measure),
        1 => (1u64..100).prop_map(Op::StopAfter),
        1 => (0usize..1000, wild(-50.0, 50.0), wild(-50.0, 50.0)).prop_map(|(i, a, b)| Op::Kick(i, a, b)),
        1 => (0usize..1000, wild(-10.0, 60.0), wild(-10.0, 60.0)).prop_map(|(i, a, b)| Op::Move(i, a, b)),
        1 => Just(Op::Checkpoint),
        1 => Just(Op::Summary),
        1 => Just(Op::Refresh),
        1 => (1u64..150).prop_map(Op::Observe),
    ]
}

/// Every number of a summary is finite or absent.
fn finite(s: &Summary) -> Result<(), String> {
    let mut nums: Vec<(&str, Option<f64>)> = Vec::new();
    for (name, e) in [
        ("lift", &s.lift),
        ("drag", &s.drag),
        ("lift_normal", &s.lift_normal),
        ("lift_tangential", &s.lift_tangential),
        ("drag_normal", &s.drag_normal),
        ("drag_tangential", &s.drag_tangential),
    ] {
        nums.extend([(name, e.mean), (name, e.sem), (name, e.sem_naive)]);
    }
    nums.push(("upstream_area_fraction", s.upstream_area_fraction));
    nums.push(("coulomb_fraction", s.coulomb_fraction));
    nums.push(("coulomb_fraction_contacts", s.coulomb_fraction_contacts));
    if let Ok(Some(t)) = granlift::report::theory_beside(s) {
        nums.extend([
            ("theory.lift", Some(t.lift)),
            ("theory.drag", Some(t.drag)),
            ("theory.nu", Some(t.nu)),
        ]);
    }
    for a in [&s.arcs.AD, &s.arcs.AC] {
        nums.extend([
            ("arc.mean_vx", a.mean_vx),
            ("arc.mean_vy", a.mean_vy),
            ("arc.lift", Some(a.lift)),
            ("arc.drag", Some(a.drag)),
        ]);
    }
    let d = &s.diagnostics;
    nums.extend([
        ("max_overlap_grain", Some(d.max_overlap_grain)),
        ("max_overlap_obstacle", Some(d.max_overlap_obstacle)),
        ("max_overlap_wall", Some(d.max_overlap_wall)),
        ("max_insertion_overlap", Some(d.max_insertion_overlap)),
        ("restitution", s.restitution.grain_obstacle.exact),
    ]);
    match nums.iter().find(|(_, v)| v.is_some_and(|x| !x.is_finite())) {
        Some((n, v)) => Err(format!("{n} = {v:?}")),
        None => Ok(()),
    }
}

#[test]
fn the_api_returns_errors_not_panics_and_no_nan() {
    // A fixed seed: the same 160 cases every run (a failure reproduces).
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        ProptestConfig {
            cases: 160,
            failure_persistence: None,
            ..ProptestConfig::default()
        },
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let system = (
        prop_oneof![20 => 1u64..150, 1 => Just(0u64), 1 => Just(u64::MAX)],
        wild(12.0, 60.0),
        wild(12.0, 60.0),
    );
    let obstacle = (
        wild(0.5, 5.0),
        wild(0.05, 1.0),
        wild(-7.0, 7.0),
        any::<bool>(),
    );
    let flow = (wild(0.1, 30.0), wild(0.0, 2.0), 0usize..3, any::<bool>());
    let run = (wild(1e-5, 2e-3), wild(0.0, 400.0), any::<bool>(), 1u64..3);
    let ops = prop::collection::vec(op(), 0..10);
    let ran = std::cell::Cell::new(0usize);
    runner
        .run(
            &(system, obstacle, flow, run, ops),
            |(
                (n, lx, ly),
                (a, k, phi, rectangle),
                (u, f, boundary, grain_grain),
                (dt, gamma_n, reorder, threads),
                ops,
            )| {
                let mut cfg = Config::default();
                (cfg.system.n, cfg.system.lx, cfg.system.ly) = (n, lx, ly);
                (cfg.obstacle.a, cfg.obstacle.k, cfg.obstacle.phi) = (a, k, phi);
                if rectangle {
                    cfg.obstacle.shape = granlift::engine::config::ObstacleShape::Rectangle;
                }
                (cfg.flow.u, cfg.flow.f, cfg.flow.grain_grain) = (u, f, grain_grain);
                cfg.flow.boundary_y = [
                    granlift::engine::BoundaryY::Periodic,
                    granlift::engine::BoundaryY::Walls,
                    granlift::engine::BoundaryY::Reinsert,
                ][boundary];
                (
                    cfg.run.dt,
                    cfg.run.thermal_steps,
                    cfg.run.measure_steps,
                    cfg.run.block,
                ) = (dt, 50, 200, 50);
                (cfg.run.field_every, cfg.run.threads, cfg.run.reorder) = (10, threads, reorder);
                cfg.contact.gamma_n = Some(gamma_n);
                let Ok(mut sim) = Simulation::new(cfg) else {
                    return Ok(());
                };
                ran.set(ran.get() + 1);
                for o in ops {
                    match o {
                        Op::Advance(s) => {
                            let _ = sim.advance(s, &mut |_| {});
                        }
                        Op::Measure(m) => sim.set_measuring(m),
                        Op::StopAfter(s) => {
                            let done = std::sync::atomic::AtomicU64::new(0);
                            let _ = sim.run_until(
                                &mut |k| {
                                    done.fetch_add(k, std::sync::atomic::Ordering::SeqCst);
                                },
                                &|| done.load(std::sync::atomic::Ordering::SeqCst) >= s,
                            );
                        }
                        Op::Kick(i, vx, vy) => {
                            let p = sim.particles_mut();
                            let i = i % p.len();
                            (p.vx[i], p.vy[i]) = (vx, vy);
                        }
                        Op::Move(i, x, y) => {
                            let p = sim.particles_mut();
                            let i = i % p.len();
                            (p.x[i], p.y[i]) = (x, y);
                        }
                        Op::Checkpoint => {
                            let b = sim.checkpoint().unwrap();
                            sim = Simulation::from_checkpoint(&b).unwrap();
                        }
                        Op::Summary => {
                            if let Ok(s) = sim.summary(0.0) {
                                prop_assert!(finite(&s).is_ok(), "{:?}", finite(&s));
                            }
                        }
                        Op::Refresh => sim.refresh_forces(),
                        Op::Observe(s) => {
                            let mut w = Finite::default();
                            if sim.advance_observed(s, &mut [&mut w]).is_ok() {
                                prop_assert_eq!(w.bad, 0, "an observer was shown a NaN");
                            }
                        }
                    }
                }
                if let Ok(s) = sim.summary(1.0) {
                    prop_assert!(finite(&s).is_ok(), "{:?}", finite(&s));
                    if let Ok(r) = granlift::report::RunReport::of(s) {
                        if let Some(t) = r.theory {
                            prop_assert!(t.lift.is_finite() && t.drag.is_finite());
                        }
                        prop_assert_eq!(r.theory_note.is_some(), rectangle);
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let ran = ran.get();
    assert!(
        ran >= 40,
        "only {ran} of 160 cases made a simulation: the test would not test much"
    );
}
