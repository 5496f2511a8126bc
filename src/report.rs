//! A run's report as `summary.json` holds it: the engine's [`Summary`] with the dilute-stream
//! theory beside it.
//!
//! The theory (docs/theory.md) is evaluated for the run's obstacle at the *measured* upstream
//! area fraction ν and at the grain–obstacle restitution (`m_eff = m`, exact formula) of the
//! run's contact law, for point grains (the paper's lift, eq. `lift_AD`) and for the obstacle
//! enlarged by d/2, the curve that grain centres actually hit. It is assembled here, outside
//! the engine, so that the engine does not depend on its own oracle.

use granlift_engine::config::ObstacleShape;
use granlift_engine::sim::{MASS, RADIUS};
use granlift_engine::Summary;
use granlift_theory::{dilute_force, Obstacle, Stream, TheoryError};
use serde::{Deserialize, Serialize};

/// The dilute-stream theory beside the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TheoryReport {
    /// Area fraction used (the measured upstream one).
    pub nu: f64,
    /// Restitution used (grain–obstacle, exact).
    pub e: f64,
    /// Lift, point grains.
    pub lift: f64,
    /// Drag, point grains.
    pub drag: f64,
    /// Lift, obstacle enlarged by d/2 (equal to `lift` by the parallel-curve theorem).
    pub lift_enlarged: f64,
    /// Drag, obstacle enlarged by d/2.
    pub drag_enlarged: f64,
    /// Arc AD's lift contribution, point grains.
    pub lift_ad: f64,
    /// Arc AC's lift contribution, point grains.
    pub lift_ac: f64,
}

/// Everything `summary.json` holds: the summary's keys, then `theory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The engine's reduction of the run.
    #[serde(flatten)]
    pub summary: Summary,
    /// The theory at the measured ν; `None` without an obstacle, before the first sample of
    /// ν, or for an obstacle other than the ellipse.
    pub theory: Option<TheoryReport>,
    /// Why there is no theory when the obstacle is not the ellipse; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theory_note: Option<String>,
}

impl RunReport {
    /// The summary with its theory.
    pub fn of(summary: Summary) -> Result<Self, TheoryError> {
        let theory = theory_beside(&summary)?;
        let theory_note = theory_note(&summary);
        Ok(Self {
            summary,
            theory,
            theory_note,
        })
    }
}

/// Why the run `s` has no theory beside it, when its obstacle is not the ellipse.
pub fn theory_note(s: &Summary) -> Option<String> {
    let o = &s.config.obstacle;
    (o.enabled && o.shape != ObstacleShape::Ellipse).then(|| {
        format!(
            "no dilute-stream theory: it is derived for the ellipse, the obstacle is a {}; the arcs AD/AC are the upstream faces split by the sign of the normal's y component (docs/outputs.md)",
            o.shape.name()
        )
    })
}

/// The theory for the run `s` summarises, at its measured ν; `None` without an obstacle,
/// without a sample of ν, for an obstacle other than the ellipse, or for a contact law without
/// a closed-form restitution.
pub fn theory_beside(s: &Summary) -> Result<Option<TheoryReport>, TheoryError> {
    let cfg = &s.config;
    // No theory for a contact law without a closed-form restitution (its `e` is null).
    let (true, ObstacleShape::Ellipse, Some(nu), Some(e)) = (
        cfg.obstacle.enabled,
        cfg.obstacle.shape,
        s.upstream_area_fraction,
        s.restitution.grain_obstacle.exact,
    ) else {
        return Ok(None);
    };
    let o = Obstacle {
        a: cfg.obstacle.a,
        k: cfg.obstacle.k,
        phi: cfg.obstacle.phi,
    };
    let stream = Stream {
        nu,
        u: cfg.flow.u,
        m: MASS,
        d: 2.0 * RADIUS,
        e,
    };
    let p = dilute_force(&o, &stream, 0.0)?;
    let q = dilute_force(&o, &stream, RADIUS)?;
    Ok(Some(TheoryReport {
        nu,
        e: stream.e,
        lift: p.lift,
        drag: p.drag,
        lift_enlarged: q.lift,
        drag_enlarged: q.drag,
        lift_ad: p.lift_ad,
        lift_ac: p.lift_ac,
    }))
}
