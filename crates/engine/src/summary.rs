//! The reduced results of a run, as written to `summary.json`.
//!
//! Forces are on the obstacle with the signs of docs/conventions.md (lift +y, drag +x), as time
//! averages over every measured step (a last, incomplete block included, as in the arcs,
//! profiles and fields) with the correlation-corrected standard errors of the complete
//! blocks ([`crate::measure::stats`]); `null` without a measured step. The dilute-stream theory beside
//! the measurement (`summary.json`'s `theory` block) is not the engine's business: the facade
//! (`granlift::report`) evaluates it from this summary, so that the theory stays the engine's
//! independent oracle.

use crate::config::Config;
use crate::measure::stats::{estimate_with_mean, Estimate};
use crate::measure::Measurements;
use crate::measure::{ArcSums, Diagnostics};
use crate::scene::Scene;
use crate::state::grain::MASS;
use crate::state::State;
use crate::EngineError;
use serde::{Deserialize, Serialize};

/// Restitution of one kind of contact; `exact` and `approx` are `None` (`null`) for a law
/// without a closed-form restitution ([`granlift_contact::Model::restitution`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairRestitution {
    /// Reduced mass of the pair.
    pub m_eff: f64,
    /// Exact damped-oscillator value (follows `contact.clip`).
    pub exact: Option<f64>,
    /// Silbert et al.'s approximation `exp(−γ_n t_c/2)`, undamped `t_c`.
    pub approx: Option<f64>,
}

/// Restitution coefficients of the contact law in force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RestitutionReport {
    /// Whether the normal force is clipped at zero.
    pub clip: bool,
    /// The damping rate in force.
    pub gamma_n: f64,
    /// Grain–grain (`m_eff = m/2`).
    pub grain_grain: PairRestitution,
    /// Grain–obstacle and grain–wall (`m_eff = m`).
    pub grain_obstacle: PairRestitution,
}

/// Statistics of one arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArcReport {
    /// Contact-steps on the arc.
    pub contacts: u64,
    /// Mean vx of the contacting grains.
    pub mean_vx: Option<f64>,
    /// Mean vy of the contacting grains.
    pub mean_vy: Option<f64>,
    /// Time-averaged lift contributed by the arc.
    pub lift: f64,
    /// Time-averaged drag contributed by the arc.
    pub drag: f64,
}

/// AD/AC ratios (`null` where AC's value is zero).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArcRatios {
    /// Contact counts.
    pub contacts: Option<f64>,
    /// Mean vx.
    pub mean_vx: Option<f64>,
    /// Mean vy.
    pub mean_vy: Option<f64>,
}

/// Arc statistics AD and AC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct Arcs {
    /// Arc AD.
    pub AD: ArcReport,
    /// Arc AC.
    pub AC: ArcReport,
    /// AD/AC.
    pub ratio_AD_AC: ArcRatios,
}

/// Speed of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Perf {
    /// Grains × steps.
    pub particle_steps: u64,
    /// Wall time spent stepping.
    pub wall_seconds: f64,
    /// `wall_seconds / particle_steps`, in ns.
    pub ns_per_particle_step: f64,
    /// Under the ballistic scheme (`run.ballistic`), the mean fraction of grains stepped per
    /// step over the run; `None` when every grain was stepped.
    #[serde(default)]
    pub active_fraction: Option<f64>,
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Lift (force on the obstacle along +y).
    pub lift: Estimate,
    /// Drag (along +x).
    pub drag: Estimate,
    /// Normal-force part of the lift.
    pub lift_normal: Estimate,
    /// Friction part of the lift.
    pub lift_tangential: Estimate,
    /// Normal-force part of the drag.
    pub drag_normal: Estimate,
    /// Friction part of the drag.
    pub drag_tangential: Estimate,
    /// Area fraction of the incoming stream (vx > 0, 0.1 L_X ≤ x ≤ 0.3 L_X); `None` before
    /// the first sample.
    pub upstream_area_fraction: Option<f64>,
    /// Restitution of the contact law.
    pub restitution: RestitutionReport,
    /// Arc statistics.
    pub arcs: Arcs,
    /// Fraction of grain–obstacle contact-steps at the Coulomb limit.
    pub coulomb_fraction: Option<f64>,
    /// Fraction of grain–obstacle contacts (each counted once, from its first step to its
    /// last) that were at the Coulomb limit on at least one step: the paper's measure.
    #[serde(default)]
    pub coulomb_fraction_contacts: Option<f64>,
    /// Grain–obstacle contacts begun while measuring.
    #[serde(default)]
    pub obstacle_contact_events: u64,
    /// Of those, the ones at the Coulomb limit on at least one step.
    #[serde(default)]
    pub sliding_contact_events: u64,
    /// Diagnostics.
    pub diagnostics: Diagnostics,
    /// Speed.
    pub perf: Perf,
    /// Total steps taken.
    pub steps: u64,
    /// Steps measured.
    pub measured_steps: u64,
    /// Whether the run was stopped before `run.measure_steps` measured steps (e.g. by Ctrl-C);
    /// the figures then come from `measured_steps` steps only.
    #[serde(default)]
    pub interrupted: bool,
    /// Whether the run passed every hard sanity limit ([`crate::sanity`]).
    #[serde(default = "yes")]
    pub valid: bool,
    /// The sanity checks that did not pass, warnings and errors.
    #[serde(default)]
    pub warnings: Vec<crate::sanity::Finding>,
    /// The full configuration of the run.
    pub config: Config,
}

fn yes() -> bool {
    true
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b != 0.0 && a.is_finite() && b.is_finite()).then(|| a / b)
}

fn arc_report(s: &ArcSums, steps: u64) -> ArcReport {
    let n = s.contacts as f64;
    let per = if steps > 0 { 1.0 / steps as f64 } else { 0.0 };
    ArcReport {
        contacts: s.contacts,
        mean_vx: ratio(s.sum_vx, n),
        mean_vy: ratio(s.sum_vy, n),
        lift: s.sum_fy * per,
        drag: s.sum_fx * per,
    }
}

/// Reduces the accumulators `m` of a run of `cfg` (its scene and state, whether it was
/// `interrupted`, the ballistic scheme's mean active fraction if it ran) to the summary;
/// `wall_seconds` is the stepping time.
pub(crate) fn summarise(
    cfg: &Config,
    scene: &Scene,
    state: &State,
    m: &Measurements,
    active_fraction: Option<f64>,
    interrupted: bool,
    wall_seconds: f64,
) -> Result<Summary, EngineError> {
    // The mean over every measured step (like the arcs, profiles and fields, which count
    // every step too), the errors from the complete blocks.
    let comp = |k| estimate_with_mean(&m.forces.component(k), m.forces.mean(k));
    let c = &cfg.contact;
    let law = scene.law();
    let g = law.params().normal.gamma_n();
    let pair = |m_eff: f64| -> Result<PairRestitution, EngineError> {
        let r = law
            .restitution(m_eff)
            .map_err(|source| EngineError::Contact {
                field: "contact.gamma_n",
                source,
            })?;
        Ok(PairRestitution {
            m_eff,
            exact: r.map(|r| r.exact),
            approx: r.map(|r| r.approx),
        })
    };
    let rest = RestitutionReport {
        clip: c.clip,
        gamma_n: g,
        grain_grain: pair(0.5 * MASS)?,
        grain_obstacle: pair(MASS)?,
    };
    let nu = (m.upstream_samples > 0).then(|| m.upstream_fraction_sum / m.upstream_samples as f64);
    let mut warnings = crate::sanity::before(cfg);
    warnings.extend(crate::sanity::after(cfg, &m.diagnostics));
    let ad = arc_report(&m.arcs.ad, m.steps);
    let ac = arc_report(&m.arcs.ac, m.steps);
    let opt_ratio = |a: Option<f64>, b: Option<f64>| a.zip(b).and_then(|(a, b)| ratio(a, b));
    let d = &m.diagnostics;
    let particle_steps = state.step * state.p.len() as u64;
    Ok(Summary {
        lift: comp(1),
        drag: comp(0),
        lift_normal: comp(3),
        lift_tangential: comp(5),
        drag_normal: comp(2),
        drag_tangential: comp(4),
        upstream_area_fraction: nu,
        restitution: rest,
        arcs: Arcs {
            AD: ad,
            AC: ac,
            ratio_AD_AC: ArcRatios {
                contacts: ratio(ad.contacts as f64, ac.contacts as f64),
                mean_vx: opt_ratio(ad.mean_vx, ac.mean_vx),
                mean_vy: opt_ratio(ad.mean_vy, ac.mean_vy),
            },
        },
        coulomb_fraction: ratio(d.sliding_contacts as f64, d.obstacle_contacts as f64),
        coulomb_fraction_contacts: ratio(m.events.sliding as f64, m.events.contacts as f64),
        obstacle_contact_events: m.events.contacts,
        sliding_contact_events: m.events.sliding,
        diagnostics: *d,
        perf: Perf {
            particle_steps,
            wall_seconds,
            ns_per_particle_step: if particle_steps > 0 {
                wall_seconds * 1e9 / particle_steps as f64
            } else {
                0.0
            },
            active_fraction,
        },
        steps: state.step,
        measured_steps: m.steps,
        interrupted,
        valid: crate::sanity::valid(&warnings),
        warnings,
        config: cfg.resolved(),
    })
}
