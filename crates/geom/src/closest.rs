//! The closest point on the ellipse to any point: the point, the signed distance and the
//! outward unit normal.
//!
//! Algorithm: D. Eberly, "Distance from a Point to an Ellipse, an Ellipsoid, or a
//! Hyperellipsoid" (Geometric Tools, 2013). By symmetry the query point is reflected into the
//! first quadrant of the local frame, `y = (y₀, y₁) ≥ 0`, with semi-axes `e₀ = a ≥ e₁ = b`. For
//! `y₀, y₁ > 0` the closest point is `x = (r₀ y₀/(s + r₀), y₁/(s + 1)) · (e₁², e₁²)/e₁²`, where `s`
//! is the unique root on `s > −1` of
//!
//! ```text
//! g(s) = (r₀ z₀/(s + r₀))² + (z₁/(s + 1))² − 1,   z_i = y_i/e_i,   r₀ = (e₀/e₁)²,
//! ```
//!
//! which lies in `[z₁ − 1, |(r₀z₀, z₁)| − 1]` (outside points) or `[z₁ − 1, 0]` (inside points).
//! Eberly brackets the root and bisects; here `g` is decreasing and convex on `s > −1`, so
//! Newton's method started anywhere left of the root (where `g ≥ 0`: the bracket's left end,
//! or `s = 0` for outside points, which is close to the root near the surface) climbs
//! monotonically to the root in a handful of steps. Any step that would leave the bracket or stop making
//! progress hands over to Eberly's bisection, which always terminates, so the query never
//! returns NaN for finite input. Points on an axis (`y₀ = 0` or `y₁ = 0`) take Eberly's closed
//! forms. The normal is taken from the gradient `(x'/a², y'/b²)` at the closest point, which is
//! well defined whether the query point is outside, on or inside the ellipse.

use crate::{Ellipse, Point, Vector};

/// Queries farther than `FAR · a` from the centre are pulled in to that radius before solving.
const FAR: f64 = 1e100;

/// Result of a closest-point query.
///
/// Sign conventions: `distance` is positive outside the ellipse, zero on its boundary and
/// negative inside (penetration depth); `normal` is the outward unit normal at `point`, so for
/// an outside query point `p`, `p = point + distance · normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// The closest boundary point.
    pub point: Point,
    /// Signed distance from the query point to the boundary (negative inside).
    pub distance: f64,
    /// Outward unit normal at `point`.
    pub normal: Vector,
}

/// Bisection on `g`, Eberly's `GetRoot`: the fallback that always terminates.
fn bisect_root(r0: f64, z0: f64, z1: f64, mut s0: f64, mut s1: f64) -> f64 {
    let n0 = r0 * z0;
    let mut s = s0;
    // 2100 halvings exhaust the f64 exponent range; the loop ends far sooner.
    for _ in 0..2100 {
        s = 0.5 * (s0 + s1);
        if s == s0 || s == s1 {
            break;
        }
        let ratio0 = n0 / (s + r0);
        let ratio1 = z1 / (s + 1.0);
        let g = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
        if g > 0.0 {
            s0 = s;
        } else if g < 0.0 {
            s1 = s;
        } else {
            break;
        }
    }
    s
}

/// The root of `g` on `s > −1` (see the module doc); `g0 = z₀² + z₁² − 1 ≠ 0`.
fn root(r0: f64, z0: f64, z1: f64, g0: f64) -> f64 {
    let n0 = r0 * z0;
    let lo = z1 - 1.0;
    // n0 and z1 stay below ~1e140 for the queries `local_closest_point` passes (far points are
    // pulled in first), so the plain square root cannot overflow.
    let hi = if g0 < 0.0 {
        0.0
    } else {
        (n0 * n0 + z1 * z1).sqrt() - 1.0
    };
    // Any start with g ≥ 0 climbs monotonically; outside the ellipse g(0) = g0 > 0, and s = 0
    // is much nearer the root than z₁ − 1 for the points that matter most (near the surface).
    let mut s = if g0 > 0.0 { lo.max(0.0) } else { lo };
    for _ in 0..64 {
        // Two divisions per step: the reciprocals serve both g and its derivative.
        let i0 = 1.0 / (s + r0);
        let i1 = 1.0 / (s + 1.0);
        let (u0, u1) = (n0 * i0, z1 * i1);
        let (q0, q1) = (u0 * u0, u1 * u1);
        let g = q0 + q1 - 1.0;
        if g <= 0.0 {
            return s;
        }
        let step = g / (2.0 * (q0 * i0 + q1 * i1));
        let next = s + step;
        if !next.is_finite() || next > hi {
            return bisect_root(r0, z0, z1, s, hi);
        }
        // Quadratic convergence: once the step is at rounding level of s + 1 (the scale that
        // enters x₁ = y₁/(s + 1)), the remaining error is far below it.
        if next <= s || step <= 4.0 * f64::EPSILON * (s + 1.0) {
            return next.max(s);
        }
        s = next;
    }
    bisect_root(r0, z0, z1, s, hi)
}

/// Closest point to `(y0, y1) ≥ 0` on `x²/e0² + y²/e1² = 1`, `e0 ≥ e1 > 0`, first quadrant.
fn first_quadrant(e0: f64, e1: f64, y0: f64, y1: f64) -> (f64, f64) {
    if y1 > 0.0 {
        if y0 > 0.0 {
            let z0 = y0 / e0;
            let z1 = y1 / e1;
            let g = z0 * z0 + z1 * z1 - 1.0;
            if g != 0.0 {
                let r0 = (e0 / e1) * (e0 / e1);
                let s = root(r0, z0, z1, g);
                (r0 * y0 / (s + r0), y1 / (s + 1.0))
            } else {
                (y0, y1)
            }
        } else {
            (0.0, e1)
        }
    } else {
        let numer0 = e0 * y0;
        let denom0 = (e0 - e1) * (e0 + e1);
        if numer0 < denom0 {
            let xde0 = numer0 / denom0;
            (e0 * xde0, e1 * (1.0 - xde0 * xde0).max(0.0).sqrt())
        } else {
            (e0, 0.0)
        }
    }
}

impl Ellipse {
    /// Closest point, local frame: query `p` and result both in the ellipse's own frame.
    pub fn local_closest_point(&self, p: Point) -> ClosestPoint {
        let (a, b) = (self.a(), self.b());
        // Far beyond the ellipse the closest point converges to the one whose normal points at
        // the query; pulling such a query in radially keeps every intermediate finite.
        let far = FAR * a;
        let r = p.x.hypot(p.y);
        let pq = if r > far {
            Point::new(p.x / r * far, p.y / r * far)
        } else {
            p
        };
        let (x0, x1) = first_quadrant(a, b, pq.x.abs(), pq.y.abs());
        let q = Point::new(x0.copysign(p.x), x1.copysign(p.y));
        let grad = Vector::new(q.x / (a * a), q.y / (b * b));
        let normal = grad / grad.norm();
        let inside = (pq.x / a).powi(2) + (pq.y / b).powi(2) < 1.0;
        let dist = if r > far {
            (p.x - q.x).hypot(p.y - q.y)
        } else {
            ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt()
        };
        ClosestPoint {
            point: q,
            distance: if inside { -dist } else { dist },
            normal,
        }
    }

    /// A cheap test that can only err on the safe side: `false` guarantees that the distance
    /// from `p` to the ellipse is at least `r`; `true` means "maybe closer", to be settled by
    /// [`Ellipse::closest_point`].
    ///
    /// With `F = x'²/a² + y'²/b² − 1` and q the closest point, `F(p) = F(p) − F(q) ≤
    /// max|∇F| · |p − q|` along the segment; within the circle of radius `a + r` around the
    /// centre, `|∇F| = 2√(x'²/a⁴ + y'²/b⁴) ≤ 2(a + r)/b²`. So outside that circle, or where
    /// `F(p) ≥ 2r(a + r)/b²`, the distance is at least `r`.
    #[inline]
    pub fn may_touch(&self, p: Point, r: f64) -> bool {
        let q = self.point_to_local(p);
        let reach = self.a() + r;
        if q.x * q.x + q.y * q.y >= reach * reach {
            return false;
        }
        let (a, b) = (self.a(), self.b());
        let f = (q.x / a) * (q.x / a) + (q.y / b) * (q.y / b) - 1.0;
        f < 2.0 * r * reach / (b * b)
    }

    /// Closest point on the ellipse to the global point `p`, in global coordinates.
    ///
    /// ```
    /// use granlift_geom::{Ellipse, Point};
    /// let e = Ellipse::new(2.0, 1.0, Point::new(10.0, 0.0), std::f64::consts::FRAC_PI_2).unwrap();
    /// // Major axis along y: the point (10, 5) is 3 above the top vertex (10, 2).
    /// let c = e.closest_point(Point::new(10.0, 5.0));
    /// assert!((c.distance - 3.0).abs() < 1e-14);
    /// assert!((c.point - Point::new(10.0, 2.0)).norm() < 1e-14);
    /// assert!((c.normal.y - 1.0).abs() < 1e-14);
    /// ```
    pub fn closest_point(&self, p: Point) -> ClosestPoint {
        let local = self.local_closest_point(self.point_to_local(p));
        ClosestPoint {
            point: self.point_to_global(local.point),
            distance: local.distance,
            normal: self.vector_to_global(local.normal),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Brute-force reference: minimise over a dense parameter sample, then refine by
    /// golden-section search on the eccentric anomaly.
    fn brute(e: &Ellipse, p: Point) -> f64 {
        let n = 4096;
        let dist = |t: f64| (e.local_point_at(t) - p).norm();
        let mut best = 0;
        for i in 0..n {
            if dist(i as f64 * TAU / n as f64) < dist(best as f64 * TAU / n as f64) {
                best = i;
            }
        }
        let (mut lo, mut hi) = (
            (best as f64 - 1.0) * TAU / n as f64,
            (best as f64 + 1.0) * TAU / n as f64,
        );
        let gr = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..200 {
            let m1 = hi - gr * (hi - lo);
            let m2 = lo + gr * (hi - lo);
            if dist(m1) < dist(m2) {
                hi = m2
            } else {
                lo = m1
            }
        }
        dist(0.5 * (lo + hi))
    }

    #[test]
    fn matches_brute_force_inside_and_outside() {
        for &k in &[1.0, 0.8, 0.5, 0.2, 0.05, 0.02] {
            let e = Ellipse::from_aspect(10.0, k, Point::origin(), 0.0).unwrap();
            for i in 0..40 {
                for &r in &[0.1, 0.5, 0.9, 0.999, 1.0, 1.001, 1.05, 1.5, 3.0, 20.0] {
                    let ang = (i as f64 + 0.3) * TAU / 40.0;
                    let p = Point::new(r * 10.0 * ang.cos(), r * 10.0 * k * ang.sin());
                    let c = e.local_closest_point(p);
                    let want = brute(&e, p);
                    assert!(
                        (c.distance.abs() - want).abs() < 1e-11,
                        "k={k} p={p:?} got={} want={want}",
                        c.distance
                    );
                    if want > 1e-9 {
                        assert_eq!(c.distance < 0.0, r < 1.0, "sign at {p:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn special_points() {
        let e = Ellipse::new(5.0, 2.0, Point::origin(), 0.0).unwrap();
        // Centre: nearest boundary is the minor vertex, distance −b.
        let c = e.local_closest_point(Point::origin());
        assert_eq!(c.distance, -2.0);
        assert_eq!(c.point, Point::new(0.0, 2.0));
        assert_eq!(c.normal, Vector::new(0.0, 1.0));
        // On the major axis inside, beyond the evolute: the major vertex.
        let c = e.local_closest_point(Point::new(4.9, 0.0));
        assert!((c.distance + 0.1).abs() < 1e-14);
        // On the major axis inside the evolute cusp (x < (a²−b²)/a = 4.2): off-axis closest point.
        let c = e.local_closest_point(Point::new(1.0, 0.0));
        assert!(c.point.y > 0.0 && c.distance < 0.0);
        assert!((c.distance.abs() - brute(&e, Point::new(1.0, 0.0))).abs() < 1e-12);
        // On the boundary exactly.
        let c = e.local_closest_point(Point::new(5.0, 0.0));
        assert_eq!(c.distance, 0.0);
        // Far away.
        let c = e.local_closest_point(Point::new(1e12, 3e12));
        assert!(c.distance.is_finite() && c.distance > 0.0);
        assert!(c.normal.norm().is_finite());
        // Circle at its centre.
        let circ = Ellipse::new(3.0, 3.0, Point::origin(), 0.0).unwrap();
        let c = circ.local_closest_point(Point::origin());
        assert_eq!(c.distance, -3.0);
    }

    #[test]
    fn extreme_inputs_never_nan() {
        let e = Ellipse::from_aspect(10.0, 0.02, Point::new(1.0, 1.0), -0.7).unwrap();
        for &x in &[1e-300, -1e-300, 1e-8, 1e8, 1e200, -1e200, f64::MAX / 4.0] {
            for &y in &[0.0, 1e-300, 1e-8, -1.0, 1e8, 1e200] {
                let c = e.closest_point(Point::new(x, y));
                assert!(c.distance.is_finite() && c.distance > 0.0, "{x} {y}");
                assert!(c.point.x.is_finite() && c.point.y.is_finite(), "{x} {y}");
                assert!((c.normal.norm() - 1.0).abs() < 1e-12);
            }
        }
    }
}
