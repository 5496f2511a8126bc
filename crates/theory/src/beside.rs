//! The dilute-stream theory beside a run: the one place that decides whether the theory
//! applies to a run, and evaluates it when it does.
//!
//! A run's `summary.json`, a sweep's merged table and the paper reproduction all put the
//! theory beside a measurement through [`theory_beside`], so that they agree on when there is
//! none. The theory (docs/theory.md) is derived for the ellipse: for any other obstacle shape
//! there is no theory and no ratio to it, and the [`Beside::note`] says why; likewise when the
//! run's contact law has no closed-form grain–obstacle restitution (the theory's `e`), or when
//! the run has no upstream area fraction ν yet. When it applies it is evaluated at the run's
//! ν and restitution, for point grains (the paper's eq. `lift_AD`) and for the obstacle
//! enlarged by `d/2` (the curve grain centres hit; the lift is the same by the parallel-curve
//! theorem, the drag grows by that of a circle of radius `d/2`).

use crate::{dilute_force_on, Stream, TheoryError};
use granlift_geom::Shape;
use serde::{Deserialize, Serialize};

/// What the theory needs to know of a run besides its obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStream {
    /// The measured upstream area fraction ν; `None` before its first sample.
    pub nu: Option<f64>,
    /// Stream speed `U`.
    pub u: f64,
    /// Grain mass.
    pub m: f64,
    /// Grain diameter.
    pub d: f64,
    /// Grain–obstacle normal restitution of the run's contact law (`m_eff = m`); `None` for a
    /// law without a closed form.
    pub e: Option<f64>,
}

/// The dilute-stream theory evaluated for one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TheoryBeside {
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

impl TheoryBeside {
    /// The theory's lift when it is more than a rounding residue: `None` where it vanishes by
    /// symmetry (below 10⁻⁹ of the drag: φ = 0 or −π/2, or a circle), so that no ratio is
    /// formed with it.
    pub fn lift_for_ratio(&self) -> Option<f64> {
        (self.lift.abs() > 1e-9 * self.drag.abs()).then_some(self.lift)
    }
}

/// The theory beside a run, or why there is none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Beside {
    /// The theory; `None` when it does not apply or cannot be evaluated yet.
    pub theory: Option<TheoryBeside>,
    /// Why there is no theory, when that is a property of the run (its obstacle shape or its
    /// contact law) rather than of its progress (no obstacle, no sample of ν yet: no note).
    pub note: Option<String>,
}

/// The note for an obstacle the theory was not derived for.
fn not_derived_for(shape: &Shape) -> String {
    format!(
        "no dilute-stream theory: it is derived for the ellipse, the obstacle is a {}; the arcs AD/AC are the upstream faces split by the sign of the normal's y component (docs/outputs.md)",
        shape.name()
    )
}

/// The note for a contact law without a closed-form restitution.
const NO_RESTITUTION: &str = "no dilute-stream theory: the contact law has no closed-form grain-obstacle restitution, the theory's e (measure one with `granlift collide`; docs/theory.md)";

/// The dilute-stream theory beside a run with obstacle `obstacle` (`None`: the run has none)
/// and stream `stream` (module docs). An error only when the theory's own inputs are out of
/// its range (say a ν ≥ 1).
///
/// ```
/// use granlift_geom::{Ellipse, Point, Rectangle, Shape};
/// use granlift_theory::{theory_beside, RunStream};
/// let stream = RunStream { nu: Some(0.2), u: 10.0, m: 1.0, d: 1.0, e: Some(0.95) };
/// let c = Point::new(50.0, 50.0);
/// let ellipse = Shape::Ellipse(Ellipse::from_aspect(10.0, 0.8, c, -0.6).unwrap());
/// let b = theory_beside(Some(&ellipse), &stream).unwrap();
/// assert!(b.theory.unwrap().lift > 0.0 && b.note.is_none());
/// let plate = Shape::Rectangle(Rectangle::from_aspect(10.0, 0.8, c, -0.6).unwrap());
/// let b = theory_beside(Some(&plate), &stream).unwrap();
/// assert!(b.theory.is_none() && b.note.unwrap().contains("rectangle"));
/// ```
pub fn theory_beside(obstacle: Option<&Shape>, stream: &RunStream) -> Result<Beside, TheoryError> {
    let Some(shape) = obstacle else {
        return Ok(Beside::default());
    };
    let Some(ellipse) = shape.as_ellipse() else {
        return Ok(Beside {
            theory: None,
            note: Some(not_derived_for(shape)),
        });
    };
    let Some(e) = stream.e else {
        return Ok(Beside {
            theory: None,
            note: Some(NO_RESTITUTION.to_string()),
        });
    };
    let Some(nu) = stream.nu else {
        return Ok(Beside::default());
    };
    let s = Stream {
        nu,
        u: stream.u,
        m: stream.m,
        d: stream.d,
        e,
    };
    let p = dilute_force_on(ellipse, &s, 0.0)?;
    let q = dilute_force_on(ellipse, &s, 0.5 * stream.d)?;
    Ok(Beside {
        theory: Some(TheoryBeside {
            nu,
            e,
            lift: p.lift,
            drag: p.drag,
            lift_enlarged: q.lift,
            drag_enlarged: q.drag,
            lift_ad: p.lift_ad,
            lift_ac: p.lift_ac,
        }),
        note: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{dilute_force, Obstacle};
    use granlift_geom::{Ellipse, Point, Rectangle};

    const STREAM: RunStream = RunStream {
        nu: Some(0.196),
        u: 10.0,
        m: 1.0,
        d: 1.0,
        e: Some(0.952),
    };

    fn ellipse(phi: f64) -> Shape {
        Shape::Ellipse(Ellipse::from_aspect(10.0, 0.5, Point::new(50.0, 50.0), phi).unwrap())
    }

    /// The ellipse's theory is the dilute force of the same obstacle, bit for bit, for point
    /// grains and enlarged by d/2.
    #[test]
    fn the_ellipse_gets_the_dilute_force() {
        let b = theory_beside(Some(&ellipse(-0.6)), &STREAM).unwrap();
        let t = b.theory.unwrap();
        let s = Stream::PAPER_FIG2;
        let o = Obstacle {
            a: 10.0,
            k: 0.5,
            phi: -0.6,
        };
        let (p, q) = (
            dilute_force(&o, &s, 0.0).unwrap(),
            dilute_force(&o, &s, 0.5).unwrap(),
        );
        assert_eq!(
            (t.lift, t.drag, t.lift_ad, t.lift_ac),
            (p.lift, p.drag, p.lift_ad, p.lift_ac)
        );
        assert_eq!((t.lift_enlarged, t.drag_enlarged), (q.lift, q.drag));
        assert_eq!((t.nu, t.e), (0.196, 0.952));
        assert_eq!(t.lift_for_ratio(), Some(t.lift));
        assert!(b.note.is_none());
    }

    /// No theory, and a note naming the shape, for an obstacle it was not derived for; no
    /// theory and no note without an obstacle or before ν is sampled; a note for a law
    /// without a closed-form restitution.
    #[test]
    fn no_theory_where_it_does_not_apply() {
        let plate = Shape::Rectangle(
            Rectangle::from_aspect(10.0, 0.5, Point::new(5.0, 5.0), -0.6).unwrap(),
        );
        let b = theory_beside(Some(&plate), &STREAM).unwrap();
        assert_eq!(b.theory, None);
        assert!(b.note.unwrap().contains("the obstacle is a rectangle"));
        assert_eq!(theory_beside(None, &STREAM).unwrap(), Beside::default());
        let early = RunStream { nu: None, ..STREAM };
        assert_eq!(
            theory_beside(Some(&ellipse(-0.6)), &early).unwrap(),
            Beside::default()
        );
        let hertz = RunStream { e: None, ..STREAM };
        let b = theory_beside(Some(&ellipse(-0.6)), &hertz).unwrap();
        assert_eq!(b.theory, None);
        assert!(b.note.unwrap().contains("restitution"));
    }

    /// Where the lift vanishes by symmetry it is not used for a ratio.
    #[test]
    fn a_symmetric_lift_gives_no_ratio() {
        let b = theory_beside(Some(&ellipse(0.0)), &STREAM).unwrap();
        assert_eq!(b.theory.unwrap().lift_for_ratio(), None);
    }

    /// Inputs out of the theory's range are errors, not numbers.
    #[test]
    fn out_of_range_is_an_error() {
        let dense = RunStream {
            nu: Some(1.5),
            ..STREAM
        };
        assert!(theory_beside(Some(&ellipse(-0.6)), &dense).is_err());
    }
}
