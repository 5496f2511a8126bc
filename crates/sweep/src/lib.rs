//! Sweeps and ensembles of granlift runs (docs/sweeps.md).
//!
//! A *sweep* is a base run configuration, a set of *axes* (config keys and the values each
//! takes, combined as a product, or varied together in zipped groups) and an *ensemble* of
//! members run at every grid point. This crate turns a sweep file into its list of [`Task`]s —
//! each a complete, validated run ([`granlift_runfile::RunFile`]: the engine's configuration
//! and the output switches) with a stable identity — and reduces
//! the summaries of the runs of one grid point to ensemble statistics ([`ensemble`]).
//!
//! - [`spec`]: the sweep file (TOML or JSON) and its validation.
//! - [`task`]: the task list: order, names, the seed rule ([`task::member_seed`]).
//! - [`shard`]: the deterministic split of the task list into `N` shards.
//! - [`ensemble`]: means and standard errors across runs, pooled ratios, the theory at the
//!   measured area fraction, and averaged tables (fields, profiles).
//!
//! Nothing here reads or writes files, prints or runs a simulation: the `granlift sweep`
//! commands do that with these pieces, and code that embeds granlift can do the same.

pub mod ensemble;
pub mod shard;
pub mod spec;
pub mod task;

pub use ensemble::{PointStats, Quantity};
pub use shard::Shard;
pub use spec::{Axis, Sweep, SweepFile};
pub use task::Task;

/// Errors of sweep files, task lists and ensembles; each names what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep document could not be read (syntax, unknown key, wrong type).
    #[error("invalid sweep: {0}")]
    Parse(String),
    /// A value of the sweep file is out of range or inconsistent.
    #[error("invalid sweep: `{key}`: {reason}")]
    Invalid {
        /// The offending key of the sweep file (e.g. `axes."obstacle.phi"`, `seeds`, `zip`).
        key: String,
        /// Why it is rejected.
        reason: String,
    },
    /// The base configuration, or the configuration of one task, is rejected.
    #[error("invalid sweep: {place}")]
    Config {
        /// Which configuration: `base`, or a task's name with the axis values it sets.
        place: String,
        /// The run file's or the engine's error, which names the config field.
        #[source]
        source: granlift_runfile::RunFileError,
    },
    /// A shard specification is malformed.
    #[error("invalid shard `{0}`: expected I/N with 1 <= I <= N")]
    Shard(String),
    /// The runs given to an ensemble reduction do not belong together.
    #[error("inconsistent ensemble: {0}")]
    Ensemble(String),
    /// The theory could not be evaluated at a grid point.
    #[error("theory at point {point}")]
    Theory {
        /// The grid point's name.
        point: String,
        /// The theory's error.
        #[source]
        source: granlift_theory::TheoryError,
    },
}
