//! The tilted ellipse of granlift and every geometric question asked of it.
//!
//! The obstacle is an ellipse with semi-axes `a ≥ b > 0` (major axis `a`), centre `(x_E, y_E)` and
//! tilt `φ`: the angle of the major axis from `+x`, counter-clockwise positive (docs/conventions.md). Its
//! implicit equation in the global frame is the paper's eq. `ellipse_eq_glob_frame`,
//!
//! ```text
//! C₁ X² + C₂ Y² − C₃ X Y = a² b²,   X = x − x_E, Y = y − y_E,
//! C₁ = a² sin²φ + b² cos²φ,  C₂ = a² cos²φ + b² sin²φ,  C₃ = sin 2φ (a² − b²).
//! ```
//!
//! One module per question, as in parry's `query/`:
//! - [`ellipse`]: the shape, its validation and the local ↔ global frame maps;
//! - [`extremal`]: the extremal points A (leftmost), B (rightmost), C (lowest), D (highest) and the
//!   upstream arcs AD and AC;
//! - [`angles`]: the θ–α mapping (paper eq. `theta_alpha_rel`);
//! - [`closest`]: the closest point on the ellipse to any point, with the signed distance and
//!   the outward normal;
//! - [`rectangle`]: the tilted rectangle (the flat-plate limit), with its closest point;
//! - [`polygon`]: a convex polygon given by its vertices, with its closest point;
//! - [`shape`]: the [`Obstacle`] trait, all the engine asks of a shape, and [`Shape`].
//!
//! Functions prefixed `local_` work in the ellipse's own frame (centre at the origin, major axis
//! along `x'`); the unprefixed ones take global coordinates and forward.
//!
//! Angles: α is the polar angle, from `+x`, of the line from the centre to a boundary point;
//! θ is the angle, from `+x`, of the outward normal at that point. Both are in radians.

pub mod angles;
pub mod closest;
pub mod ellipse;
pub mod extremal;
pub mod polygon;
pub mod rectangle;
pub mod shape;

pub use angles::{alpha_of_theta, theta_of_alpha};
pub use closest::ClosestPoint;
pub use ellipse::{Ellipse, GeomError};
pub use extremal::{Arc, ArcLabel, ExtremalPoints};
pub use polygon::{Polygon, PolygonError};
pub use rectangle::Rectangle;
pub use shape::{Obstacle, Shape};

/// 2D point in `f64`, the type of every position in granlift.
pub type Point = nalgebra::Point2<f64>;
/// 2D vector in `f64`.
pub type Vector = nalgebra::Vector2<f64>;
