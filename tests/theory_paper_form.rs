//! The paper's own form of the lift, `L = −½ρU²(1+e) ∫_C^D sin 2θ cos θ ds(α)`, integrated over
//! the polar angle α with geom's θ–α mapping and the exact polar arc element
//! `ds = √(r² + (dr/dα)²) dα`, equals the theory crate's normal-vector form.

use granlift::geom::{theta_of_alpha, Ellipse, Point};
use granlift::theory::quadrature::integrate;
use granlift::theory::{dilute_force, Obstacle, Stream};
use std::f64::consts::PI;

fn paper_lift(a: f64, k: f64, phi: f64, s: &Stream) -> f64 {
    let e = Ellipse::from_aspect(a, k, Point::origin(), phi).unwrap();
    let b = e.b();
    let front = e.arc_front();
    let f = |alpha: f64| {
        let (sl, cl) = (alpha - phi).sin_cos();
        let q = b * b * cl * cl + a * a * sl * sl;
        let r = a * b / q.sqrt();
        let dr = -a * b * (a * a - b * b) * sl * cl / q.powf(1.5);
        let ds = (r * r + dr * dr).sqrt();
        let th = theta_of_alpha(&e, alpha);
        [(2.0 * th).sin() * th.cos() * ds]
    };
    let (v, _) = integrate(
        f,
        front.alpha_start,
        front.alpha_end,
        1e-13,
        1e-300,
        100_000,
    );
    -0.5 * s.density() * s.u * s.u * (1.0 + s.e) * v[0]
}

#[test]
fn paper_alpha_form_equals_normal_vector_form() {
    let s = Stream::PAPER_FIG2;
    for k in [0.8, 0.5, 0.2, 0.05] {
        for i in 0..=10 {
            let phi = -PI / 2.0 + i as f64 * PI / 20.0;
            let want = dilute_force(&Obstacle { a: 10.0, k, phi }, &s, 0.0).unwrap();
            let got = paper_lift(10.0, k, phi, &s);
            assert!(
                (got - want.lift).abs() < 1e-9 * want.drag,
                "k={k} phi={phi}: paper form {got} vs {}",
                want.lift
            );
        }
    }
}
