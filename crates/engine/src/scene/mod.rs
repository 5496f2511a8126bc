//! The scene: what the grains move in and touch — the box and its boundaries, the obstacle,
//! the contact law — fixed for a run and derived from its configuration alone.
//!
//! `Scene` is built by `Scene::new` from a validated [`Config`] (box and boundary flags
//! stay in the configuration's `system` and `flow` sections, which every part reads); a
//! checkpoint does not keep it: a restored one rebuilds it from its configuration. [`boundaries`]
//! holds what the boundaries do to the state: the initial placement, the periodic wrap and
//! the reinsertion at the inlet (docs/model.md, "Boundaries").
//!
//! An obstacle shape is a `granlift_geom::Shape` (the ellipse or the rectangle, through the
//! `granlift_geom::Obstacle` trait); a new shape is its module in `geom` and its arm in
//! `Scene::new` (docs/architecture.md, "Where each kind of change goes").

pub mod boundaries;

use crate::config::{Config, ContactLawKind, ObstacleShape};
use crate::sim::MASS;
use crate::EngineError;
use granlift_contact::{ContactLaw, NormalLaw, TangentialLaw};
use granlift_geom::{Ellipse, Point, Rectangle, Shape};
use serde::{Deserialize, Serialize};

/// The obstacle, the contact law and the tangential guard of a run (module docs). Its fields
/// are private: it is built only by [`Scene::new`], so it always follows from a configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Scene {
    kind: ContactLawKind,
    law: ContactLaw,
    obstacle: Option<Shape>,
    guard: (f64, f64),
}

impl Scene {
    /// Which law (`contact.law`): names its type for the force loops.
    pub(crate) fn kind(&self) -> ContactLawKind {
        self.kind
    }
    /// The contact law's parameters (`contact.*`).
    pub(crate) fn law(&self) -> &ContactLaw {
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
        let contact = |source| EngineError::Contact {
            field: "contact",
            source,
        };
        let normal = NormalLaw::new(c.kappa, config.gamma_n()?, c.clip).map_err(contact)?;
        let tangential = match c.kappa_t() {
            None => TangentialLaw::new(c.gamma_t, c.mu),
            Some(kt) => TangentialLaw::with_spring(c.gamma_t, c.mu, kt),
        }
        .map_err(contact)?;
        let s = &config.system;
        let obstacle = if config.obstacle.enabled {
            let (o, c) = (&config.obstacle, Point::new(0.5 * s.lx, 0.5 * s.ly));
            Some(match o.shape {
                ObstacleShape::Ellipse => Shape::Ellipse(Ellipse::from_aspect(o.a, o.k, c, o.phi)?),
                ObstacleShape::Rectangle => {
                    Shape::Rectangle(Rectangle::from_aspect(o.a, o.k, c, o.phi)?)
                }
            })
        } else {
            None
        };
        let dt = config.run.dt;
        // Tangential effective mass: 1/m_t = Σ (1/m + R²/I) = 3/m per disk.
        let guard = if c.tangential_guard {
            (MASS / 6.0 / dt, MASS / 3.0 / dt)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        Ok(Self {
            kind: c.law,
            law: ContactLaw { normal, tangential },
            obstacle,
            guard,
        })
    }
}
