//! The contact law as an evaluator: a type that owns its parameters and gives everything the
//! engine asks of a law, so that a force loop is written once and compiled once per law (the
//! pattern of HOOMD-blue's `EvaluatorPair*`, with Rust generics in place of C++ templates).
//!
//! A [`Model`] gives
//! - its name in `contact.law` ([`Model::NAME`]) and its damping convention ([`Model::DAMPING`]);
//! - the force of one contact ([`Model::force`]), normal and tangential, from the
//!   [`ContactGeometry`], the two bodies' [`BodyVelocity`] and the contact's state;
//! - whether a contact keeps a state from step to step ([`Model::KEEPS_HISTORY`], a
//!   compile-time constant, so that a loop for a law without state carries no trace of the
//!   bookkeeping). The state is the elastic tangential displacement `ξ` (a 2-vector) that
//!   LAMMPS' history laws keep; the caller stores it per contact (granlift's engine by grain
//!   identities, through neighbour-list rebuilds, re-sorting, slabs and checkpoints);
//! - whether the force depends on the surfaces' curvature ([`Model::USES_CURVATURE`]): only
//!   then does the caller work out the effective radius [`ContactGeometry::r_eff`] of a
//!   curved fixed body;
//! - the elastic energy stored in a contact ([`Model::energy`]), whose derivative with respect
//!   to the overlap is the elastic normal force;
//! - the normal restitution where a closed form exists ([`Model::restitution`], `None`
//!   otherwise) and its inverse ([`Model::gamma_n_for`]);
//! - what resolving a contact in time takes ([`Model::resolution`]: contact time, largest
//!   overlap, critical damping, tangential frequency of a sticking contact at an impact
//!   speed), and the formulas for the messages of the checks built on it ([`Model::TEXTS`]).
//!
//! The laws: [`crate::Hooke`] (`"hooke"`, LAMMPS `gran/hooke`), [`crate::HookeHistory`]
//! (`"hooke_history"`, `gran/hooke/history`), [`crate::HertzHistory`] (`"hertz_history"`,
//! `gran/hertz/history`). The engine names them in one place,
//! [`crate::laws`].

use crate::kernel::{BodyVelocity, ContactForce, ContactGeometry};
use crate::{ContactError, ContactLaw, Vector};

/// One kind of contact, for the law's closed forms and checks: grain–grain
/// (`m_eff = m/2`, `r_eff = r/2`) or grain–fixed body (`m_eff = m`, `r_eff = r` for a flat one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Reduced mass `m_i m_j/(m_i + m_j)`.
    pub m_eff: f64,
    /// Effective radius `r_i r_j/(r_i + r_j)`, `r` against a flat surface.
    pub r_eff: f64,
    /// Inverse tangential mass `1/m_t = Σ (1/m + R²/I)` of the contact point (6/m for two disks,
    /// 3/m against a fixed body).
    pub inv_m_t: f64,
}

/// The normal restitution of a law for one kind of contact, where it has a closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restitution {
    /// The damped oscillator solved exactly (follows `contact.clip`).
    pub exact: f64,
    /// Silbert et al.'s `exp(−γ_n t_c/2)` with the undamped contact time.
    pub approx: f64,
}

/// What it takes to resolve a head-on contact of one kind at one impact speed (the data of the
/// engine's configuration and sanity checks; [`Model::resolution`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Duration of the undamped head-on contact.
    pub contact_time: f64,
    /// Largest overlap of the undamped head-on contact.
    pub max_overlap: f64,
    /// The damping rate γ_n at and above which the contact is overdamped; `None` for a law
    /// without such a threshold.
    pub critical_gamma_n: Option<f64>,
    /// Angular frequency `ω_t` of a sticking contact's tangential spring (at the largest
    /// overlap, where it depends on it); `None` for a law without tangential spring.
    pub tangential_frequency: Option<f64>,
}

/// The formulas behind [`Resolution`], in the words of the engine's messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Texts {
    /// The reason `run.dt` is refused when above a quarter of the shortest contact time.
    pub dt_reason: &'static str,
    /// The reason `contact.gamma_n` is refused at or above the critical damping.
    pub critical_reason: &'static str,
    /// The largest overlap of an impact at `U` on the obstacle, as a formula.
    pub impact_overlap: &'static str,
    /// The steps per swing of a sticking contact's tangential spring, as a formula.
    pub tangential_steps: &'static str,
}

/// A contact law that owns its parameters (module docs).
pub trait Model: Copy + Send + Sync + PartialEq + std::fmt::Debug + 'static {
    /// Its name in `contact.law`.
    const NAME: &'static str;
    /// Whether the law keeps a state per contact. When false, [`Model::force`] ignores the
    /// state it is given and the caller need not store one.
    const KEEPS_HISTORY: bool;
    /// Whether the force reads [`ContactGeometry::r_eff`]; when false the caller may leave it
    /// at its flat-surface value and need not know the curvature of a fixed body.
    const USES_CURVATURE: bool;
    /// The normal damping convention, as a formula.
    const DAMPING: &'static str;
    /// The formulas of its checks' messages.
    const TEXTS: Texts;

    /// The law with these parameters; an error when it cannot use them (a history law without
    /// a tangential spring, or a spring given to a law without).
    fn from_params(params: ContactLaw) -> Result<Self, ContactError>;
    /// Its parameters.
    fn params(&self) -> &ContactLaw;

    /// The force of one contact (on body `i`, as [`crate::contact_force`]) and the contact's
    /// state after this evaluation, given the one before (`shear`, of `i` relative to `j`; zero
    /// for a new contact). `update`: this evaluation is a time step of length `dt` (a setup
    /// evaluation reads the state without advancing it).
    fn force(
        &self,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        dt: f64,
        update: bool,
    ) -> (ContactForce, Vector);

    /// The elastic energy of a contact of geometry `geom` whose state is `shear`: the normal
    /// spring's, whose derivative in the overlap is the elastic normal force, plus the
    /// tangential spring's.
    fn energy(&self, geom: &ContactGeometry, shear: Vector) -> f64;

    /// The normal restitution of a head-on contact of reduced mass `m_eff`; `Ok(None)` for a
    /// law without a closed form; an error when the contact is overdamped.
    fn restitution(&self, m_eff: f64) -> Result<Option<Restitution>, ContactError>;

    /// The damping rate γ_n that gives restitution `e` (exact formula) for `m_eff` with the
    /// spring `kappa` and clipping `clip`: the inverse of [`Model::restitution`]; `Ok(None)` for
    /// a law without a closed form.
    fn gamma_n_for(e: f64, kappa: f64, m_eff: f64, clip: bool)
        -> Result<Option<f64>, ContactError>;

    /// What a head-on contact of kind `pair` at impact speed `speed` takes to resolve.
    fn resolution(&self, pair: &Pair, speed: f64) -> Resolution;
}
