//! The convex polygon obstacle (`granlift_geom::Polygon`): its closest point, signed distance
//! and normal agree with parry2d's `ConvexPolygon` (an independent implementation, GJK/EPA) on
//! random tilted polygons whose centre is not their centroid, for points inside and out; its
//! pre-test never rejects a disk that touches; a 4-vertex polygon is the rectangle of the same
//! half-sides and tilt to 1e-12.

use granlift::geom::{Obstacle, Point, Polygon, Rectangle};
use parry2d_f64::math::{Isometry, Point as PPoint};
use parry2d_f64::na as pna;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::ConvexPolygon;
use proptest::prelude::*;
use std::f64::consts::TAU;

/// Vertices on an ellipse of semi-axes (ra, rb) at `n` angles (sorted, at least 0.2 rad apart
/// so that no vertex is nearly collinear), shifted by (ox, oy): convex, counter-clockwise.
fn polygon_strategy() -> impl Strategy<Value = (Vec<[f64; 2]>, Point, f64)> {
    (
        3usize..9,
        prop::collection::vec(0.0f64..1.0, 9),
        (1.0f64..15.0, 0.3f64..1.0),
        (-3.0f64..3.0, -3.0f64..3.0),
        (-50.0f64..50.0, -50.0f64..50.0),
        -4.0f64..4.0,
    )
        .prop_map(|(n, u, (ra, k), (ox, oy), (cx, cy), phi)| {
            // Gaps of at least 0.2 rad that sum to 2π.
            let spare = TAU - 0.2 * n as f64;
            let w: f64 = u[..n].iter().map(|x| x + 0.05).sum();
            let mut t = u[8] * TAU;
            let verts = (0..n)
                .map(|i| {
                    let v = [ra * t.cos() + ox, k * ra * t.sin() + oy];
                    t += 0.2 + spare * (u[i] + 0.05) / w;
                    v
                })
                .collect();
            (verts, Point::new(cx, cy), phi)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Distance, projection and inside/outside as parry's; `p = point + distance · normal`
    /// inside and out, with a unit normal; the pre-test conservative.
    #[test]
    fn closest_point_matches_parry(
        (verts, c, phi) in polygon_strategy(),
        (px, py) in (-80.0f64..80.0, -80.0f64..80.0),
        frac in 0.0f64..1.0,
        clockwise in any::<bool>(),
    ) {
        let mut given = verts.clone();
        if clockwise {
            given.reverse();
        }
        let poly = Polygon::new(&given, c, phi).unwrap();
        let pts: Vec<PPoint<f64>> = verts.iter().map(|v| PPoint::new(v[0], v[1])).collect();
        let theirs = ConvexPolygon::from_convex_polyline(pts).expect("convex");
        prop_assert_eq!(theirs.points().len(), verts.len());
        let iso = Isometry::new(pna::Vector2::new(c.x, c.y), phi);
        // Points far and near: p, and p pulled towards the centre (many land inside).
        for p in [Point::new(px, py), c + (Point::new(px, py) - c) * frac * 0.2] {
            let proj = theirs.project_point(&iso, &PPoint::new(p.x, p.y), false);
            let ours = poly.closest_point(p);
            let dist = (proj.point - PPoint::new(p.x, p.y)).norm();
            let signed = if proj.is_inside { -dist } else { dist };
            prop_assert!((ours.distance - signed).abs() < 1e-9, "{} vs {}", ours.distance, signed);
            prop_assert!((ours.point - Point::new(proj.point.x, proj.point.y)).norm() < 1e-9);
            prop_assert!((ours.normal.norm() - 1.0).abs() < 1e-12);
            let back = ours.point + ours.normal * ours.distance;
            prop_assert!((back - p).norm() < 1e-9, "{:?}", back - p);
            for r in [0.5, 3.0] {
                if ours.distance < r {
                    prop_assert!(poly.may_touch(p, r));
                }
            }
        }
        // The circumradius contains every vertex, and one lies on it.
        let far = poly.outline(64).iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
        prop_assert!((far - poly.circumradius()).abs() < 1e-9);
    }
}

#[test]
fn four_vertices_are_the_rectangle() {
    for (a, b, phi) in [
        (10.0, 8.0, -std::f64::consts::FRAC_PI_4),
        (8.0, 2.0, 1.2),
        (3.0, 3.0, 0.0),
    ] {
        let c = Point::new(50.0, 50.0);
        let r = Rectangle::new(a, b, c, phi).unwrap();
        let p = Polygon::new(&[[-a, -b], [a, -b], [a, b], [-a, b]], c, phi).unwrap();
        assert_eq!(p.area(), Obstacle::area(&r));
        assert!((p.circumradius() - r.circumradius()).abs() < 1e-12);
        for i in 0..4000 {
            let ang = i as f64 * 0.0173;
            let rad = 0.05 + (i % 97) as f64 * 0.3;
            let q = c + pna::Vector2::new(rad * ang.cos(), rad * ang.sin());
            let (x, y) = (p.closest_point(q), r.closest_point(q));
            assert!(
                (x.distance - y.distance).abs() < 1e-12
                    && (x.point - y.point).norm() < 1e-12
                    && (x.normal - y.normal).norm() < 1e-12,
                "{q}: {x:?} vs {y:?}"
            );
            assert_eq!(p.may_touch(q, 0.5), r.may_touch(q, 0.5), "{q}");
        }
    }
}
