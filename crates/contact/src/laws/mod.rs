//! The laws granlift runs, one module each, and their names: the one place where a
//! `contact.law` name meets its type.
//!
//! [`LawKind`] is the name (`contact.law`), [`Law`] a law with its parameters, both closed
//! sets dispatched by `match`: [`for_kind!`](crate::for_kind) and [`for_law!`](crate::for_law)
//! run a generic body with the law's type, so that the engine's force loops are compiled once
//! per law with no virtual call per contact. A new law is its module here implementing
//! [`Model`], declared and re-exported below, plus one variant and one arm per
//! `match` in this file.
//!
//! - [`hooke`]: [`Hooke`] (`"hooke"`) and [`HookeHistory`] (`"hooke_history"`).
//! - [`hertz_history`]: [`HertzHistory`] (`"hertz_history"`).

pub mod hertz_history;
pub mod hooke;

pub use hertz_history::HertzHistory;
pub use hooke::{Hooke, HookeHistory};

use crate::model::{Model, Pair, Resolution, Restitution, Texts};
use crate::{ContactError, ContactLaw};
use serde::{Deserialize, Serialize};

/// `contact.law`: which contact law the contacts follow (docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// `|F_t| = min(γ_t m_eff |v_t|, μ|F_n|)`, LAMMPS `gran/hooke` (the paper's): [`Hooke`].
    #[default]
    Hooke,
    /// `F_t = −(κ_t ξ + γ_t m_eff v_t)` capped at `μ|F_n|`, with the elastic tangential
    /// displacement `ξ` kept per contact, LAMMPS `gran/hooke/history`: [`HookeHistory`].
    HookeHistory,
    /// The springs and dashpots of `hooke_history` scaled by `√(δ R_eff)`, LAMMPS
    /// `gran/hertz/history`: [`HertzHistory`].
    HertzHistory,
}

/// Runs `$body` with `$m` the type ([`Model`]) of the law kind `$kind`.
#[macro_export]
macro_rules! for_kind {
    ($kind:expr, $m:ident => $body:expr) => {
        match $kind {
            $crate::LawKind::Hooke => {
                type $m = $crate::Hooke;
                $body
            }
            $crate::LawKind::HookeHistory => {
                type $m = $crate::HookeHistory;
                $body
            }
            $crate::LawKind::HertzHistory => {
                type $m = $crate::HertzHistory;
                $body
            }
        }
    };
}

/// Runs `$body` with `$l` the law of `$law` (a [`Law`]) as its own type, by value.
#[macro_export]
macro_rules! for_law {
    ($law:expr, $l:ident => $body:expr) => {
        match $law {
            $crate::Law::Hooke($l) => $body,
            $crate::Law::HookeHistory($l) => $body,
            $crate::Law::HertzHistory($l) => $body,
        }
    };
}

impl LawKind {
    /// Every law, in the order of the docs.
    pub const ALL: [LawKind; 3] = [LawKind::Hooke, LawKind::HookeHistory, LawKind::HertzHistory];

    /// The name used in configuration files ([`Model::NAME`]).
    pub fn name(self) -> &'static str {
        for_kind!(self, M => M::NAME)
    }
    /// The law of this name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
    /// Whether the law keeps a state per contact (the history laws, which have a tangential
    /// spring κ_t).
    pub fn keeps_history(self) -> bool {
        for_kind!(self, M => M::KEEPS_HISTORY)
    }
    /// Whether the force depends on the curvature of the surfaces in contact.
    pub fn uses_curvature(self) -> bool {
        for_kind!(self, M => M::USES_CURVATURE)
    }
    /// The normal damping convention ([`Model::DAMPING`]).
    pub fn damping(self) -> &'static str {
        for_kind!(self, M => M::DAMPING)
    }
    /// The formulas of the law's checks ([`Model::TEXTS`]).
    pub fn texts(self) -> Texts {
        for_kind!(self, M => M::TEXTS)
    }
    /// γ_n for restitution `e` ([`Model::gamma_n_for`]); `Ok(None)` without a closed form.
    pub fn gamma_n_for(
        self,
        e: f64,
        kappa: f64,
        m_eff: f64,
        clip: bool,
    ) -> Result<Option<f64>, ContactError> {
        for_kind!(self, M => M::gamma_n_for(e, kappa, m_eff, clip))
    }
}

/// A contact law with its parameters, one variant per [`LawKind`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "LawFields", try_from = "LawFields")]
pub enum Law {
    /// `"hooke"`.
    Hooke(Hooke),
    /// `"hooke_history"`.
    HookeHistory(HookeHistory),
    /// `"hertz_history"`.
    HertzHistory(HertzHistory),
}

/// The serialised form of a [`Law`]: its kind and parameters.
#[derive(Serialize, Deserialize)]
struct LawFields {
    kind: LawKind,
    law: ContactLaw,
}

impl From<Law> for LawFields {
    fn from(l: Law) -> Self {
        Self {
            kind: l.kind(),
            law: *l.params(),
        }
    }
}

impl TryFrom<LawFields> for Law {
    type Error = ContactError;
    fn try_from(f: LawFields) -> Result<Self, ContactError> {
        Law::new(f.kind, f.law)
    }
}

impl Law {
    /// The law `kind` with parameters `params`; an error when the law cannot use them
    /// ([`Model::from_params`]).
    ///
    /// ```
    /// use granlift_contact::{ContactLaw, Law, LawKind};
    /// let law = Law::new(LawKind::Hooke, ContactLaw::paper(10.0).unwrap()).unwrap();
    /// assert_eq!(law.name(), "hooke");
    /// assert!(Law::new(LawKind::HookeHistory, ContactLaw::paper(10.0).unwrap()).is_err());
    /// ```
    pub fn new(kind: LawKind, params: ContactLaw) -> Result<Self, ContactError> {
        Ok(match kind {
            LawKind::Hooke => Law::Hooke(Hooke::from_params(params)?),
            LawKind::HookeHistory => Law::HookeHistory(HookeHistory::from_params(params)?),
            LawKind::HertzHistory => Law::HertzHistory(HertzHistory::from_params(params)?),
        })
    }
    /// Its kind.
    pub fn kind(&self) -> LawKind {
        match self {
            Law::Hooke(_) => LawKind::Hooke,
            Law::HookeHistory(_) => LawKind::HookeHistory,
            Law::HertzHistory(_) => LawKind::HertzHistory,
        }
    }
    /// Its name in `contact.law`.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
    /// Its parameters.
    pub fn params(&self) -> &ContactLaw {
        for_law!(self, l => l.params())
    }
    /// Whether it keeps a state per contact.
    pub fn keeps_history(&self) -> bool {
        self.kind().keeps_history()
    }
    /// [`Model::restitution`].
    pub fn restitution(&self, m_eff: f64) -> Result<Option<Restitution>, ContactError> {
        for_law!(self, l => l.restitution(m_eff))
    }
    /// [`Model::resolution`].
    pub fn resolution(&self, pair: &Pair, speed: f64) -> Resolution {
        for_law!(self, l => l.resolution(pair, speed))
    }
    /// [`Model::TEXTS`].
    pub fn texts(&self) -> Texts {
        self.kind().texts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names and kinds round-trip, and a law serialises as its kind and parameters.
    #[test]
    fn names_and_serialised_form_round_trip() {
        for k in LawKind::ALL {
            assert_eq!(LawKind::from_name(k.name()), Some(k));
        }
        assert_eq!(LawKind::from_name("hertz"), None);
        let law = Law::new(LawKind::Hooke, ContactLaw::paper(10.0).unwrap()).unwrap();
        let fields = LawFields::from(law);
        assert_eq!(Law::try_from(fields).unwrap(), law);
    }
}
