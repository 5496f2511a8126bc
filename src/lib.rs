//! granlift: a granular stream of soft frictional disks flowing past a fixed tilted ellipse.
//!
//! This facade re-exports the workspace crates so that downstream code (and the root `tests/` and
//! `benches/`) can depend on one package. The dependencies between them: [`geom`] and
//! [`contact`] depend on no other granlift crate; [`engine`] on both; [`theory`] on [`geom`]
//! only, so that it stays the engine's independent oracle ([`report`] puts it beside a run's
//! measurement, as `summary.json` has it); [`runfile`] (the run file: the engine's
//! configuration and the output switches, TOML/JSON, `--set` overrides) on [`engine`];
//! [`sweep`] (grids, ensembles, their statistics) on [`runfile`], [`engine`] and [`theory`]. Only the `granlift` binary (crate `granlift-cli`)
//! prints, exits or touches files.

pub use granlift_contact as contact;
pub use granlift_engine as engine;
pub use granlift_geom as geom;
pub use granlift_runfile as runfile;
pub use granlift_sweep as sweep;
pub use granlift_theory as theory;

pub mod report;
