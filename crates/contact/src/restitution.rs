//! Normal restitution of the linear spring–dashpot, and its inverse.
//!
//! During a head-on contact the overlap obeys `δ̈ + γ_n δ̇ + ω₀² δ = 0`, `ω₀² = κ/m_eff`
//! (the damping force is `γ_n m_eff v_n`). With `β = γ_n/2` and the damped frequency
//! `ω = √(ω₀² − β²)`, the overlap is `δ(t) = (v₀/ω) e^{−βt} sin ωt`.
//!
//! - **Exact, unclipped** (the force may turn attractive; contact ends when `δ = 0`, at
//!   `t_c = π/ω`): `e = exp(−β π/ω) = exp(−γ_n π / (2ω))`.
//! - **Exact, clipped** (the force `κδ + γ_n m_eff δ̇` is clipped at zero; the grains separate when
//!   it vanishes, at `ωt* = π − atan2(2βω, ω₀² − 2β²)`, then fly apart freely):
//!   `e = e^{−βt*} (−cos ωt* + (β/ω) sin ωt*)` (Schwager & Pöschel, PRE 75, 051304, 2007).
//! - **Approximate** (Silbert et al., PRE 64, 051302, 2001, the paper's value): the undamped
//!   contact time `t_c = π/ω₀` in `e = exp(−γ_n t_c/2)`. It ignores clipping.
//!
//! With κ = 50000 and a disk–disk pair (`m_eff = m/2 = 1/2`): γ_n = 10 gives 0.95154 (exact)
//! and 0.95154 (approx.; the paper quotes 0.952), γ_n = 100 gives 0.6047 (exact) and 0.6085
//! (approx.; the paper's 0.608). Against the fixed obstacle or a wall `m_eff = m = 1`, and the
//! same γ_n gives a lower restitution: 0.9321 and 0.4864 (exact, unclipped), 0.5394 clipped for
//! γ_n = 100. The theory's comparisons with the simulation must use the grain–obstacle value.

use crate::{check_finite, check_non_negative, check_positive, ContactError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which restitution formula to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestitutionFormula {
    /// The damped oscillator solved exactly (follows the clipping option).
    Exact,
    /// Silbert et al.'s `exp(−γ_n t_c/2)` with the undamped contact time (no clipping).
    Approx,
}

/// `(ω₀, β, ω)` for a valid underdamped contact.
fn frequencies(kappa: f64, gamma_n: f64, m_eff: f64) -> Result<(f64, f64, f64), ContactError> {
    check_positive("kappa", kappa)?;
    check_non_negative("gamma_n", gamma_n)?;
    check_positive("m_eff", m_eff)?;
    let w0 = (kappa / m_eff).sqrt();
    let beta = 0.5 * gamma_n;
    if beta >= w0 {
        return Err(ContactError::Overdamped {
            gamma_n,
            critical: 2.0 * w0,
        });
    }
    Ok((w0, beta, ((w0 - beta) * (w0 + beta)).sqrt()))
}

/// The normal restitution coefficient (see the module doc for each formula).
///
/// ```
/// use granlift_contact::restitution::{restitution, RestitutionFormula::*};
/// let e = restitution(5e4, 100.0, 0.5, Exact, false).unwrap();
/// assert!((e - 0.6047).abs() < 1e-4);
/// let e = restitution(5e4, 100.0, 0.5, Approx, false).unwrap();
/// assert!((e - 0.6085).abs() < 1e-4);
/// ```
pub fn restitution(
    kappa: f64,
    gamma_n: f64,
    m_eff: f64,
    formula: RestitutionFormula,
    clip: bool,
) -> Result<f64, ContactError> {
    let (w0, beta, w) = frequencies(kappa, gamma_n, m_eff)?;
    Ok(match formula {
        RestitutionFormula::Approx => (-beta * PI / w0).exp(),
        RestitutionFormula::Exact if !clip => (-beta * PI / w).exp(),
        RestitutionFormula::Exact => {
            let wt = PI - (2.0 * beta * w).atan2(w0 * w0 - 2.0 * beta * beta);
            (-beta * wt / w).exp() * (-wt.cos() + beta / w * wt.sin())
        }
    })
}

/// Duration of a head-on contact: `π/ω` (exact, unclipped), `t*` (exact, clipped) or `π/ω₀`
/// (approx.).
pub fn contact_time(
    kappa: f64,
    gamma_n: f64,
    m_eff: f64,
    formula: RestitutionFormula,
    clip: bool,
) -> Result<f64, ContactError> {
    let (w0, beta, w) = frequencies(kappa, gamma_n, m_eff)?;
    Ok(match formula {
        RestitutionFormula::Approx => PI / w0,
        RestitutionFormula::Exact if !clip => PI / w,
        RestitutionFormula::Exact => (PI - (2.0 * beta * w).atan2(w0 * w0 - 2.0 * beta * beta)) / w,
    })
}

/// The damping rate γ_n that gives restitution `e ∈ (0, 1]`: the inverse of [`restitution`].
///
/// Closed forms for the approximate (`γ_n = 2ω₀ L/π`) and unclipped exact
/// (`γ_n = 2ω₀ L/√(π² + L²)`) formulas, `L = −ln e`; bisection for the clipped exact one, whose
/// restitution decreases monotonically with γ_n down to its value at critical damping.
pub fn gamma_n_for(
    e: f64,
    kappa: f64,
    m_eff: f64,
    formula: RestitutionFormula,
    clip: bool,
) -> Result<f64, ContactError> {
    check_finite("e", e)?;
    check_positive("kappa", kappa)?;
    check_positive("m_eff", m_eff)?;
    if !(e > 0.0 && e <= 1.0) {
        return Err(ContactError::RestitutionOutOfRange { e, min: 0.0 });
    }
    let w0 = (kappa / m_eff).sqrt();
    let l = -e.ln();
    match formula {
        RestitutionFormula::Approx => Ok(2.0 * w0 * l / PI),
        RestitutionFormula::Exact if !clip => Ok(2.0 * w0 * l / (PI * PI + l * l).sqrt()),
        RestitutionFormula::Exact => {
            let crit = 2.0 * w0;
            let at = |g: f64| restitution(kappa, g, m_eff, RestitutionFormula::Exact, true);
            let min = at(crit * (1.0 - 1e-12))?;
            if e <= min {
                return Err(ContactError::RestitutionOutOfRange { e, min });
            }
            let (mut lo, mut hi) = (0.0, crit * (1.0 - 1e-12));
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid == lo || mid == hi {
                    break;
                }
                if at(mid)? > e {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            Ok(0.5 * (lo + hi))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::RestitutionFormula::*;
    use super::*;

    #[test]
    fn paper_values() {
        let r = |g, m, f, c| restitution(5e4, g, m, f, c).unwrap();
        // The paper quotes three digits (0.952, 0.608); the formula gives 0.95154 and 0.60852.
        assert!((r(10.0, 0.5, Approx, false) - 0.952).abs() < 1e-3);
        assert!((r(10.0, 0.5, Approx, false) - 0.951_54).abs() < 1e-5);
        assert!((r(10.0, 0.5, Exact, false) - 0.9515).abs() < 5e-5);
        assert!((r(100.0, 0.5, Approx, false) - 0.608).abs() < 1e-3);
        assert!((r(100.0, 0.5, Approx, false) - 0.608_52).abs() < 1e-5);
        assert!((r(100.0, 0.5, Exact, false) - 0.6047).abs() < 5e-5);
        // Against a fixed body (docs/model.md: about 0.486 unclipped, 0.539 clipped).
        assert!((r(100.0, 1.0, Exact, false) - 0.486).abs() < 5e-4);
        assert!((r(100.0, 1.0, Exact, true) - 0.539).abs() < 5e-4);
    }

    #[test]
    fn inverses_round_trip() {
        for &m in &[0.5, 1.0] {
            for &g in &[0.0, 1.0, 10.0, 100.0, 300.0] {
                for (f, c) in [(Exact, false), (Exact, true), (Approx, false)] {
                    let e = restitution(5e4, g, m, f, c).unwrap();
                    let back = gamma_n_for(e, 5e4, m, f, c).unwrap();
                    assert!(
                        (back - g).abs() < 1e-9 * (1.0 + g),
                        "{g} {m} {f:?} {c}: {back}"
                    );
                }
            }
        }
    }

    /// Clipping removes the attractive tail, so it can only raise the restitution.
    #[test]
    fn clipping_raises_restitution() {
        for &g in &[1.0, 10.0, 100.0, 400.0] {
            let u = restitution(5e4, g, 1.0, Exact, false).unwrap();
            let c = restitution(5e4, g, 1.0, Exact, true).unwrap();
            assert!(c > u, "{g}: {c} <= {u}");
        }
    }

    #[test]
    fn errors() {
        assert!(matches!(
            restitution(5e4, 1e4, 1.0, Exact, false),
            Err(ContactError::Overdamped { .. })
        ));
        assert!(matches!(
            gamma_n_for(1.5, 5e4, 1.0, Exact, false),
            Err(ContactError::RestitutionOutOfRange { .. })
        ));
        assert!(matches!(
            gamma_n_for(0.01, 5e4, 1.0, Exact, true),
            Err(ContactError::RestitutionOutOfRange { .. })
        ));
    }
}
