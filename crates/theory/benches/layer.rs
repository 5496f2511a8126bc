//! Criterion bench of one evaluation of the layer model, `theory::layer_force/k=…` (docs/performance.md).

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use granlift_theory::{dilute_force, layer_force, Layer, Obstacle, Stream};

fn layer(c: &mut Criterion) {
    let mut g = c.benchmark_group("theory::layer_force");
    for &k in &[0.8, 0.5, 0.2] {
        let o = Obstacle {
            a: 10.0,
            k,
            phi: -std::f64::consts::FRAC_PI_4,
        };
        g.bench_function(format!("k={k}"), |b| {
            b.iter(|| layer_force(black_box(&o), &Stream::PAPER_FIG2, &Layer::PAPER).unwrap())
        });
    }
    g.finish();
    let o = Obstacle {
        a: 10.0,
        k: 0.8,
        phi: -std::f64::consts::FRAC_PI_4,
    };
    c.bench_function("theory::dilute_force/k=0.8", |b| {
        b.iter(|| dilute_force(black_box(&o), &Stream::PAPER_FIG2, 0.5).unwrap())
    });
}

criterion_group!(benches, layer);
criterion_main!(benches);
