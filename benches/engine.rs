//! Criterion benches of the engine: one step on the paper's two systems after the shock has
//! formed (10⁴ steps of warm-up in the setup, outside the timing), 100 steps of the large
//! system sorted into 1 or 2 slabs, and the neighbour-list rebuild. Names:
//! `engine::thing/param`.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{criterion_group, criterion_main, Criterion};
use granlift::engine::{Config, Simulation};

fn case(large: bool, gamma_n: f64) -> Config {
    let mut c = Config::paper_system(large);
    c.contact.gamma_n = Some(gamma_n);
    c
}

fn step(c: &mut Criterion) {
    for (name, large) in [("small", false), ("large", true)] {
        for gamma_n in [10.0, 100.0] {
            let mut sim = Simulation::new(case(large, gamma_n)).unwrap();
            sim.advance(10_000, &mut |_| {}).unwrap();
            c.bench_function(&format!("engine::step/{name}_gamma{gamma_n}"), |b| {
                b.iter(|| sim.step().unwrap())
            });
        }
    }
}

/// One run of the large system sorted into slabs (`run.reorder`), on 1 and 2 threads: 100
/// steps per iteration through `advance`, the way a run steps (one pool entry, workers kept
/// polling), so that the parallel phases are timed as they run.
fn slabs(c: &mut Criterion) {
    let mut g = c.benchmark_group("engine::advance100");
    g.sample_size(10);
    for gamma_n in [10.0, 100.0] {
        for threads in [1, 2] {
            let mut cfg = case(true, gamma_n);
            cfg.run.reorder = true;
            cfg.run.threads = threads;
            let mut sim = Simulation::new(cfg).unwrap();
            sim.advance(10_000, &mut |_| {}).unwrap();
            g.bench_function(format!("large_gamma{gamma_n}_slabs{threads}"), |b| {
                b.iter(|| sim.advance(100, &mut |_| {}).unwrap())
            });
        }
    }
    g.finish();
}

/// A neighbour-list rebuild with the force evaluation that follows it, through the public API
/// (`refresh_forces` drops the list): the rebuild's cost is this minus a step's force loop.
fn rebuild(c: &mut Criterion) {
    for (name, large) in [("small", false), ("large", true)] {
        let mut sim = Simulation::new(case(large, 10.0)).unwrap();
        sim.advance(10_000, &mut |_| {}).unwrap();
        c.bench_function(&format!("engine::rebuild_and_forces/{name}"), |b| {
            b.iter(|| sim.refresh_forces())
        });
    }
}

criterion_group!(benches, step, slabs, rebuild);
criterion_main!(benches);
