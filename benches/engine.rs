//! Criterion bench of one engine step on the default case (N = 2500, L = 100, a = 10, k = 0.8,
//! φ = −π/4, γ_n = 10), taken after 5000 steps so the stream has reached the obstacle.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{criterion_group, criterion_main, Criterion};
use granlift::engine::{Config, Simulation};

fn step(c: &mut Criterion) {
    let mut sim = Simulation::new(Config::default()).unwrap();
    sim.advance(5_000, &mut |_| {}).unwrap();
    c.bench_function("engine::step/default", |b| b.iter(|| sim.step().unwrap()));
}

criterion_group!(benches, step);
criterion_main!(benches);
