//! The contact law as a type: what differs between the laws granlift offers, behind one trait,
//! so that a force loop is written once and compiled once per law.
//!
//! Every law shares the normal spring–dashpot and the contact geometry ([`crate::kernel`]);
//! they differ in the tangential force and in whether a contact carries a state from step to
//! step. A [`Model`] says both: [`Model::KEEPS_HISTORY`] (a compile-time constant, so that a
//! loop for a law without state carries no trace of the bookkeeping) and [`Model::force`],
//! which takes the contact's state before the step and returns it after. The state is the
//! elastic tangential displacement `ξ` (a 2-vector), the one that LAMMPS' history laws keep;
//! the caller stores it per contact (granlift's engine by grain identities, through
//! neighbour-list rebuilds, re-sorting, slabs and checkpoints).
//!
//! - [`Viscous`]: `contact.law = "hooke"`, LAMMPS `gran/hooke` ([`crate::contact_force`]).
//! - [`SpringHistory`]: `contact.law = "hooke_history"`, LAMMPS `gran/hooke/history`
//!   ([`crate::contact_force_history`]).
//!
//! A new law is a module beside these with its type implementing [`Model`]; the engine
//! registers it in one place (its `contact.law` name and the arm that names the type).

use crate::kernel::{BodyVelocity, ContactForce, ContactGeometry};
use crate::{ContactLaw, Vector};

/// A contact law's tangential part and per-contact state (module docs).
pub trait Model: Copy + Send + Sync + 'static {
    /// Whether the law keeps a state per contact. When false, [`Model::force`] ignores the
    /// state it is given and the caller need not store one.
    const KEEPS_HISTORY: bool;

    /// The force of one contact (on body `i`, as [`crate::contact_force`]) and the contact's
    /// state after this evaluation, given the one before (`shear`, of `i` relative to `j`; zero
    /// for a new contact). `update`: this evaluation is a time step of length `dt` (a setup
    /// evaluation reads the state without advancing it).
    fn force(
        law: &ContactLaw,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        dt: f64,
        update: bool,
    ) -> (ContactForce, Vector);
}

/// The viscous, Coulomb-capped tangential law without state (LAMMPS `gran/hooke`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Viscous;

impl Model for Viscous {
    const KEEPS_HISTORY: bool = false;

    #[inline(always)]
    fn force(
        law: &ContactLaw,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        _dt: f64,
        _update: bool,
    ) -> (ContactForce, Vector) {
        (crate::contact_force(law, geom, vel_i, vel_j), shear)
    }
}

/// The tangential spring on the elastic displacement, capped by Coulomb (LAMMPS
/// `gran/hooke/history`). A law without a tangential spring falls back to [`Viscous`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SpringHistory;

impl Model for SpringHistory {
    const KEEPS_HISTORY: bool = true;

    #[inline(always)]
    fn force(
        law: &ContactLaw,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        dt: f64,
        update: bool,
    ) -> (ContactForce, Vector) {
        crate::contact_force_history(law, geom, vel_i, vel_j, shear, dt, update)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NormalLaw, TangentialLaw};

    /// Each model is the kernel it names, bit for bit, and only the history model moves the
    /// state.
    #[test]
    fn models_are_their_kernels() {
        let law = ContactLaw {
            normal: NormalLaw::new(5e4, 10.0, false).unwrap(),
            tangential: TangentialLaw::with_spring(0.1, 1.0, 5e4 * 2.0 / 7.0).unwrap(),
        };
        let g = ContactGeometry::disk_disk(Vector::new(0.6, 0.78), 0.5, 0.5, 0.5, f64::INFINITY)
            .unwrap();
        let vi = BodyVelocity {
            v: Vector::new(-4.0, 3.0),
            omega: 5.0,
        };
        let xi = Vector::new(1e-3, -2e-3);
        let (f, s) = Viscous::force(&law, &g, &vi, &BodyVelocity::FIXED, xi, 1e-3, true);
        assert_eq!(f, crate::contact_force(&law, &g, &vi, &BodyVelocity::FIXED));
        assert_eq!(s, xi);
        let (f, s) = SpringHistory::force(&law, &g, &vi, &BodyVelocity::FIXED, xi, 1e-3, true);
        let want =
            crate::contact_force_history(&law, &g, &vi, &BodyVelocity::FIXED, xi, 1e-3, true);
        assert_eq!((f, s), want);
        assert_ne!(s, xi);
        const { assert!(SpringHistory::KEEPS_HISTORY && !Viscous::KEEPS_HISTORY) };
    }
}
