//! The contact-law parameters, validated once, with named constructors from physical inputs.
//!
//! Normal law (docs/model.md): `F_n = κ δ − γ_n m_eff v_n`, optionally clipped at zero so that a
//! separating contact never attracts. Tangential law: `|F_t| = min(γ_t m_eff |v_t|, μ |F_n|)`
//! opposing the sliding velocity. With a tangential spring `κ_t` ([`TangentialLaw::with_spring`],
//! LAMMPS `gran/hooke/history`) the tangential force is `−(κ_t ξ + γ_t m_eff v_t)`, capped at
//! `μ |F_n|`, where `ξ` is the contact's elastic tangential displacement ([`crate::history`]).

use crate::restitution::{self, RestitutionFormula};
use crate::{check_non_negative, check_positive, ContactError};
use serde::{Deserialize, Serialize};

/// Spring–dashpot normal law with the damping convention `−γ_n m_eff v_n`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NormalFields")]
pub struct NormalLaw {
    kappa: f64,
    gamma_n: f64,
    clip: bool,
}

/// The serialised form of [`NormalLaw`], checked by [`NormalLaw::new`] on the way in.
#[derive(Deserialize)]
struct NormalFields {
    kappa: f64,
    gamma_n: f64,
    clip: bool,
}

impl TryFrom<NormalFields> for NormalLaw {
    type Error = ContactError;
    fn try_from(f: NormalFields) -> Result<Self, ContactError> {
        NormalLaw::new(f.kappa, f.gamma_n, f.clip)
    }
}

impl NormalLaw {
    /// Builds the law from the spring constant κ > 0, the damping rate γ_n ≥ 0 and whether the
    /// total normal force is clipped at zero (off in LAMMPS `gran/hooke` and by default here).
    pub fn new(kappa: f64, gamma_n: f64, clip: bool) -> Result<Self, ContactError> {
        Ok(Self {
            kappa: check_positive("kappa", kappa)?,
            gamma_n: check_non_negative("gamma_n", gamma_n)?,
            clip,
        })
    }

    /// Builds the law that gives normal restitution `e` for a pair of effective mass `m_eff`,
    /// by the chosen formula (the inverse of [`NormalLaw::restitution`]).
    ///
    /// ```
    /// use granlift_contact::{NormalLaw, restitution::RestitutionFormula};
    /// let law = NormalLaw::from_restitution(0.9, 5e4, 0.5, RestitutionFormula::Exact, false).unwrap();
    /// assert!((law.restitution(0.5, RestitutionFormula::Exact).unwrap() - 0.9).abs() < 1e-12);
    /// ```
    pub fn from_restitution(
        e: f64,
        kappa: f64,
        m_eff: f64,
        formula: RestitutionFormula,
        clip: bool,
    ) -> Result<Self, ContactError> {
        let g = restitution::gamma_n_for(e, kappa, m_eff, formula, clip)?;
        Self::new(kappa, g, clip)
    }

    /// Spring constant κ.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
    /// Damping rate γ_n.
    pub fn gamma_n(&self) -> f64 {
        self.gamma_n
    }
    /// Whether the normal force is clipped at zero.
    pub fn clip(&self) -> bool {
        self.clip
    }

    /// The normal restitution of this law for a pair of effective mass `m_eff`.
    pub fn restitution(
        &self,
        m_eff: f64,
        formula: RestitutionFormula,
    ) -> Result<f64, ContactError> {
        restitution::restitution(self.kappa, self.gamma_n, m_eff, formula, self.clip)
    }
}

/// Coulomb-capped tangential law: viscous (`gran/hooke`), or a spring and dashpot with the
/// elastic displacement kept per contact (`gran/hooke/history`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TangentialFields")]
pub struct TangentialLaw {
    gamma_t: f64,
    mu: f64,
    kappa_t: Option<f64>,
}

/// The serialised form of [`TangentialLaw`], checked by [`TangentialLaw::new`] on the way in.
#[derive(Deserialize)]
struct TangentialFields {
    gamma_t: f64,
    mu: f64,
    #[serde(default)]
    kappa_t: Option<f64>,
}

impl TryFrom<TangentialFields> for TangentialLaw {
    type Error = ContactError;
    fn try_from(f: TangentialFields) -> Result<Self, ContactError> {
        match f.kappa_t {
            None => TangentialLaw::new(f.gamma_t, f.mu),
            Some(k) => TangentialLaw::with_spring(f.gamma_t, f.mu, k),
        }
    }
}

impl TangentialLaw {
    /// Builds the viscous law from the sliding damping rate γ_t ≥ 0 and the friction
    /// coefficient μ ≥ 0.
    pub fn new(gamma_t: f64, mu: f64) -> Result<Self, ContactError> {
        Ok(Self {
            gamma_t: check_non_negative("gamma_t", gamma_t)?,
            mu: check_non_negative("mu", mu)?,
            kappa_t: None,
        })
    }

    /// Builds the history law of LAMMPS `gran/hooke/history`: a tangential spring
    /// `kappa_t > 0` on the contact's elastic displacement, the dashpot γ_t ≥ 0 beside it, both
    /// capped at μ|F_n| (μ ≥ 0). Evaluated by [`crate::history::contact_force_history`].
    ///
    /// ```
    /// use granlift_contact::TangentialLaw;
    /// let t = TangentialLaw::with_spring(0.1, 1.0, 2.0 * 50_000.0 / 7.0).unwrap();
    /// assert!(t.kappa_t().is_some());
    /// assert!(TangentialLaw::with_spring(0.1, 1.0, 0.0).is_err());
    /// ```
    pub fn with_spring(gamma_t: f64, mu: f64, kappa_t: f64) -> Result<Self, ContactError> {
        Ok(Self {
            kappa_t: Some(check_positive("kappa_t", kappa_t)?),
            ..Self::new(gamma_t, mu)?
        })
    }

    /// The tangential spring constant κ_t of the history law; `None` for the viscous law.
    pub fn kappa_t(&self) -> Option<f64> {
        self.kappa_t
    }
    /// Sliding damping rate γ_t.
    pub fn gamma_t(&self) -> f64 {
        self.gamma_t
    }
    /// Coulomb friction coefficient μ.
    pub fn mu(&self) -> f64 {
        self.mu
    }
}

/// A complete contact law: normal and tangential parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// The normal part.
    pub normal: NormalLaw,
    /// The tangential part.
    pub tangential: TangentialLaw,
}

impl ContactLaw {
    /// The paper's law: κ = 50000, γ_t = 0.1, μ = 1, unclipped, with the given γ_n.
    pub fn paper(gamma_n: f64) -> Result<Self, ContactError> {
        Ok(Self {
            normal: NormalLaw::new(50_000.0, gamma_n, false)?,
            tangential: TangentialLaw::new(0.1, 1.0)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_parameters() {
        assert!(matches!(
            NormalLaw::new(-1.0, 1.0, false),
            Err(ContactError::NotPositive { name: "kappa", .. })
        ));
        assert!(matches!(
            NormalLaw::new(1.0, f64::NAN, false),
            Err(ContactError::NotFinite {
                name: "gamma_n",
                ..
            })
        ));
        assert!(matches!(
            TangentialLaw::new(0.1, -1.0),
            Err(ContactError::Negative { name: "mu", .. })
        ));
    }
}
