//! The grain: every grain of a run is the same disk, and its constants set the units
//! (docs/conventions.md): diameter d = 1, mass m = 1, moment of inertia of a uniform disk
//! I = m (d/2)²/2 = m d²/8.

/// Grain radius (d = 1).
pub const RADIUS: f64 = 0.5;
/// Grain mass.
pub const MASS: f64 = 1.0;
/// Grain moment of inertia `m d²/8`.
pub const INERTIA: f64 = 0.125;
