//! The convex polygon obstacle (`obstacle.shape = "polygon"`): vertices given in its own frame,
//! whose origin is its centre (the origin of the polar angle α and of the circumscribed
//! circle; it need not be the centroid, nor even inside), tilted by φ (the frame's x axis
//! from `+x`, counter-clockwise); with the closest point, signed distance and outward normal
//! that the engine's contact needs, as the [`Obstacle`] trait asks.
//!
//! Validation ([`Polygon::new`]): at least 3 finite vertices, non-zero area, strictly convex
//! (every turn to the same side: a collinear or reflex vertex is refused) and winding once;
//! clockwise input is reversed, so that the vertices `v_0 … v_{n−1}` run counter-clockwise.
//! Edge `i` runs from `v_i` to `v_{i+1}` (indices mod n) with outward unit normal
//! `n_i = (e_y, −e_x)/|e|`, `e = v_{i+1} − v_i`.
//!
//! Closest point to a local query point `q`, with `s_i = n_i · (q − v_i)` the signed distance
//! from edge `i`'s line:
//! - inside or on the boundary (`max_i s_i ≤ 0`): the nearest edge is the one of largest
//!   `s_k` (for a convex polygon the disk of radius `−s_k` about `q` lies inside, so the foot
//!   on that line is on the edge); point `q − s_k n_k`, distance `s_k ≤ 0`, normal `n_k`;
//! - outside: the nearest of the points of the edges that face `q` (`s_i > 0`; at least one
//!   edge at the nearest point does): the foot `q − s_i n_i` with normal `n_i` where it falls
//!   inside the edge, else the vertex `v`, with distance `|q − v|` and normal `(q − v)/|q − v|`.
//!
//! The pre-test [`Polygon::may_touch`] is `max_i s_i < r`: a disk within `r` of the polygon is
//! within `r` of every half-plane that contains it. The polygon is flat between its vertices:
//! no radius of curvature (a contact law that needs one takes the flat limit).

use crate::{ClosestPoint, Obstacle, Point, Vector};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Why a list of vertices is not a polygon the engine can run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// How many were given.
        count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("polygon vertex {index} = [{x}, {y}] is not finite")]
    NotFinite {
        /// Index of the vertex as given.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// The centre or the tilt is NaN or infinite.
    #[error("polygon parameter `{name}` must be finite, got {value}")]
    FrameNotFinite {
        /// Name of the parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The vertices enclose no area (all on one line).
    #[error("the polygon has zero area {area} (its vertices are collinear)")]
    ZeroArea {
        /// The shoelace area of the vertices as given.
        area: f64,
    },
    /// A vertex is collinear with its neighbours or turns the other way.
    #[error("polygon vertex {index} = [{x}, {y}] is collinear with its neighbours or reflex: the polygon must be strictly convex")]
    NotConvex {
        /// Index of the vertex as given.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// Every turn is to the same side but the boundary goes round more than once (a star).
    #[error("the polygon's boundary winds {turns} times round its interior: a convex polygon winds once")]
    WindsMoreThanOnce {
        /// The number of turns (total turning angle over 2π).
        turns: f64,
    },
}

impl PolygonError {
    /// The offending value, as a configuration error shows it beside the key.
    pub fn value(&self) -> String {
        match self {
            PolygonError::TooFewVertices { count } => format!("{count} vertices"),
            PolygonError::NotFinite { index, x, y } | PolygonError::NotConvex { index, x, y } => {
                format!("[{x}, {y}] (vertex {index})")
            }
            PolygonError::FrameNotFinite { name, value } => format!("{name} = {value}"),
            PolygonError::ZeroArea { area } => format!("area {area}"),
            PolygonError::WindsMoreThanOnce { turns } => format!("{turns} turns"),
        }
    }

    /// Why the value is refused, as a configuration error gives it.
    pub fn reason(&self) -> &'static str {
        match self {
            PolygonError::TooFewVertices { .. } => "a polygon needs at least 3 vertices",
            PolygonError::NotFinite { .. } => "vertices must be finite",
            PolygonError::FrameNotFinite { .. } => "the polygon's centre and tilt must be finite",
            PolygonError::ZeroArea { .. } => {
                "the vertices enclose no area (they are collinear)"
            }
            PolygonError::NotConvex { .. } => {
                "the vertex is collinear with its neighbours or reflex: the polygon must be strictly convex"
            }
            PolygonError::WindsMoreThanOnce { .. } => {
                "the boundary winds more than once round: a convex polygon winds once"
            }
        }
    }
}

/// What the polygon computes once from its vertices (shared between clones).
#[derive(Debug, PartialEq)]
struct Data {
    /// Counter-clockwise vertices, local frame.
    vertices: Vec<Vector>,
    /// `normals[i]`: outward unit normal of the edge from `vertices[i]` to `vertices[i + 1]`.
    normals: Vec<Vector>,
    phi: f64,
    circumradius: f64,
    area: f64,
}

/// A convex polygon: counter-clockwise vertices in its own frame (module docs), its centre
/// (the frame's origin) and tilt φ. Cloning shares its vertices (no allocation).
///
/// ```
/// use granlift_geom::{Obstacle, Point, Polygon};
/// // A triangle, given clockwise, centred at (10, 10), untilted.
/// let t = Polygon::new(&[[0.0, 2.0], [2.0, -1.0], [-2.0, -1.0]], Point::new(10.0, 10.0), 0.0).unwrap();
/// assert_eq!(t.area(), 6.0);
/// let c = t.closest_point(Point::new(10.0, 7.0));
/// assert_eq!((c.distance, c.point.y, c.normal.y), (2.0, 9.0, -1.0));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PolygonFields", into = "PolygonFields")]
pub struct Polygon {
    centre: Point,
    cos_phi: f64,
    sin_phi: f64,
    data: Arc<Data>,
}

/// The serialised form: re-validated on deserialising.
#[derive(Serialize, Deserialize)]
struct PolygonFields {
    vertices: Vec<[f64; 2]>,
    centre: Point,
    phi: f64,
}

impl TryFrom<PolygonFields> for Polygon {
    type Error = PolygonError;
    fn try_from(f: PolygonFields) -> Result<Self, PolygonError> {
        Polygon::new(&f.vertices, f.centre, f.phi)
    }
}

impl From<Polygon> for PolygonFields {
    fn from(p: Polygon) -> Self {
        PolygonFields {
            vertices: p.data.vertices.iter().map(|v| [v.x, v.y]).collect(),
            centre: p.centre,
            phi: p.data.phi,
        }
    }
}

/// `a × b`, the z component.
fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

impl Polygon {
    /// Builds a validated polygon from its vertices `[x, y]` in its own frame (module docs),
    /// either orientation, its centre (where the frame's origin goes) and its tilt `phi`.
    pub fn new(vertices: &[[f64; 2]], centre: Point, phi: f64) -> Result<Self, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices { count: n });
        }
        for (index, &[x, y]) in vertices.iter().enumerate() {
            if !(x.is_finite() && y.is_finite()) {
                return Err(PolygonError::NotFinite { index, x, y });
            }
        }
        for (name, value) in [("centre.x", centre.x), ("centre.y", centre.y), ("phi", phi)] {
            if !value.is_finite() {
                return Err(PolygonError::FrameNotFinite { name, value });
            }
        }
        let given: Vec<Vector> = vertices.iter().map(|&[x, y]| Vector::new(x, y)).collect();
        // Shoelace: twice the signed area, positive counter-clockwise.
        let twice: f64 = (0..n).map(|i| cross(given[i], given[(i + 1) % n])).sum();
        let scale = given.iter().map(|v| v.norm_squared()).fold(0.0, f64::max);
        if twice.abs() <= 1e-12 * scale {
            return Err(PolygonError::ZeroArea { area: 0.5 * twice });
        }
        let ccw = twice > 0.0;
        // The index, as given, of the vertex at counter-clockwise position j.
        let given_index = |j: usize| if ccw { j } else { n - 1 - j };
        let v: Vec<Vector> = (0..n).map(|j| given[given_index(j)]).collect();
        // Strict convexity: every turn to the left, by more than rounding.
        let mut turning = 0.0;
        for j in 0..n {
            let (a, b) = (v[j] - v[(j + n - 1) % n], v[(j + 1) % n] - v[j]);
            let c = cross(a, b);
            if c <= 1e-12 * a.norm() * b.norm() {
                let [x, y] = vertices[given_index(j)];
                let index = given_index(j);
                return Err(PolygonError::NotConvex { index, x, y });
            }
            turning += c.atan2(a.dot(&b));
        }
        let turns = turning / std::f64::consts::TAU;
        if turns > 1.5 {
            return Err(PolygonError::WindsMoreThanOnce { turns });
        }
        let normals = (0..n)
            .map(|i| {
                let e = v[(i + 1) % n] - v[i];
                Vector::new(e.y, -e.x) / e.norm()
            })
            .collect();
        let circumradius = v.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let (sin_phi, cos_phi) = phi.sin_cos();
        Ok(Self {
            centre,
            cos_phi,
            sin_phi,
            data: Arc::new(Data {
                vertices: v,
                normals,
                phi,
                circumradius,
                area: 0.5 * twice.abs(),
            }),
        })
    }

    /// The vertices in its own frame, counter-clockwise.
    pub fn vertices(&self) -> &[Vector] {
        &self.data.vertices
    }
    /// Centre in the global frame: where the vertices' origin is.
    pub fn centre(&self) -> Point {
        self.centre
    }
    /// Tilt φ of its frame's x axis from `+x`.
    pub fn phi(&self) -> f64 {
        self.data.phi
    }
    /// Radius of the circle about the centre that contains it: `max |v_i|`.
    pub fn circumradius(&self) -> f64 {
        self.data.circumradius
    }
    /// Its area (the shoelace formula).
    pub fn area(&self) -> f64 {
        self.data.area
    }

    /// Rotates a global vector into the local frame: `R(−φ) v`.
    #[inline]
    fn to_local(&self, v: Vector) -> Vector {
        Vector::new(
            self.cos_phi * v.x + self.sin_phi * v.y,
            -self.sin_phi * v.x + self.cos_phi * v.y,
        )
    }
    /// Rotates a local vector into the global frame: `R(φ) v`.
    #[inline]
    fn to_global(&self, v: Vector) -> Vector {
        Vector::new(
            self.cos_phi * v.x - self.sin_phi * v.y,
            self.sin_phi * v.x + self.cos_phi * v.y,
        )
    }

    /// Conservative pre-test in the local frame: `false` only if a disk of radius `r` at
    /// `q` cannot touch the polygon (`max_i s_i ≥ r`, module docs).
    pub fn local_may_touch(&self, q: Point, r: f64) -> bool {
        let d = &*self.data;
        d.vertices
            .iter()
            .zip(&d.normals)
            .all(|(v, n)| n.dot(&(q.coords - v)) < r)
    }

    /// Closest boundary point to the local point `q`, with the signed distance (negative
    /// inside) and the outward unit normal, all in the local frame (module docs).
    pub fn local_closest_point(&self, q: Point) -> ClosestPoint {
        let d = &*self.data;
        let n = d.vertices.len();
        let side = |i: usize| d.normals[i].dot(&(q.coords - d.vertices[i]));
        let (mut k, mut s_max) = (0, f64::NEG_INFINITY);
        for i in 0..n {
            let s = side(i);
            if s > s_max {
                (k, s_max) = (i, s);
            }
        }
        if s_max <= 0.0 {
            return ClosestPoint {
                point: q - d.normals[k] * s_max,
                distance: s_max,
                normal: d.normals[k],
            };
        }
        let mut best = ClosestPoint {
            point: q,
            distance: f64::INFINITY,
            normal: d.normals[k],
        };
        for i in 0..n {
            let s = side(i);
            if s <= 0.0 {
                continue;
            }
            let (a, b) = (d.vertices[i], d.vertices[(i + 1) % n]);
            let e = b - a;
            let t = (q.coords - a).dot(&e) / e.norm_squared();
            let c = if t > 0.0 && t < 1.0 {
                ClosestPoint {
                    point: q - d.normals[i] * s,
                    distance: s,
                    normal: d.normals[i],
                }
            } else {
                let v = if t <= 0.0 { a } else { b };
                let w = q.coords - v;
                let dist = w.norm();
                ClosestPoint {
                    point: Point::from(v),
                    distance: dist,
                    normal: w / dist,
                }
            };
            if c.distance < best.distance {
                best = c;
            }
        }
        best
    }

    /// Conservative pre-test: `false` only if a disk of radius `r` at the global point `p`
    /// cannot touch the polygon.
    #[inline]
    pub fn may_touch(&self, p: Point, r: f64) -> bool {
        self.local_may_touch(Point::from(self.to_local(p - self.centre)), r)
    }

    /// Closest boundary point to the global point `p`, with the signed distance (negative
    /// inside) and the outward unit normal ([`ClosestPoint`]).
    pub fn closest_point(&self, p: Point) -> ClosestPoint {
        let c = self.local_closest_point(Point::from(self.to_local(p - self.centre)));
        ClosestPoint {
            point: self.centre + self.to_global(c.point.coords),
            distance: c.distance,
            normal: self.to_global(c.normal),
        }
    }

    /// About `m` (at least one per edge) points around the boundary for a closed outline,
    /// counter-clockwise from `v_0`: the vertices, and points spaced evenly along each edge,
    /// in proportion to its length.
    pub fn outline(&self, m: usize) -> Vec<Point> {
        let v = &self.data.vertices;
        let n = v.len();
        let per: f64 = (0..n).map(|i| (v[(i + 1) % n] - v[i]).norm()).sum();
        let mut out = Vec::with_capacity(m.max(n) + n);
        for i in 0..n {
            let (c0, c1) = (v[i], v[(i + 1) % n]);
            let k = ((m as f64 * (c1 - c0).norm() / per).round() as usize).max(1);
            for j in 0..k {
                out.push(self.centre + self.to_global(c0 + (c1 - c0) * (j as f64 / k as f64)));
            }
        }
        out
    }
}

impl Obstacle for Polygon {
    fn centre(&self) -> Point {
        Polygon::centre(self)
    }
    fn circumradius(&self) -> f64 {
        Polygon::circumradius(self)
    }
    #[inline]
    fn may_touch(&self, p: Point, r: f64) -> bool {
        Polygon::may_touch(self, p, r)
    }
    #[inline]
    fn closest_point(&self, p: Point) -> ClosestPoint {
        Polygon::closest_point(self, p)
    }
    fn outline(&self, m: usize) -> Vec<Point> {
        Polygon::outline(self, m)
    }
    fn area(&self) -> f64 {
        Polygon::area(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> [[f64; 2]; 4] {
        [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
    }

    #[test]
    fn clockwise_input_is_the_same_polygon() {
        let mut cw = square();
        cw.reverse();
        let (a, b) = (
            Polygon::new(&square(), Point::origin(), 0.3).unwrap(),
            Polygon::new(&cw, Point::origin(), 0.3).unwrap(),
        );
        assert_eq!(a.area(), 4.0);
        assert_eq!(b.area(), 4.0);
        for p in [
            Point::new(3.0, 0.5),
            Point::new(0.2, 0.1),
            Point::new(-2.0, 5.0),
        ] {
            let (ca, cb) = (a.closest_point(p), b.closest_point(p));
            assert!((ca.point - cb.point).norm() < 1e-15 && ca.distance == cb.distance);
        }
    }

    #[test]
    fn bad_vertices_are_refused_by_name() {
        let o = Point::origin();
        assert_eq!(
            Polygon::new(&[[0.0, 0.0], [1.0, 0.0]], o, 0.0),
            Err(PolygonError::TooFewVertices { count: 2 })
        );
        assert!(matches!(
            Polygon::new(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]], o, 0.0),
            Err(PolygonError::NotFinite { index: 1, .. })
        ));
        assert!(matches!(
            Polygon::new(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], o, 0.0),
            Err(PolygonError::ZeroArea { .. })
        ));
        // A collinear vertex (on the bottom edge) and a reflex one (a dart).
        let collinear = [
            [-1.0, -1.0],
            [0.0, -1.0],
            [1.0, -1.0],
            [1.0, 1.0],
            [-1.0, 1.0],
        ];
        assert!(matches!(
            Polygon::new(&collinear, o, 0.0),
            Err(PolygonError::NotConvex { index: 1, .. })
        ));
        let dart = [[0.0, 2.0], [-1.0, -1.0], [0.0, 0.0], [1.0, -1.0]];
        assert!(matches!(
            Polygon::new(&dart, o, 0.0),
            Err(PolygonError::NotConvex { index: 2, .. })
        ));
        // A pentagram turns left at every vertex but winds twice.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let t = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                [t.cos(), t.sin()]
            })
            .collect();
        assert!(matches!(
            Polygon::new(&star, o, 0.0),
            Err(PolygonError::WindsMoreThanOnce { .. })
        ));
    }

    #[test]
    fn vertex_regions_point_away_from_the_vertex() {
        let s = Polygon::new(&square(), Point::new(5.0, 5.0), 0.0).unwrap();
        let c = s.closest_point(Point::new(9.0, 10.0));
        assert_eq!(c.point, Point::new(6.0, 6.0));
        assert_eq!(c.distance, 5.0);
        assert_eq!(c.normal, Vector::new(0.6, 0.8));
        // Inside: the nearest edge's outward normal.
        let c = s.closest_point(Point::new(5.2, 5.9));
        assert!((c.distance + 0.1).abs() < 1e-12 && c.normal == Vector::new(0.0, 1.0));
        assert_eq!(s.outline(8).len(), 8);
    }
}
