//! The tilted rectangle: the flat-plate limit of the obstacle (half-sides `a ≥ b > 0`, centre,
//! tilt φ of the long side from `+x`, counter-clockwise), with the closest point, signed
//! distance and outward normal that the engine's contact needs.
//!
//! In the local frame (centre at the origin, long side along `x'`) the rectangle is
//! `|x'| ≤ a, |y'| ≤ b`. For a query point `q`, with `d = (|q_x| − a, |q_y| − b)`:
//! - outside (`d_x > 0` or `d_y > 0`): the closest point is `q` clamped to the rectangle, the
//!   distance `|max(d, 0)|`, the normal `(q − point)/distance` (along an edge's normal, or
//!   radial from a corner);
//! - inside or on the boundary: the nearest edge is the one with the larger (less negative)
//!   `d` component; the point is `q` projected on it, the distance that component (≤ 0), the
//!   normal the edge's outward normal.

use crate::{ClosestPoint, Ellipse, GeomError, Point, Vector};
use serde::{Deserialize, Serialize};

/// A tilted rectangle with half-sides `a ≥ b > 0`.
///
/// ```
/// use granlift_geom::{Point, Rectangle};
/// let r = Rectangle::new(10.0, 2.0, Point::new(0.0, 0.0), 0.0).unwrap();
/// let c = r.closest_point(Point::new(3.0, 5.0));
/// assert_eq!((c.distance, c.point.y, c.normal.y), (3.0, 2.0, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rectangle {
    /// The ellipse with the same half-axes, centre and tilt: it owns their validation (also
    /// on deserialising), the cached `cos φ`, `sin φ` and the local ↔ global maps, which the
    /// two shapes share.
    frame: Ellipse,
}

impl Rectangle {
    /// Builds a validated rectangle: finite inputs, `a ≥ b > 0` (the ellipse's rules).
    pub fn new(a: f64, b: f64, centre: Point, phi: f64) -> Result<Self, GeomError> {
        Ellipse::new(a, b, centre, phi).map(|frame| Self { frame })
    }

    /// Builds the rectangle from the long half-side `a` and the aspect ratio `k = b/a ∈ (0, 1]`.
    pub fn from_aspect(a: f64, k: f64, centre: Point, phi: f64) -> Result<Self, GeomError> {
        Ellipse::from_aspect(a, k, centre, phi).map(|frame| Self { frame })
    }

    /// Long half-side.
    pub fn a(&self) -> f64 {
        self.frame.a()
    }
    /// Short half-side.
    pub fn b(&self) -> f64 {
        self.frame.b()
    }
    /// Centre in the global frame.
    pub fn centre(&self) -> Point {
        self.frame.centre()
    }
    /// Tilt φ of the long side.
    pub fn phi(&self) -> f64 {
        self.frame.phi()
    }
    /// Radius of the circumscribed circle, `√(a² + b²)`.
    pub fn circumradius(&self) -> f64 {
        self.a().hypot(self.b())
    }

    /// Conservative pre-test: `false` only if a disk of radius `r` at `p` cannot touch the
    /// rectangle (it lies outside the rectangle grown by `r` along both local axes, which
    /// contains every point within `r` of it).
    #[inline]
    pub fn may_touch(&self, p: Point, r: f64) -> bool {
        let q = self.frame.vector_to_local(p - self.centre());
        q.x.abs() < self.a() + r && q.y.abs() < self.b() + r
    }

    /// Closest boundary point to the global point `p`, with the signed distance (negative
    /// inside) and the outward unit normal, as for the ellipse ([`ClosestPoint`]).
    pub fn closest_point(&self, p: Point) -> ClosestPoint {
        let q = self.frame.vector_to_local(p - self.centre());
        let (a, b) = (self.a(), self.b());
        let (sx, sy) = (sign(q.x), sign(q.y));
        let (dx, dy) = (q.x.abs() - a, q.y.abs() - b);
        let (point, distance, normal) = if dx > 0.0 || dy > 0.0 {
            let c = Vector::new(q.x.clamp(-a, a), q.y.clamp(-b, b));
            let (ox, oy) = (dx.max(0.0), dy.max(0.0));
            let d = ox.hypot(oy);
            (c, d, Vector::new(sx * ox / d, sy * oy / d))
        } else if dx >= dy {
            (Vector::new(sx * a, q.y), dx, Vector::new(sx, 0.0))
        } else {
            (Vector::new(q.x, sy * b), dy, Vector::new(0.0, sy))
        };
        ClosestPoint {
            point: self.centre() + self.frame.vector_to_global(point),
            distance,
            normal: self.frame.vector_to_global(normal),
        }
    }

    /// About `m` (at least 4) points around the boundary for a closed outline,
    /// counter-clockwise from the local corner `(a, −b)`: the four corners, and points spaced
    /// evenly along each side, in proportion to its length.
    pub fn outline(&self, m: usize) -> Vec<Point> {
        let (a, b) = (self.a(), self.b());
        let corners = [
            Vector::new(a, -b),
            Vector::new(a, b),
            Vector::new(-a, b),
            Vector::new(-a, -b),
        ];
        let per = 4.0 * (a + b);
        let mut out = Vec::with_capacity(m.max(4) + 4);
        for i in 0..4 {
            let (c0, c1) = (corners[i], corners[(i + 1) % 4]);
            let len = (c1 - c0).norm();
            let n = ((m as f64 * len / per).round() as usize).max(1);
            for j in 0..n {
                out.push(
                    self.centre()
                        + self
                            .frame
                            .vector_to_global(c0 + (c1 - c0) * (j as f64 / n as f64)),
                );
            }
        }
        out
    }
}

/// `+1` for `x ≥ 0`, else `−1` (a point on an axis belongs to the positive side).
fn sign(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::math::{Isometry, Point as PPoint};
    use parry2d_f64::query::PointQuery;
    use parry2d_f64::shape::Cuboid;
    use proptest::prelude::*;

    proptest! {
        /// Distance, projection and inside/outside agree with parry2d's `Cuboid` (an
        /// independent implementation), for tilted rectangles and points inside and out.
        #[test]
        fn closest_point_matches_parry(
            a in 0.5f64..20.0, k in 0.01f64..1.0, phi in -4.0f64..4.0,
            cx in -50.0f64..50.0, cy in -50.0f64..50.0,
            px in -60.0f64..60.0, py in -60.0f64..60.0,
        ) {
            let r = Rectangle::from_aspect(a, k, Point::new(cx, cy), phi).unwrap();
            let cub = Cuboid::new(nalgebra::Vector2::new(a, k * a));
            let iso = Isometry::new(nalgebra::Vector2::new(cx, cy), phi);
            let p = PPoint::new(px, py);
            let proj = cub.project_point(&iso, &p, false);
            let ours = r.closest_point(Point::new(px, py));
            let dist = (proj.point - p).norm();
            let signed = if proj.is_inside { -dist } else { dist };
            prop_assert!((ours.distance - signed).abs() < 1e-9, "{} vs {}", ours.distance, signed);
            prop_assert!((ours.point - Point::new(proj.point.x, proj.point.y)).norm() < 1e-9);
            prop_assert!((ours.normal.norm() - 1.0).abs() < 1e-12);
            if ours.distance > 1e-9 {
                // Outside: p = point + distance · normal.
                let back = ours.point + ours.normal * ours.distance;
                prop_assert!((back - Point::new(px, py)).norm() < 1e-9);
            }
            // The pre-test never rejects a disk that touches.
            let rad = 0.5;
            if ours.distance < rad {
                prop_assert!(r.may_touch(Point::new(px, py), rad));
            }
        }
    }

    #[test]
    fn outline_runs_round_the_corners() {
        let r = Rectangle::new(2.0, 1.0, Point::new(5.0, 5.0), 0.0).unwrap();
        let o = r.outline(12);
        assert_eq!(o.len(), 12);
        // The corners are among the points.
        for c in [(7.0, 4.0), (7.0, 6.0), (3.0, 6.0), (3.0, 4.0)] {
            assert!(o.contains(&Point::new(c.0, c.1)), "corner {c:?}");
        }
        for p in &o {
            assert!(
                r.closest_point(*p).distance.abs() < 1e-12,
                "{p} on the boundary"
            );
        }
    }
}
