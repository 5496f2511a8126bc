//! Criterion benches of the hot kernels: the closest-point query and the contact force laws.
//! Names follow `crate::thing/param`; inputs are seeded and built outside the timing loop.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use granlift::contact::{contact_force, BodyVelocity, ContactGeometry, ContactLaw, Vector};
use granlift::geom::{Ellipse, Point};

/// A small portable generator (SplitMix64) so the bench inputs do not depend on any RNG crate.
struct SplitMix(u64);
impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Each measurement is of 1024 queries; the groups say so (`Throughput::Elements`), so that
/// criterion also reports queries per second.
fn closest_point(c: &mut Criterion) {
    let mut g = c.benchmark_group("geom::closest_point");
    g.throughput(Throughput::Elements(1024));
    for &k in &[0.8, 0.2, 0.02] {
        let e = Ellipse::from_aspect(10.0, k, Point::new(50.0, 50.0), -0.7).unwrap();
        let mut rng = SplitMix(42);
        // Points in the contact shell: within one grain diameter of the boundary.
        let pts: Vec<Point> = (0..1024)
            .map(|_| {
                let t = rng.next_f64() * std::f64::consts::TAU;
                let q = e.point_at(t);
                q + e.normal_at(t) * (rng.next_f64() - 0.2)
            })
            .collect();
        g.bench_function(format!("k={k}"), |b| {
            b.iter_batched(
                || pts.clone(),
                |pts| {
                    let mut s = 0.0;
                    for p in &pts {
                        s += e.closest_point(black_box(*p)).distance;
                    }
                    s
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

/// 1024 contacts per measurement, as above.
fn kernels(c: &mut Criterion) {
    let law = ContactLaw::paper(10.0).unwrap();
    let mut rng = SplitMix(7);
    let pairs: Vec<(Vector, BodyVelocity, BodyVelocity)> = (0..1024)
        .map(|_| {
            let ang = rng.next_f64() * std::f64::consts::TAU;
            let r = 0.9 + 0.099 * rng.next_f64();
            let v = |rng: &mut SplitMix| BodyVelocity {
                v: Vector::new(10.0 * rng.next_f64() - 5.0, 10.0 * rng.next_f64() - 5.0),
                omega: 4.0 * rng.next_f64() - 2.0,
            };
            (
                Vector::new(r * ang.cos(), r * ang.sin()),
                v(&mut rng),
                v(&mut rng),
            )
        })
        .collect();
    let mut g = c.benchmark_group("contact::disk_disk");
    g.throughput(Throughput::Elements(1024));
    g.bench_function("paper", |b| {
        b.iter(|| {
            let mut s = Vector::zeros();
            for (d, vi, vj) in &pairs {
                if let Some(g) =
                    ContactGeometry::disk_disk(black_box(*d), 0.5, 0.5, 0.5, 1000.0 / 6.0)
                {
                    s += contact_force(&law, &g, vi, vj).force;
                }
            }
            s
        })
    });
    g.finish();
    let e = Ellipse::from_aspect(10.0, 0.8, Point::new(50.0, 50.0), -0.7).unwrap();
    let disks: Vec<(Point, BodyVelocity)> = (0..1024)
        .map(|_| {
            let t = rng.next_f64() * std::f64::consts::TAU;
            let p = e.point_at(t) + e.normal_at(t) * (0.5 - 0.01 * rng.next_f64());
            (
                p,
                BodyVelocity {
                    v: Vector::new(10.0, 0.0),
                    omega: 0.0,
                },
            )
        })
        .collect();
    let mut g = c.benchmark_group("contact::disk_ellipse");
    g.throughput(Throughput::Elements(1024));
    g.bench_function("paper", |b| {
        b.iter(|| {
            let mut s = Vector::zeros();
            for (p, v) in &disks {
                let cp = e.closest_point(black_box(*p));
                if let Some(g) = ContactGeometry::disk_surface(
                    cp.distance,
                    cp.normal,
                    cp.point - e.centre(),
                    0.5,
                    1.0,
                    1000.0 / 3.0,
                ) {
                    s += contact_force(&law, &g, v, &BodyVelocity::FIXED).force;
                }
            }
            s
        })
    });
    g.finish();
}

criterion_group!(benches, closest_point, kernels);
criterion_main!(benches);
