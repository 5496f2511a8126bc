//! The scene: what the grains move in and touch — the box and its boundaries, the obstacle,
//! the contact law — fixed for a run and derived from its configuration alone.
//!
//! `Scene` is built by `Scene::new` from a validated [`Config`] (box and boundary flags
//! stay in the configuration's `system` and `flow` sections, which every part reads); a
//! checkpoint does not keep it: a restored one rebuilds it from its configuration. [`boundary`]
//! holds the boundaries as types (what an edge does to a grain that reaches it, its wall
//! force, its minimum image), [`boundaries`] the initial placement (docs/model.md, "Initial
//! state"; the reinsertion of a grain that left is the step's, `crate::stepping`). The scene
//! uses the configuration and the grain's constants (`crate::state::grain`) only.
//!
//! An obstacle shape is a `granlift_geom::Shape` (through the `granlift_geom::Obstacle`
//! trait), built by `Config::obstacle_shape`, the one builder of a shape from a configuration;
//! a new shape is its module in `geom` and its arm in `ObstacleConfig::shape_at`
//! (docs/architecture.md, "Where each kind of change goes").

pub mod boundaries;
pub mod boundary;

use crate::config::Config;
use crate::state::grain::MASS;
use crate::EngineError;
use granlift_contact::Law;
use granlift_geom::Shape;
use serde::{Deserialize, Serialize};

/// The obstacle, the contact law and the tangential guard of a run (module docs). Its fields
/// are private: it is built only by [`Scene::new`], so it always follows from a configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Scene {
    /// The contact law with its parameters.
    law: Law,
    obstacle: Option<Shape>,
    guard: (f64, f64),
}

impl Scene {
    /// The contact law with its parameters (`contact.*`), whose type the force loops are
    /// compiled for (`granlift_contact::for_law!`).
    pub(crate) fn law(&self) -> &Law {
        &self.law
    }
    /// The obstacle, if there is one (`obstacle.*`), centred in the box.
    pub(crate) fn obstacle(&self) -> Option<&Shape> {
        self.obstacle.as_ref()
    }
    /// `m_t/Δt` for grain–grain and grain–fixed contacts (∞ when `contact.tangential_guard`
    /// is off): the cap of the tangential damping that keeps it stable (docs/model.md).
    pub(crate) fn guard(&self) -> (f64, f64) {
        self.guard
    }

    /// The scene of `config` (validated by the caller); an error names the key whose value
    /// the contact law or the obstacle refuses.
    pub(crate) fn new(config: &Config) -> Result<Self, EngineError> {
        let c = &config.contact;
        let law = config.law()?;
        let obstacle = config.obstacle_shape()?;
        let dt = config.run.dt;
        // Tangential effective mass: 1/m_t = Σ (1/m + R²/I) = 3/m per disk.
        let guard = if c.tangential_guard {
            (MASS / 6.0 / dt, MASS / 3.0 / dt)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        Ok(Self {
            law,
            obstacle,
            guard,
        })
    }
}
