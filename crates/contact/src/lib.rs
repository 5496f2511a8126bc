//! Contact laws of granlift: the linear spring–dashpot normal force with the Coulomb-capped
//! viscous tangential force (LAMMPS `gran/hooke`) or a tangential spring on each contact's
//! history (`gran/hooke/history`), the Hertzian law with history (`gran/hertz/history`), and
//! the restitution coefficients they imply where a closed form exists (docs/model.md).
//!
//! A law is an evaluator ([`Model`], [`model`]): a type that owns its parameters and gives its
//! force, energy, name, per-contact state, restitution and resolution; [`laws`] holds the
//! laws and names them ([`LawKind`], [`Law`]) for the engine.
//!
//! Everything here is a pure function of immutable inputs: a validated [`ContactLaw`], a
//! [`ContactGeometry`] describing one contact and the two bodies' [`BodyVelocity`]; out comes a
//! [`ContactForce`]. The same code path serves disk–disk, disk–ellipse and disk–wall contacts:
//! a fixed body has infinite mass, so its effective mass `m_eff = m_i m_j/(m_i + m_j)` is the
//! disk's own mass and its velocity is zero.
//!
//! Units (docs/conventions.md): disk diameter `d = 1`, disk mass `m = 1`; κ has units of force per length,
//! γ_n and γ_t of inverse time (the damping is `γ m_eff v`, the convention of LAMMPS
//! `pair gran/hooke`).

pub mod history;
pub mod kernel;
pub mod law;
pub mod laws;
pub mod model;
pub mod restitution;

pub use history::contact_force_history;
pub use kernel::{contact_force, BodyVelocity, ContactForce, ContactGeometry};
pub use law::{ContactLaw, NormalLaw, TangentialLaw};
pub use laws::*;
pub use model::{Model, Pair, Resolution, Restitution, Texts};

/// 2D vector in `f64`.
pub type Vector = nalgebra::Vector2<f64>;

/// Errors from building contact laws or evaluating restitution formulas.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// A parameter is NaN or infinite.
    #[error("contact parameter `{name}` must be finite, got {value}")]
    NotFinite {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be positive is not.
    #[error("contact parameter `{name}` must be > 0, got {value}")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter that must be non-negative is negative.
    #[error("contact parameter `{name}` must be >= 0, got {value}")]
    Negative {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The normal dashpot is critically damped or overdamped: no restitution formula applies.
    #[error(
        "gamma_n = {gamma_n} is at or above the critical damping 2*sqrt(kappa/m_eff) = {critical}"
    )]
    Overdamped {
        /// The normal damping rate.
        gamma_n: f64,
        /// The critical damping rate `2√(κ/m_eff)`.
        critical: f64,
    },
    /// A parameter given to a law that has no use for it.
    #[error("contact parameter `{name}` = {value} does not apply to the `{law}` law")]
    Unused {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// The law's name.
        law: &'static str,
    },
    /// A parameter the law needs is missing.
    #[error("the `{law}` law needs contact parameter `{name}`")]
    Missing {
        /// Parameter name.
        name: &'static str,
        /// The law's name.
        law: &'static str,
    },
    /// A restitution coefficient outside `(0, 1]`, or below what the law can deliver.
    #[error("restitution e = {e} is outside the range ({min}, 1] this contact law can deliver")]
    RestitutionOutOfRange {
        /// The requested restitution.
        e: f64,
        /// The lowest restitution reachable (exclusive).
        min: f64,
    },
}

pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<f64, ContactError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ContactError::NotFinite { name, value })
    }
}

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64, ContactError> {
    check_finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ContactError::NotPositive { name, value })
    }
}

pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<f64, ContactError> {
    check_finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ContactError::Negative { name, value })
    }
}
