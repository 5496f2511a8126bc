//! granlift: a granular stream of soft frictional disks flowing past a fixed tilted ellipse.
//!
//! This facade re-exports the workspace crates so that downstream code (and the root `tests/` and
//! `benches/`) can depend on one package. Layering, lowest first:
//! [`geom`] ← [`contact`] ← [`engine`]; [`theory`] depends on [`geom`] only and is the engine's
//! independent oracle. Only the `granlift` binary (crate `granlift-cli`) prints or exits.

pub use granlift_contact as contact;
pub use granlift_engine as engine;
pub use granlift_geom as geom;
pub use granlift_theory as theory;
