//! Closest-point properties of the tilted ellipse, checked on random inputs (proptest), and
//! cross-checked against parry's distance queries: a circle must match parry's `Ball` exactly,
//! and any ellipse must match a fine inscribed convex polygon within the polygon's own
//! sagitta bound.

use granlift::geom::{Ellipse, Point, Vector};
use parry2d_f64::na as pna;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Ball, ConvexPolygon};
use proptest::prelude::*;
use std::f64::consts::TAU;

fn ellipse_strategy() -> impl Strategy<Value = Ellipse> {
    (
        0.5f64..50.0,
        0.02f64..=1.0,
        -10.0f64..10.0,
        -10.0f64..10.0,
        -4.0f64..4.0,
    )
        .prop_map(|(a, k, cx, cy, phi)| {
            Ellipse::from_aspect(a, k, Point::new(cx, cy), phi).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The closest point lies on the ellipse, p − q is along the normal with the signed
    /// distance, and no sampled boundary point is closer.
    #[test]
    fn closest_point_properties(e in ellipse_strategy(), u in -3.0f64..3.0, v in -3.0f64..3.0) {
        let p = e.centre() + Vector::new(u * e.a(), v * e.a());
        let c = e.closest_point(p);
        let scale = e.a().max((p - e.centre()).norm());
        // On the ellipse: the local implicit value times b² is a length scale error.
        let q = e.point_to_local(c.point);
        let on = ((q.x / e.a()).powi(2) + (q.y / e.b()).powi(2) - 1.0) * e.b();
        prop_assert!(on.abs() < 1e-12 * scale, "off boundary by {on}");
        // p = q + distance · n.
        let recon = c.point + c.normal * c.distance;
        prop_assert!((recon - p).norm() < 1e-12 * scale * e.a() / e.b(), "{:?}", recon - p);
        prop_assert!((c.normal.norm() - 1.0).abs() < 1e-14);
        prop_assert_eq!(c.distance < 0.0, e.contains(p) && c.distance.abs() > 1e-12 * scale);
        // Minimality against 2000 sampled boundary points.
        for i in 0..2000 {
            let s = e.point_at(i as f64 * TAU / 2000.0);
            prop_assert!(c.distance.abs() <= (s - p).norm() + 1e-12 * scale);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// `may_touch` is conservative: whenever it says no, the distance is at least r.
    #[test]
    fn may_touch_never_misses_a_contact(e in ellipse_strategy(), u in -1.3f64..1.3, v in -1.3f64..1.3, r in 0.01f64..2.0) {
        let p = e.centre() + Vector::new(u * (e.a() + r), v * (e.a() + r));
        if !e.may_touch(p, r) {
            prop_assert!(e.closest_point(p).distance >= r * (1.0 - 1e-12));
        }
    }
}

#[test]
fn circle_matches_parry_ball() {
    let e = Ellipse::new(3.0, 3.0, Point::new(1.0, -2.0), 0.7).unwrap();
    let ball = Ball::new(3.0);
    for i in 0..500 {
        let ang = i as f64 * 0.137;
        let r = 0.01 + (i % 50) as f64 * 0.2;
        let local = pna::Point2::new(r * ang.cos(), r * ang.sin());
        let p = e.centre() + Vector::new(local.x, local.y);
        let ours = e.closest_point(p).distance;
        // Non-solid query: parry returns the distance to the boundary, negative inside.
        let signed = ball.distance_to_local_point(&local, false);
        assert_eq!(signed < 0.0, ball.contains_local_point(&local), "r={r}");
        assert!((ours - signed).abs() < 1e-12, "r={r}: {ours} vs {signed}");
    }
}

#[test]
fn ellipse_matches_parry_polygon_within_sagitta() {
    // parry merges nearly collinear vertices, which would coarsen a much finer polygon.
    let n = 1000;
    for &k in &[0.8, 0.5, 0.2, 0.05] {
        for &phi in &[0.0, -0.4, -1.2] {
            let e = Ellipse::from_aspect(10.0, k, Point::new(50.0, 50.0), phi).unwrap();
            let verts: Vec<pna::Point2<f64>> = (0..n)
                .map(|i| {
                    let q = e.local_point_at(i as f64 * TAU / n as f64);
                    pna::Point2::new(q.x, q.y)
                })
                .collect();
            let poly = ConvexPolygon::from_convex_polyline(verts).expect("convex polygon");
            let dt = TAU / n as f64;
            let sagitta = (e.a() / (e.b() * e.b())) * (e.a() * dt).powi(2) / 8.0;
            for i in 0..400 {
                let ang = i as f64 * 0.0571;
                let r = 1.0 + (i % 20) as f64 * 0.3;
                let local = pna::Point2::new(r * e.a() * ang.cos(), r * e.b() * ang.sin() + 0.1);
                let p = e.point_to_global(Point::new(local.x, local.y));
                let ours = e.closest_point(p).distance;
                if ours <= 0.0 {
                    continue;
                }
                let theirs = poly.distance_to_local_point(&local, true);
                assert!(
                    theirs >= ours - 1e-10 && theirs - ours <= sagitta + 1e-10,
                    "k={k} phi={phi} ours={ours} parry={theirs} sagitta={sagitta}"
                );
            }
        }
    }
}

/// The ellipse's radius of curvature at a boundary point is that of the curve (a finite
/// difference of the parametrisation, `ρ = |r'|³/|r' × r''|`), `a` for a circle, `b²/a` and
/// `a²/b` at the vertices; flat shapes report infinity.
#[test]
fn radius_of_curvature_is_the_curves() {
    use granlift::geom::{Ellipse, Obstacle, Point, Rectangle};
    let c = Point::new(3.0, -2.0);
    for (a, k, phi) in [
        (5.0, 0.5, 0.3),
        (10.0, 0.8, -0.7),
        (2.0, 1.0, 0.0),
        (40.0, 0.2, 2.0),
    ] {
        let e = Ellipse::from_aspect(a, k, c, phi).unwrap();
        let b = a * k;
        for t in [0.0, 0.4, 1.0, std::f64::consts::FRAC_PI_2, 2.5, 4.0] {
            let h = 1e-4;
            let (p0, p1, p2) = (e.point_at(t - h), e.point_at(t), e.point_at(t + h));
            let d1 = (p2 - p0) / (2.0 * h);
            let d2 = (p2 - p1 * 2.0 + p0.coords) / (h * h);
            let want = d1.norm().powi(3) / (d1.x * d2.y - d1.y * d2.x).abs();
            let got = Obstacle::radius_of_curvature(&e, p1);
            assert!(
                (got - want).abs() < 1e-6 * want,
                "a={a} k={k} t={t}: {got} vs {want}"
            );
        }
        let vertex = e.point_at(0.0);
        assert!((Obstacle::radius_of_curvature(&e, vertex) - b * b / a).abs() < 1e-12 * a);
        let co_vertex = e.point_at(std::f64::consts::FRAC_PI_2);
        assert!((Obstacle::radius_of_curvature(&e, co_vertex) - a * a / b).abs() < 1e-9 * a);
    }
    let r = Rectangle::from_aspect(4.0, 0.5, c, 0.3).unwrap();
    assert_eq!(Obstacle::radius_of_curvature(&r, c), f64::INFINITY);
}
