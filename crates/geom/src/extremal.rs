//! The extremal points of the tilted ellipse and the arcs of its upstream face.
//!
//! A is the leftmost (upstream) point, B the rightmost, C the lowest and D the highest, in the
//! global frame (docs/conventions.md). The paper's eqs. `x_DC`, `y_DC`, `x_AB`, `y_AB`:
//!
//! ```text
//! x_{D,C} = x_E ± sinφ cosφ (a² − b²) / √(a² sin²φ + b² cos²φ),  y_{D,C} = y_E ± √(a² sin²φ + b² cos²φ),
//! x_{B,A} = x_E ± √(a² cos²φ + b² sin²φ),  y_{B,A} = y_E ± sinφ cosφ (a² − b²) / √(a² cos²φ + b² sin²φ),
//! ```
//!
//! with the upper sign for D and B. The outward normal θ is 0 at B, π/2 at D, π at A and 3π/2
//! at C; going counter-clockwise the boundary runs B → D → A → C → B. The upstream face (the
//! part whose normal has `n_x < 0`, hit by a stream moving along `+x`) is the arc C–A–D, split
//! into AD (from D to A, normals with `n_y > 0`: collisions there push the obstacle down) and AC
//! (from A to C, `n_y < 0`: collisions push it up).
//!
//! Arcs are given as counter-clockwise ranges of the eccentric anomaly `t` (local point
//! `(a cos t, b sin t)`) and of the polar angle α.

use crate::{Ellipse, Point, Vector};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The four extremal points, global frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExtremalPoints {
    /// Leftmost point (upstream).
    pub a: Point,
    /// Rightmost point (downstream).
    pub b: Point,
    /// Lowest point.
    pub c: Point,
    /// Highest point.
    pub d: Point,
}

/// Which part of the boundary a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ArcLabel {
    /// Upstream arc from D to A (`n_x < 0`, `n_y ≥ 0`).
    AD,
    /// Upstream arc from A to C (`n_x < 0`, `n_y < 0`).
    AC,
    /// Downstream arc C–B–D (`n_x ≥ 0`).
    Back,
}

/// A counter-clockwise boundary arc, as ranges of eccentric anomaly and polar angle.
///
/// `t_end > t_start` and `alpha_end > alpha_start`; the values are unwrapped (may exceed 2π).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Arc {
    /// Eccentric anomaly at the start of the arc.
    pub t_start: f64,
    /// Eccentric anomaly at the end of the arc.
    pub t_end: f64,
    /// Polar angle α (global) at the start of the arc.
    pub alpha_start: f64,
    /// Polar angle α (global) at the end of the arc.
    pub alpha_end: f64,
}

/// Reduces `x` to `[0, 2π)`.
#[inline]
pub(crate) fn wrap_tau(x: f64) -> f64 {
    let r = x.rem_euclid(TAU);
    // rem_euclid can return exactly TAU for tiny negative inputs.
    if r >= TAU {
        0.0
    } else {
        r
    }
}

impl Arc {
    /// Whether the polar angle `alpha` (any branch) falls on the arc.
    pub fn contains_alpha(&self, alpha: f64) -> bool {
        wrap_tau(alpha - self.alpha_start) <= self.alpha_end - self.alpha_start
    }
    /// Whether the eccentric anomaly `t` (any branch) falls on the arc.
    pub fn contains_t(&self, t: f64) -> bool {
        wrap_tau(t - self.t_start) <= self.t_end - self.t_start
    }
}

impl Ellipse {
    /// The eccentric anomaly of the boundary point whose outward normal makes angle `theta`
    /// with `+x`: `t = atan2(b sin(θ−φ), a cos(θ−φ))`.
    pub fn t_of_theta(&self, theta: f64) -> f64 {
        let tl = theta - self.phi();
        (self.b() * tl.sin()).atan2(self.a() * tl.cos())
    }

    /// The eccentric anomalies `(t_A, t_B, t_C, t_D)`, with `t_B ∈ (−π, π]` and
    /// `t_B < t_D < t_A < t_C < t_B + 2π`.
    pub fn extremal_t(&self) -> (f64, f64, f64, f64) {
        let t_b = self.t_of_theta(0.0);
        let t_d = t_b + wrap_tau(self.t_of_theta(FRAC_PI_2) - t_b);
        let t_a = t_b + wrap_tau(self.t_of_theta(PI) - t_b);
        let t_c = t_b + wrap_tau(self.t_of_theta(3.0 * FRAC_PI_2) - t_b);
        (t_a, t_b, t_c, t_d)
    }

    /// The extremal points A, B, C, D by the paper's closed forms (see the module doc).
    pub fn extremal_points(&self) -> ExtremalPoints {
        let (a2, b2) = (self.a() * self.a(), self.b() * self.b());
        let (s, c) = self.phi().sin_cos();
        let sc = s * c * (a2 - b2);
        let rv = (a2 * s * s + b2 * c * c).sqrt();
        let rh = (a2 * c * c + b2 * s * s).sqrt();
        let e = self.centre();
        ExtremalPoints {
            a: Point::new(e.x - rh, e.y - sc / rh),
            b: Point::new(e.x + rh, e.y + sc / rh),
            c: Point::new(e.x - sc / rv, e.y - rv),
            d: Point::new(e.x + sc / rv, e.y + rv),
        }
    }

    /// The polar angle α, global, of a global point relative to the centre, in `(−π, π]`.
    pub fn alpha_of_point(&self, p: Point) -> f64 {
        let v = p - self.centre();
        v.y.atan2(v.x)
    }

    fn arc_between(&self, t0: f64, t1: f64) -> Arc {
        let alpha_start = self.alpha_of_point(self.point_at(t0));
        let alpha_end =
            alpha_start + wrap_tau(self.alpha_of_point(self.point_at(t1)) - alpha_start);
        Arc {
            t_start: t0,
            t_end: t1,
            alpha_start,
            alpha_end,
        }
    }

    /// Arc AD: counter-clockwise from D to A.
    pub fn arc_ad(&self) -> Arc {
        let (t_a, _, _, t_d) = self.extremal_t();
        self.arc_between(t_d, t_a)
    }

    /// Arc AC: counter-clockwise from A to C.
    pub fn arc_ac(&self) -> Arc {
        let (t_a, _, t_c, _) = self.extremal_t();
        self.arc_between(t_a, t_c)
    }

    /// The whole upstream face C–A–D: counter-clockwise from D through A to C.
    pub fn arc_front(&self) -> Arc {
        let (_, _, t_c, t_d) = self.extremal_t();
        self.arc_between(t_d, t_c)
    }

    /// Which arc a boundary point with global outward unit normal `n` lies on
    /// ([`ArcLabel::of_normal`]: for the ellipse the normal's classification is its arcs).
    #[inline]
    pub fn arc_of_normal(n: Vector) -> ArcLabel {
        ArcLabel::of_normal(n)
    }
}

impl ArcLabel {
    /// The label of a boundary point with global outward unit normal `n`: `Back` for
    /// `n_x ≥ 0`, else `AD` for `n_y ≥ 0` and `AC` below. On the ellipse these are its arcs
    /// between the extremal points (D–A and A–C, [`Ellipse::arc_ad`], [`Ellipse::arc_ac`]);
    /// on any other convex shape, its upstream faces split by the sign of `n_y`.
    ///
    /// ```
    /// use granlift_geom::{ArcLabel, Vector};
    /// assert_eq!(ArcLabel::of_normal(Vector::new(-1.0, 0.0)), ArcLabel::AD);
    /// assert_eq!(ArcLabel::of_normal(Vector::new(-0.6, -0.8)), ArcLabel::AC);
    /// assert_eq!(ArcLabel::of_normal(Vector::new(0.0, -1.0)), ArcLabel::Back);
    /// ```
    #[inline]
    pub fn of_normal(n: Vector) -> ArcLabel {
        if n.x >= 0.0 {
            ArcLabel::Back
        } else if n.y >= 0.0 {
            ArcLabel::AD
        } else {
            ArcLabel::AC
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipses() -> Vec<Ellipse> {
        let mut v = Vec::new();
        for &k in &[1.0, 0.8, 0.5, 0.2, 0.02] {
            for i in 0..=20 {
                let phi = -PI + i as f64 * PI / 10.0;
                v.push(Ellipse::from_aspect(10.0, k, Point::new(3.0, -7.0), phi).unwrap());
            }
        }
        v
    }

    /// Brute force: sample the boundary densely and take the extremes.
    #[test]
    fn closed_forms_match_dense_sampling() {
        for e in ellipses() {
            let n = 200_000;
            let pts: Vec<Point> = (0..n)
                .map(|i| e.point_at(i as f64 * TAU / n as f64))
                .collect();
            let ext = e.extremal_points();
            let (xmin, xmax, ymin, ymax) = pts.iter().fold(
                (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
                |(a, b, c, d), p| (a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)),
            );
            // Extremal coordinates are flat to second order: sampling error ~ a (Δt)²/2.
            let tol = 10.0 * (TAU / n as f64).powi(2) * 10.0;
            assert!((ext.a.x - xmin).abs() < tol, "{e:?}");
            assert!((ext.b.x - xmax).abs() < tol);
            assert!((ext.c.y - ymin).abs() < tol);
            assert!((ext.d.y - ymax).abs() < tol);
            // All four lie on the ellipse.
            for p in [ext.a, ext.b, ext.c, ext.d] {
                assert!(e.implicit(p).abs() < 1e-12, "{p:?} off {e:?}");
            }
        }
    }

    #[test]
    fn extremal_t_match_closed_forms_and_normals() {
        for e in ellipses() {
            let (t_a, t_b, t_c, t_d) = e.extremal_t();
            assert!(t_b < t_d && t_d < t_a && t_a < t_c && t_c < t_b + TAU);
            let ext = e.extremal_points();
            for (t, p, theta) in [
                (t_a, ext.a, PI),
                (t_b, ext.b, 0.0),
                (t_c, ext.c, 1.5 * PI),
                (t_d, ext.d, FRAC_PI_2),
            ] {
                assert!((e.point_at(t) - p).norm() < 1e-12, "{e:?}");
                let n = e.normal_at(t);
                assert!((n - Vector::new(theta.cos(), theta.sin())).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn arcs_agree_with_normal_classification() {
        for e in ellipses() {
            let (ad, ac, front) = (e.arc_ad(), e.arc_ac(), e.arc_front());
            for i in 0..1000 {
                let t = (i as f64 + 0.5) * TAU / 1000.0;
                let p = e.point_at(t);
                let alpha = e.alpha_of_point(p);
                let label = Ellipse::arc_of_normal(e.normal_at(t));
                assert_eq!(ad.contains_t(t), label == ArcLabel::AD, "{e:?} t={t}");
                assert_eq!(ac.contains_t(t), label == ArcLabel::AC);
                assert_eq!(front.contains_t(t), label != ArcLabel::Back);
                assert_eq!(ad.contains_alpha(alpha), label == ArcLabel::AD);
                assert_eq!(ac.contains_alpha(alpha), label == ArcLabel::AC);
            }
        }
    }

    #[test]
    fn circle_arcs_are_quarter_turns() {
        let e = Ellipse::new(2.0, 2.0, Point::origin(), 0.3).unwrap();
        let ad = e.arc_ad();
        assert!((ad.alpha_end - ad.alpha_start - FRAC_PI_2).abs() < 1e-14);
        assert!((ad.alpha_start - FRAC_PI_2).abs() < 1e-14);
    }
}
