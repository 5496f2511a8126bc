//! The linear spring–dashpot laws, `contact.law = "hooke"` (LAMMPS `gran/hooke`) and
//! `"hooke_history"` (`gran/hooke/history`), as evaluators ([`crate::Model`]).
//!
//! Both have the normal force `F_n = κ δ − γ_n m_eff v_n` ([`crate::kernel`]), the elastic
//! energy `½ κ δ²` and the restitution of the damped linear oscillator
//! ([`crate::restitution`]). [`Hooke`]'s friction is viscous, `min(γ_t m_eff |v_t|, μ|F_n|)`;
//! [`HookeHistory`]'s is a tangential spring on the contact's elastic displacement `ξ` with
//! the dashpot beside it, capped by Coulomb ([`crate::history`]), and its energy adds
//! `½ κ_t |ξ|²`.
//!
//! Their resolution for a pair of reduced mass `m_eff` hit at speed `v`: contact time
//! `π/√(κ/m_eff)` and largest overlap `v √(m_eff/κ)` (undamped), critical damping
//! `2√(κ m_eff)`, and for the history law the tangential frequency `√(κ_t/m_t)` of a sticking
//! contact.

use crate::kernel::{BodyVelocity, ContactForce, ContactGeometry};
use crate::model::{Model, Pair, Resolution, Restitution, Texts};
use crate::restitution::{self, RestitutionFormula};
use crate::{ContactError, ContactLaw, NormalLaw, TangentialLaw, Vector};
use std::f64::consts::PI;

/// The messages' formulas of both linear laws.
const TEXTS: Texts = Texts {
    dt_reason: "is above a quarter of the grain-grain contact time pi/sqrt(2 kappa/m); contacts would be unresolved",
    critical_reason: "is at or above critical damping 2*sqrt(kappa*m) for grain-obstacle contacts: lower contact.gamma_n or raise contact.kappa",
    impact_overlap: "U√(m/κ)",
    tangential_steps: "π√(m/6κ_t)/Δt; unstable below π/2",
};

/// Restitution of the linear law `p` for `m_eff`.
fn linear_restitution(p: &ContactLaw, m_eff: f64) -> Result<Option<Restitution>, ContactError> {
    let n = &p.normal;
    Ok(Some(Restitution {
        exact: n.restitution(m_eff, RestitutionFormula::Exact)?,
        approx: n.restitution(m_eff, RestitutionFormula::Approx)?,
    }))
}

/// Resolution of the linear law `p`.
fn linear_resolution(p: &ContactLaw, pair: &Pair, speed: f64) -> Resolution {
    let kappa = p.normal.kappa();
    Resolution {
        contact_time: PI / (kappa / pair.m_eff).sqrt(),
        max_overlap: speed * (pair.m_eff / kappa).sqrt(),
        critical_gamma_n: Some(2.0 * (kappa * pair.m_eff).sqrt()),
        tangential_frequency: p.tangential.kappa_t().map(|kt| (pair.inv_m_t * kt).sqrt()),
    }
}

fn linear_gamma_n_for(
    e: f64,
    kappa: f64,
    m_eff: f64,
    clip: bool,
) -> Result<Option<f64>, ContactError> {
    restitution::gamma_n_for(e, kappa, m_eff, RestitutionFormula::Exact, clip).map(Some)
}

/// `contact.law = "hooke"`: the linear spring–dashpot with viscous, Coulomb-capped friction
/// and no per-contact state (LAMMPS `gran/hooke`; [`crate::contact_force`]).
///
/// ```
/// use granlift_contact::{Hooke, Model};
/// let law = Hooke::from_restitution(0.9, 0.5, 5e4, false, 0.1, 1.0).unwrap();
/// let e = law.restitution(0.5).unwrap().unwrap().exact;
/// assert!((e - 0.9).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hooke(ContactLaw);

impl Hooke {
    /// The law from its normal part and the viscous friction's γ_t ≥ 0 and μ ≥ 0.
    pub fn new(normal: NormalLaw, gamma_t: f64, mu: f64) -> Result<Self, ContactError> {
        Self::from_params(ContactLaw {
            normal,
            tangential: TangentialLaw::new(gamma_t, mu)?,
        })
    }

    /// The law whose head-on contacts of reduced mass `m_eff` have the exact restitution `e`
    /// (the inverse of [`Model::restitution`]), with spring κ, clipping, γ_t and μ.
    pub fn from_restitution(
        e: f64,
        m_eff: f64,
        kappa: f64,
        clip: bool,
        gamma_t: f64,
        mu: f64,
    ) -> Result<Self, ContactError> {
        let normal = NormalLaw::from_restitution(e, kappa, m_eff, RestitutionFormula::Exact, clip)?;
        Self::new(normal, gamma_t, mu)
    }
}

impl Model for Hooke {
    const NAME: &'static str = "hooke";
    const KEEPS_HISTORY: bool = false;
    const USES_CURVATURE: bool = false;
    const DAMPING: &'static str = "−γ_n m_eff v_n";
    const TEXTS: Texts = TEXTS;

    fn from_params(params: ContactLaw) -> Result<Self, ContactError> {
        match params.tangential.kappa_t() {
            None => Ok(Self(params)),
            Some(value) => Err(ContactError::Unused {
                name: "kappa_t",
                value,
                law: Self::NAME,
            }),
        }
    }

    fn params(&self) -> &ContactLaw {
        &self.0
    }

    #[inline(always)]
    fn force(
        &self,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        _dt: f64,
        _update: bool,
    ) -> (ContactForce, Vector) {
        (crate::contact_force(&self.0, geom, vel_i, vel_j), shear)
    }

    fn energy(&self, geom: &ContactGeometry, _shear: Vector) -> f64 {
        0.5 * self.0.normal.kappa() * geom.overlap * geom.overlap
    }

    fn restitution(&self, m_eff: f64) -> Result<Option<Restitution>, ContactError> {
        linear_restitution(&self.0, m_eff)
    }

    fn gamma_n_for(
        e: f64,
        kappa: f64,
        m_eff: f64,
        clip: bool,
    ) -> Result<Option<f64>, ContactError> {
        linear_gamma_n_for(e, kappa, m_eff, clip)
    }

    fn resolution(&self, pair: &Pair, speed: f64) -> Resolution {
        linear_resolution(&self.0, pair, speed)
    }
}

/// `contact.law = "hooke_history"`: the linear spring–dashpot with a tangential spring κ_t on
/// each contact's elastic displacement, capped by Coulomb (LAMMPS `gran/hooke/history`;
/// [`crate::contact_force_history`]).
///
/// ```
/// use granlift_contact::{HookeHistory, Model, NormalLaw};
/// let law = HookeHistory::new(NormalLaw::new(5e4, 10.0, false).unwrap(), 0.1, 1.0, 5e4 * 2.0 / 7.0).unwrap();
/// assert_eq!(law.params().tangential.kappa_t(), Some(5e4 * 2.0 / 7.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HookeHistory(ContactLaw);

impl HookeHistory {
    /// The law from its normal part, the tangential dashpot γ_t ≥ 0, μ ≥ 0 and the tangential
    /// spring κ_t > 0.
    pub fn new(
        normal: NormalLaw,
        gamma_t: f64,
        mu: f64,
        kappa_t: f64,
    ) -> Result<Self, ContactError> {
        Self::from_params(ContactLaw {
            normal,
            tangential: TangentialLaw::with_spring(gamma_t, mu, kappa_t)?,
        })
    }
}

impl Model for HookeHistory {
    const NAME: &'static str = "hooke_history";
    const KEEPS_HISTORY: bool = true;
    const USES_CURVATURE: bool = false;
    const DAMPING: &'static str = "−γ_n m_eff v_n";
    const TEXTS: Texts = TEXTS;

    fn from_params(params: ContactLaw) -> Result<Self, ContactError> {
        match params.tangential.kappa_t() {
            Some(_) => Ok(Self(params)),
            None => Err(ContactError::Missing {
                name: "kappa_t",
                law: Self::NAME,
            }),
        }
    }

    fn params(&self) -> &ContactLaw {
        &self.0
    }

    #[inline(always)]
    fn force(
        &self,
        geom: &ContactGeometry,
        vel_i: &BodyVelocity,
        vel_j: &BodyVelocity,
        shear: Vector,
        dt: f64,
        update: bool,
    ) -> (ContactForce, Vector) {
        crate::contact_force_history(&self.0, geom, vel_i, vel_j, shear, dt, update)
    }

    fn energy(&self, geom: &ContactGeometry, shear: Vector) -> f64 {
        let kt = self.0.tangential.kappa_t().unwrap_or(0.0);
        0.5 * self.0.normal.kappa() * geom.overlap * geom.overlap + 0.5 * kt * shear.norm_squared()
    }

    fn restitution(&self, m_eff: f64) -> Result<Option<Restitution>, ContactError> {
        linear_restitution(&self.0, m_eff)
    }

    fn gamma_n_for(
        e: f64,
        kappa: f64,
        m_eff: f64,
        clip: bool,
    ) -> Result<Option<f64>, ContactError> {
        linear_gamma_n_for(e, kappa, m_eff, clip)
    }

    fn resolution(&self, pair: &Pair, speed: f64) -> Resolution {
        linear_resolution(&self.0, pair, speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each law is the kernel it names, bit for bit, and only the history law moves the state.
    #[test]
    fn laws_are_their_kernels() {
        let normal = NormalLaw::new(5e4, 10.0, false).unwrap();
        let hooke = Hooke::new(normal, 0.1, 1.0).unwrap();
        let history = HookeHistory::new(normal, 0.1, 1.0, 5e4 * 2.0 / 7.0).unwrap();
        let g = ContactGeometry::disk_disk(Vector::new(0.6, 0.78), 0.5, 0.5, 0.5, f64::INFINITY)
            .unwrap();
        let vi = BodyVelocity {
            v: Vector::new(-4.0, 3.0),
            omega: 5.0,
        };
        let xi = Vector::new(1e-3, -2e-3);
        let (f, s) = hooke.force(&g, &vi, &BodyVelocity::FIXED, xi, 1e-3, true);
        assert_eq!(
            f,
            crate::contact_force(hooke.params(), &g, &vi, &BodyVelocity::FIXED)
        );
        assert_eq!(s, xi);
        let (f, s) = history.force(&g, &vi, &BodyVelocity::FIXED, xi, 1e-3, true);
        let want = crate::contact_force_history(
            history.params(),
            &g,
            &vi,
            &BodyVelocity::FIXED,
            xi,
            1e-3,
            true,
        );
        assert_eq!((f, s), want);
        assert_ne!(s, xi);
        const { assert!(HookeHistory::KEEPS_HISTORY && !Hooke::KEEPS_HISTORY) };
    }

    /// A law refuses the parameters of the other: a spring for `hooke`, none for the history.
    #[test]
    fn laws_refuse_the_others_parameters() {
        let normal = NormalLaw::new(5e4, 10.0, false).unwrap();
        let spring = ContactLaw {
            normal,
            tangential: TangentialLaw::with_spring(0.1, 1.0, 1e4).unwrap(),
        };
        let viscous = ContactLaw::paper(10.0).unwrap();
        assert!(Hooke::from_params(spring).is_err());
        assert!(HookeHistory::from_params(viscous).is_err());
        assert_eq!(HookeHistory::from_params(spring).unwrap().params(), &spring);
    }

    /// The restitution's constructor and the restitution are inverses, for both clip settings
    /// and both pairs; the elastic force is the derivative of the energy.
    #[test]
    fn restitution_round_trip_and_energy_gradient() {
        for clip in [false, true] {
            for m_eff in [0.5, 1.0] {
                for e in [0.3, 0.6, 0.95, 1.0] {
                    let law = Hooke::from_restitution(e, m_eff, 5e4, clip, 0.1, 1.0).unwrap();
                    let back = law.restitution(m_eff).unwrap().unwrap().exact;
                    assert!((back - e).abs() < 1e-9, "{e} {m_eff} {clip}: {back}");
                    let g = Hooke::gamma_n_for(back, 5e4, m_eff, clip).unwrap().unwrap();
                    assert!((g - law.params().normal.gamma_n()).abs() < 1e-6 * (1.0 + g));
                }
            }
        }
        let law = Hooke::new(NormalLaw::new(5e4, 0.0, false).unwrap(), 0.0, 1.0).unwrap();
        let at = |d: f64| ContactGeometry::disk_disk(Vector::new(1.0 - d, 0.0), 0.5, 0.5, 0.5, 1.0);
        let (d, h) = (0.01, 1e-7);
        let fd = (law.energy(&at(d + h).unwrap(), Vector::zeros())
            - law.energy(&at(d - h).unwrap(), Vector::zeros()))
            / (2.0 * h);
        let f = law.force(
            &at(d).unwrap(),
            &BodyVelocity::FIXED,
            &BodyVelocity::FIXED,
            Vector::zeros(),
            0.0,
            false,
        );
        assert!(
            (fd - f.0.normal).abs() < 1e-5 * f.0.normal,
            "{fd} vs {}",
            f.0.normal
        );
    }
}
