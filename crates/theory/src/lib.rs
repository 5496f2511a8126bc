//! Dilute-stream theory of the force on a tilted ellipse (docs/theory.md; the paper's eq. `lift_AD`).
//!
//! Every grain of the incoming stream moves at `(U, 0)`, hits the upstream face once and leaves
//! with normal restitution `e`, frictionlessly. A surface element `ds` with outward normal `n̂`
//! (`n_x < 0`) is hit by `(4ν/πd²) U |n_x| ds` grains per unit time, each transferring momentum
//! `m (1+e) U |n_x| n̂` inward, so the force on the obstacle is
//!
//! ```text
//! F = −(1 + e) ρ U² ∫_front n_x² n̂ ds,     ρ = 4 m ν/(π d²).
//! ```
//!
//! Lift is `F_y` (the paper's `−½ρU²(1+e)∫ sin 2θ cos θ ds`, since `cos²θ sin θ = ½ sin 2θ cos θ`),
//! drag is `F_x`. [`dilute::dilute_force`] evaluates it by adaptive Gauss–Kronrod quadrature
//! ([`quadrature`]) over the eccentric anomaly of the front arc C–A–D; the tests check it
//! against the circle's closed form, the flat-plate limit, symmetries, a second
//! parametrisation (by the normal angle θ) and the paper's own α-form with geom's θ–α mapping.
//!
//! [`beside::theory_beside`] is the one place that decides whether the theory applies to a run
//! (its obstacle shape, its contact law) and evaluates it at the run's measured ν: summary.json,
//! sweeps and the paper reproduction all use it.
//!
//! This crate depends on `granlift-geom` only: it is the engine's independent oracle.

pub mod beside;
pub mod dilute;
pub mod layer;
pub mod quadrature;

pub use beside::{theory_beside, Beside, RunStream, TheoryBeside};
pub use dilute::{dilute_force, dilute_force_on, paper_phis, DiluteForce, Obstacle, Stream};
pub use layer::{
    layer_force, layer_force_on, wall_friction, Layer, LayerConstants, LayerForce,
    RANDOM_CLOSE_PACKING,
};

/// Errors from the theory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    /// The obstacle is not a valid ellipse.
    #[error("invalid obstacle")]
    Geom(#[from] granlift_geom::GeomError),
    /// A parameter of the stream or the obstacle is out of range.
    #[error("parameter `{name}` = {} is out of range ({expected})", number(*value))]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The stream's area fraction is at or above the packing fraction of the layer model's
    /// compressed region ([`LayerConstants::packing`]).
    #[error("parameter `nu` = {} is out of range (below the layer model's packing fraction {}, that of the compressed region in front of the body)", number(*nu), number(*packing))]
    AbovePacking {
        /// The stream's area fraction.
        nu: f64,
        /// The packing fraction of the model's constants.
        packing: f64,
    },
    /// The stream's momentum flux `ρU² = 4 ν m U² / (π d²)` is too large for the forces,
    /// which are of order `ρU² a`, to be finite numbers.
    #[error("the stream's momentum flux 4 ν m U² / (π d²) = {} (from `nu`, `m`, `u`, `d`) is too large for the forces to be finite numbers (at most {})", number(*flux), number(*max))]
    Flux {
        /// The flux.
        flux: f64,
        /// The largest flux accepted.
        max: f64,
    },
}

/// A number for messages: plain, or in exponent form when very large or small.
fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
