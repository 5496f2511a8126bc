//! The tilted ellipse: its parameters, their validation, and the maps between the global frame
//! and the ellipse's local frame (centre at the origin, major axis along `x'`).
//!
//! Local coordinates: `(x', y') = R(−φ) (p − centre)`, with `R(φ)` the counter-clockwise
//! rotation by `φ`. In the local frame the ellipse is `x'²/a² + y'²/b² = 1`.

use crate::{Point, Vector};
use serde::{Deserialize, Serialize};

/// Errors from constructing geometric objects.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeomError {
    /// A parameter is NaN or infinite.
    #[error("ellipse parameter `{name}` must be finite, got {value}")]
    NotFinite {
        /// Name of the parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The minor semi-axis is not positive.
    #[error("ellipse minor semi-axis b must be > 0, got {b}")]
    NonPositiveAxis {
        /// The offending minor semi-axis.
        b: f64,
    },
    /// The semi-axes are in the wrong order.
    #[error("ellipse semi-axes must satisfy a >= b, got a = {a}, b = {b}")]
    AxesOrder {
        /// Major semi-axis as given.
        a: f64,
        /// Minor semi-axis as given.
        b: f64,
    },
}

/// A tilted ellipse: semi-axes `a ≥ b > 0`, centre, tilt `phi` (radians, major axis from `+x`,
/// counter-clockwise positive).
///
/// ```
/// use granlift_geom::{Ellipse, Point};
/// let e = Ellipse::new(10.0, 8.0, Point::new(50.0, 50.0), 0.0).unwrap();
/// assert_eq!(e.k(), 0.8);
/// assert!(Ellipse::new(8.0, 10.0, Point::origin(), 0.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "EllipseFields")]
pub struct Ellipse {
    a: f64,
    b: f64,
    centre: Point,
    phi: f64,
    cos_phi: f64,
    sin_phi: f64,
}

/// The serialised form of [`Ellipse`] (its fields, in order), checked by [`Ellipse::new`] on
/// the way in: a deserialised ellipse is as valid as a constructed one, and its cached
/// `cos φ`, `sin φ` are recomputed from φ rather than trusted.
#[derive(Deserialize)]
struct EllipseFields {
    a: f64,
    b: f64,
    centre: Point,
    phi: f64,
    #[allow(dead_code)]
    cos_phi: f64,
    #[allow(dead_code)]
    sin_phi: f64,
}

impl TryFrom<EllipseFields> for Ellipse {
    type Error = GeomError;
    fn try_from(f: EllipseFields) -> Result<Self, GeomError> {
        Ellipse::new(f.a, f.b, f.centre, f.phi)
    }
}

impl Ellipse {
    /// Builds a validated ellipse.
    pub fn new(a: f64, b: f64, centre: Point, phi: f64) -> Result<Self, GeomError> {
        for (name, value) in [
            ("a", a),
            ("b", b),
            ("centre.x", centre.x),
            ("centre.y", centre.y),
            ("phi", phi),
        ] {
            if !value.is_finite() {
                return Err(GeomError::NotFinite { name, value });
            }
        }
        if b <= 0.0 {
            return Err(GeomError::NonPositiveAxis { b });
        }
        if a < b {
            return Err(GeomError::AxesOrder { a, b });
        }
        let (sin_phi, cos_phi) = phi.sin_cos();
        Ok(Self {
            a,
            b,
            centre,
            phi,
            cos_phi,
            sin_phi,
        })
    }

    /// Builds the ellipse from the major semi-axis `a` and the aspect ratio `k = b/a ∈ (0, 1]`.
    pub fn from_aspect(a: f64, k: f64, centre: Point, phi: f64) -> Result<Self, GeomError> {
        if !k.is_finite() {
            return Err(GeomError::NotFinite {
                name: "k",
                value: k,
            });
        }
        Self::new(a, k * a, centre, phi)
    }

    /// Major semi-axis.
    pub fn a(&self) -> f64 {
        self.a
    }
    /// Minor semi-axis.
    pub fn b(&self) -> f64 {
        self.b
    }
    /// Aspect ratio `k = b/a`.
    pub fn k(&self) -> f64 {
        self.b / self.a
    }
    /// Centre in the global frame.
    pub fn centre(&self) -> Point {
        self.centre
    }
    /// Tilt of the major axis from `+x` (radians, counter-clockwise positive).
    pub fn phi(&self) -> f64 {
        self.phi
    }
    /// Radius of the circumscribed circle (= `a`), the broad phase of contact detection.
    pub fn circumradius(&self) -> f64 {
        self.a
    }

    /// The coefficients `(C₁, C₂, C₃)` of the paper's eq. `ellipse_eq_glob_frame`,
    /// `C₁X² + C₂Y² − C₃XY = a²b²`.
    pub fn global_coefficients(&self) -> (f64, f64, f64) {
        let (a2, b2) = (self.a * self.a, self.b * self.b);
        let (s, c) = (self.sin_phi, self.cos_phi);
        (
            a2 * s * s + b2 * c * c,
            a2 * c * c + b2 * s * s,
            (2.0 * self.phi).sin() * (a2 - b2),
        )
    }

    /// Rotates a global vector into the local frame: `R(−φ) v`.
    #[inline]
    pub fn vector_to_local(&self, v: Vector) -> Vector {
        Vector::new(
            self.cos_phi * v.x + self.sin_phi * v.y,
            -self.sin_phi * v.x + self.cos_phi * v.y,
        )
    }

    /// Rotates a local vector into the global frame: `R(φ) v`.
    #[inline]
    pub fn vector_to_global(&self, v: Vector) -> Vector {
        Vector::new(
            self.cos_phi * v.x - self.sin_phi * v.y,
            self.sin_phi * v.x + self.cos_phi * v.y,
        )
    }

    /// Maps a global point to local coordinates.
    #[inline]
    pub fn point_to_local(&self, p: Point) -> Point {
        Point::from(self.vector_to_local(p - self.centre))
    }

    /// Maps a local point to global coordinates.
    #[inline]
    pub fn point_to_global(&self, q: Point) -> Point {
        self.centre + self.vector_to_global(q.coords)
    }

    /// The local boundary point at eccentric anomaly `t`: `(a cos t, b sin t)`.
    #[inline]
    pub fn local_point_at(&self, t: f64) -> Point {
        Point::new(self.a * t.cos(), self.b * t.sin())
    }

    /// The global boundary point at eccentric anomaly `t`.
    pub fn point_at(&self, t: f64) -> Point {
        self.point_to_global(self.local_point_at(t))
    }

    /// The outward unit normal, global frame, at eccentric anomaly `t`: `R(φ) (b cos t, a sin t) / |·|`.
    pub fn normal_at(&self, t: f64) -> Vector {
        let n = Vector::new(self.b * t.cos(), self.a * t.sin());
        self.vector_to_global(n / n.norm())
    }

    /// The value of the local implicit function `x'²/a² + y'²/b² − 1` at a global point:
    /// negative inside, zero on the boundary, positive outside.
    pub fn implicit(&self, p: Point) -> f64 {
        let q = self.point_to_local(p);
        (q.x / self.a).powi(2) + (q.y / self.b).powi(2) - 1.0
    }

    /// Whether a global point lies strictly inside the ellipse.
    pub fn contains(&self, p: Point) -> bool {
        self.implicit(p) < 0.0
    }
}
