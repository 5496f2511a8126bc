//! A run's report as `summary.json` holds it: the engine's [`Summary`] with the dilute-stream
//! theory beside it.
//!
//! The theory (docs/theory.md) is evaluated for the run's obstacle at the *measured* upstream
//! area fraction ν and at the grain–obstacle restitution (`m_eff = m`, exact formula) of the
//! run's contact law, for point grains (the paper's lift, eq. `lift_AD`) and for the obstacle
//! enlarged by d/2, the curve that grain centres actually hit. It is assembled here, outside
//! the engine, so that the engine does not depend on its own oracle, by the theory crate's
//! `theory_beside`, the one function that sweeps and `granlift reproduce` use too: no theory,
//! and a note saying why, for a shape it was not derived for. [`summary_document`] is the
//! `summary.json` document itself, as every program that writes one (the `granlift` binary,
//! the Python package) builds it.

use granlift_engine::Summary;
use granlift_engine::{MASS, RADIUS};
use granlift_runfile::OutputConfig;
use granlift_theory::{Beside, RunStream, TheoryError};
use serde::{Deserialize, Serialize};

/// The dilute-stream theory beside the measurement (`granlift_theory::TheoryBeside`).
pub type TheoryReport = granlift_theory::TheoryBeside;

/// Everything `summary.json` holds: the summary's keys, then `theory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The engine's reduction of the run.
    #[serde(flatten)]
    pub summary: Summary,
    /// The theory at the measured ν; `None` without an obstacle, before the first sample of
    /// ν, or where it does not apply (`theory_note`).
    pub theory: Option<TheoryReport>,
    /// Why there is no theory when that is a property of the run (an obstacle other than the
    /// ellipse, a contact law without a closed-form restitution); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theory_note: Option<String>,
}

impl RunReport {
    /// The summary with its theory.
    pub fn of(summary: Summary) -> Result<Self, TheoryError> {
        let b = beside(&summary)?;
        Ok(Self {
            summary,
            theory: b.theory,
            theory_note: b.note,
        })
    }
}

/// The theory beside the run `s` summarises, or why there is none
/// (`granlift_theory::theory_beside` at the run's measured ν and grain–obstacle restitution).
pub fn beside(s: &Summary) -> Result<Beside, TheoryError> {
    let cfg = &s.config;
    let stream = RunStream {
        nu: s.upstream_area_fraction,
        u: cfg.flow.u,
        m: MASS,
        d: 2.0 * RADIUS,
        e: s.restitution.grain_obstacle.exact,
    };
    // A summary's configuration was validated before its run, so its obstacle builds; should
    // it not (a summary edited by hand), say so rather than show a run without an obstacle.
    let shape = match cfg.obstacle_shape() {
        Ok(shape) => shape,
        Err(e) => {
            return Ok(Beside {
                theory: None,
                note: Some(format!(
                    "no dilute-stream theory: the run's obstacle cannot be built: {e}"
                )),
            })
        }
    };
    granlift_theory::theory_beside(shape.as_ref(), &stream)
}

/// Why the run `s` has no theory beside it, when that is a property of the run ([`beside`]).
pub fn theory_note(s: &Summary) -> Option<String> {
    beside(s).ok().and_then(|b| b.note)
}

/// The theory for the run `s` summarises, at its measured ν; `None` without an obstacle,
/// without a sample of ν, or where it does not apply ([`beside`]).
pub fn theory_beside(s: &Summary) -> Result<Option<TheoryReport>, TheoryError> {
    Ok(beside(s)?.theory)
}

/// The `summary.json` document of a run (docs/outputs.md): the [`RunReport`] of `summary`, its
/// `config` being the run file's (the engine's configuration with the output switches
/// `output`). A theory that cannot be evaluated must not cost the run its summary: it is then
/// `null` with a `theory_note` saying why, and the error is returned beside the document for
/// the caller to tell.
///
/// ```
/// use granlift::engine::{Config, Simulation};
/// let mut sim = Simulation::new(Config::small())?;
/// let wall = sim.run(&mut |_| {})?;
/// let s = sim.summary(wall)?;
/// let (doc, error) = granlift::report::summary_document(&s, &Default::default())?;
/// assert!(error.is_none() && doc["theory"]["lift"].is_number());
/// assert_eq!(doc["config"]["output"]["snapshot"], false);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn summary_document(
    summary: &Summary,
    output: &OutputConfig,
) -> Result<(serde_json::Value, Option<TheoryError>), serde_json::Error> {
    let (theory, theory_note, error) = match beside(summary) {
        Ok(b) => (b.theory, b.note, None),
        Err(e) => {
            let note = format!("no dilute-stream theory: it could not be evaluated: {e}");
            (None, Some(note), Some(e))
        }
    };
    let report = RunReport {
        summary: summary.clone(),
        theory,
        theory_note,
    };
    let mut doc = serde_json::to_value(&report)?;
    if let Some(c) = doc.get_mut("config").and_then(|c| c.as_object_mut()) {
        c.insert("output".into(), serde_json::to_value(output)?);
    }
    Ok((doc, error))
}
