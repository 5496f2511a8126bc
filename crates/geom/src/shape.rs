//! What the engine asks of an obstacle, as a trait, and the shapes it can be.
//!
//! [`Obstacle`] is the whole contract between the engine and an obstacle shape: the centre and
//! circumscribed radius (the broad phase), a conservative pre-test, the closest point with the
//! signed distance and outward normal (the narrow phase and the contact), the outline (plots
//! and exports), the area, and the local radius of curvature (a contact law whose stiffness
//! depends on it). Nothing in it is the
//! paper's: the arcs AD/AC between the extremal points and the dilute-stream theory are the
//! ellipse's own ([`crate::extremal`], reached through [`Shape::as_ellipse`]); the
//! classification of a contact by its outward normal ([`crate::ArcLabel::of_normal`]) needs no shape.
//! [`Shape`] is the closed set the engine runs, dispatched by `match` (no virtual call in the
//! contact loop). A new shape is one module implementing [`Obstacle`] plus its variant here
//! and its name in the engine's `obstacle.shape` key.

use crate::{ClosestPoint, Ellipse, Point, Polygon, Rectangle};
use serde::{Deserialize, Serialize};

/// An obstacle shape, in global coordinates.
pub trait Obstacle {
    /// Its centre (the origin of the polar angle α).
    fn centre(&self) -> Point;
    /// The radius of the circle about [`Obstacle::centre`] that contains it.
    fn circumradius(&self) -> f64;
    /// `false` only if a disk of radius `r` at `p` certainly does not touch it.
    fn may_touch(&self, p: Point, r: f64) -> bool;
    /// The closest boundary point to `p`, the signed distance (negative inside), the outward
    /// unit normal.
    fn closest_point(&self, p: Point) -> ClosestPoint;
    /// About `m` points around the boundary, counter-clockwise, for a closed outline (a
    /// polygon gives at least its vertices).
    fn outline(&self, m: usize) -> Vec<Point>;
    /// The local radius of curvature ρ of the boundary at its point `q` (a point of
    /// [`Obstacle::closest_point`]); `f64::INFINITY` where it is flat, the default (a contact
    /// law that depends on the curvature takes the effective radius `r ρ/(r + ρ)` from it).
    fn radius_of_curvature(&self, q: Point) -> f64 {
        let _ = q;
        f64::INFINITY
    }
    /// The smallest [`Obstacle::radius_of_curvature`] over the boundary (the stiffest-curved
    /// point, where a curvature-dependent contact law's impact overlaps deepest); `f64::INFINITY`
    /// for a flat-faced shape, the default.
    fn min_radius_of_curvature(&self) -> f64 {
        f64::INFINITY
    }
    /// The area it covers (d²).
    fn area(&self) -> f64;
}

impl Obstacle for Ellipse {
    fn centre(&self) -> Point {
        Ellipse::centre(self)
    }
    fn circumradius(&self) -> f64 {
        Ellipse::circumradius(self)
    }
    #[inline]
    fn may_touch(&self, p: Point, r: f64) -> bool {
        Ellipse::may_touch(self, p, r)
    }
    #[inline]
    fn closest_point(&self, p: Point) -> ClosestPoint {
        Ellipse::closest_point(self, p)
    }
    fn outline(&self, m: usize) -> Vec<Point> {
        (0..m)
            .map(|k| self.point_at(std::f64::consts::TAU * k as f64 / m as f64))
            .collect()
    }
    /// `π a b`.
    fn area(&self) -> f64 {
        std::f64::consts::PI * self.a() * self.b()
    }
    /// `ρ = a² b² (x'²/a⁴ + y'²/b⁴)^{3/2}` at the local point `(x', y')` of `q`: `b²/a` at
    /// the ends of the major axis, `a²/b` at those of the minor, `a` for a circle.
    fn radius_of_curvature(&self, q: Point) -> f64 {
        let l = self.point_to_local(q);
        let (a2, b2) = (self.a() * self.a(), self.b() * self.b());
        let s = l.x * l.x / (a2 * a2) + l.y * l.y / (b2 * b2);
        a2 * b2 * s * s.sqrt()
    }
    /// `b²/a`, at the ends of the major axis.
    fn min_radius_of_curvature(&self) -> f64 {
        self.b() * self.b() / self.a()
    }
}

impl Obstacle for Rectangle {
    fn centre(&self) -> Point {
        Rectangle::centre(self)
    }
    fn circumradius(&self) -> f64 {
        Rectangle::circumradius(self)
    }
    #[inline]
    fn may_touch(&self, p: Point, r: f64) -> bool {
        Rectangle::may_touch(self, p, r)
    }
    #[inline]
    fn closest_point(&self, p: Point) -> ClosestPoint {
        Rectangle::closest_point(self, p)
    }
    fn outline(&self, m: usize) -> Vec<Point> {
        Rectangle::outline(self, m)
    }
    /// `4 a b`.
    fn area(&self) -> f64 {
        4.0 * self.a() * self.b()
    }
}

/// The obstacle shapes the engine runs. `Clone`, not `Copy`: a shape may hold its data
/// behind a shared pointer, so that a clone (the force loops take one per step) never
/// allocates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// The paper's tilted ellipse.
    Ellipse(Ellipse),
    /// A tilted rectangle (the flat-plate limit).
    Rectangle(Rectangle),
    /// A convex polygon given by its vertices.
    Polygon(Polygon),
}

impl Shape {
    /// The shape's name, as the engine's `obstacle.shape` key spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Ellipse(_) => "ellipse",
            Shape::Rectangle(_) => "rectangle",
            Shape::Polygon(_) => "polygon",
        }
    }

    /// The ellipse, if it is one.
    pub fn as_ellipse(&self) -> Option<&Ellipse> {
        match self {
            Shape::Ellipse(e) => Some(e),
            _ => None,
        }
    }
}

impl Obstacle for Shape {
    fn centre(&self) -> Point {
        match self {
            Shape::Ellipse(s) => s.centre(),
            Shape::Rectangle(s) => s.centre(),
            Shape::Polygon(s) => s.centre(),
        }
    }
    fn circumradius(&self) -> f64 {
        match self {
            Shape::Ellipse(s) => s.circumradius(),
            Shape::Rectangle(s) => s.circumradius(),
            Shape::Polygon(s) => s.circumradius(),
        }
    }
    #[inline]
    fn may_touch(&self, p: Point, r: f64) -> bool {
        match self {
            Shape::Ellipse(s) => s.may_touch(p, r),
            Shape::Rectangle(s) => s.may_touch(p, r),
            Shape::Polygon(s) => s.may_touch(p, r),
        }
    }
    #[inline]
    fn closest_point(&self, p: Point) -> ClosestPoint {
        match self {
            Shape::Ellipse(s) => s.closest_point(p),
            Shape::Rectangle(s) => s.closest_point(p),
            Shape::Polygon(s) => s.closest_point(p),
        }
    }
    fn outline(&self, m: usize) -> Vec<Point> {
        match self {
            Shape::Ellipse(s) => Obstacle::outline(s, m),
            Shape::Rectangle(s) => s.outline(m),
            Shape::Polygon(s) => s.outline(m),
        }
    }
    fn area(&self) -> f64 {
        match self {
            Shape::Ellipse(s) => s.area(),
            Shape::Rectangle(s) => s.area(),
            Shape::Polygon(s) => s.area(),
        }
    }
    #[inline]
    fn radius_of_curvature(&self, q: Point) -> f64 {
        match self {
            Shape::Ellipse(s) => Obstacle::radius_of_curvature(s, q),
            Shape::Rectangle(s) => Obstacle::radius_of_curvature(s, q),
            Shape::Polygon(s) => Obstacle::radius_of_curvature(s, q),
        }
    }
    fn min_radius_of_curvature(&self) -> f64 {
        match self {
            Shape::Ellipse(s) => Obstacle::min_radius_of_curvature(s),
            Shape::Rectangle(s) => Obstacle::min_radius_of_curvature(s),
            Shape::Polygon(s) => Obstacle::min_radius_of_curvature(s),
        }
    }
}
