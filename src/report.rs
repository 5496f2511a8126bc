//! A run's report as `summary.json` holds it: the engine's [`Summary`] with the dilute-stream
//! theory beside it; and the document of one theory evaluation.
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
//!
//! The document of one theory evaluation, of `granlift theory --phi PHI --json` and of
//! Python's `granlift.theory()`, is built here too, once: [`TheoryPoint::evaluate`] evaluates
//! the dilute-stream theory (the force `F = −(1+e)ρU² ∫ n_x² n̂ ds` on the obstacle or on its
//! parallel curve at d/2) or the layer model at one obstacle and stream and puts either
//! model's force into one [`TheoryForce`]; [`theory_document`] writes its keys (docs/cli.md
//! lists them).

use granlift_engine::Summary;
use granlift_engine::{MASS, RADIUS};
use granlift_geom::ExtremalPoints;
use granlift_runfile::OutputConfig;
use granlift_theory::{
    dilute_force, layer_force, Beside, Layer, Obstacle, RunStream, Stream, TheoryError,
};
use serde::{Deserialize, Serialize};
use serde_json::json;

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

/// Which theory a [`TheoryPoint`] evaluates, with the inputs only that model has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TheoryModel {
    /// The dilute-stream theory: every grain strikes the bare surface once.
    Dilute {
        /// Grain centres hit the curve parallel to the ellipse at distance d/2 (the obstacle
        /// enlarged by d/2) instead of the ellipse itself.
        enlarged: bool,
    },
    /// The layer model: grains pile up into a dense layer on the upstream face. It always
    /// uses the obstacle enlarged by d/2.
    Layer(Layer),
}

impl TheoryModel {
    /// The model's name, as `granlift theory --model` spells it: `dilute` or `layer`.
    pub fn name(&self) -> &'static str {
        match self {
            TheoryModel::Dilute { .. } => "dilute",
            TheoryModel::Layer(_) => "layer",
        }
    }

    /// Whether grain centres hit the obstacle enlarged by d/2 (always, for the layer model).
    pub fn enlarged(&self) -> bool {
        match self {
            TheoryModel::Dilute { enlarged } => *enlarged,
            TheoryModel::Layer(_) => true,
        }
    }
}

/// Either model's force in one shape: the fields both have, and where the layer lifts off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryForce {
    /// Lift, `F_y`.
    pub lift: f64,
    /// Drag, `F_x`.
    pub drag: f64,
    /// Contribution of arc AD to the lift.
    pub lift_ad: f64,
    /// Contribution of arc AC to the lift.
    pub lift_ac: f64,
    /// Contribution of arc AD to the drag.
    pub drag_ad: f64,
    /// Contribution of arc AC to the drag.
    pub drag_ac: f64,
    /// Extremal points A, B, C, D of the obstacle (not enlarged) centred at the origin.
    pub points: ExtremalPoints,
    /// The layer model only: the normal angle θ (radians, from +x) where the layer leaves arc
    /// AD and arc AC, `None` for an arc it stays attached to; `None` for the dilute theory.
    pub separation: Option<(Option<f64>, Option<f64>)>,
}

/// A theory evaluated at one obstacle and stream: what [`theory_document`] writes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryPoint {
    /// The obstacle (its semi-axis, aspect ratio and tilt).
    pub obstacle: Obstacle,
    /// The incoming stream.
    pub stream: Stream,
    /// The model and its own inputs.
    pub model: TheoryModel,
    /// The force the model gives.
    pub force: TheoryForce,
}

/// A theory that could not be evaluated at one point: the obstacle it was evaluated for and
/// why (the inputs are named by `granlift theory`'s flags, docs/cli.md).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("theory at --a {} --k {} --phi {}", number(obstacle.a), obstacle.k, number(obstacle.phi))]
pub struct TheoryPointError {
    /// The obstacle of the failed evaluation.
    pub obstacle: Obstacle,
    /// Why the theory refused it.
    pub source: TheoryError,
}

/// A number for messages: plain, or in exponent form when very large or small.
fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl TheoryPoint {
    /// Evaluates `model` for `obstacle` in `stream`: [`dilute_force`] (with the offset d/2
    /// where enlarged, 0 otherwise) or [`layer_force`], its force put into a
    /// [`TheoryForce`]. Inputs out of the theory's ranges are refused with the theory's error,
    /// naming the obstacle.
    ///
    /// ```
    /// use granlift::report::{theory_document, TheoryModel, TheoryPoint};
    /// use granlift::theory::{Layer, Obstacle, Stream};
    /// let o = Obstacle { a: 10.0, k: 0.8, phi: -0.6 };
    /// let p = TheoryPoint::evaluate(o, Stream::PAPER_FIG2, TheoryModel::Layer(Layer::PAPER))?;
    /// let doc = theory_document(&p);
    /// assert_eq!(doc["model"], "layer");
    /// assert_eq!(doc["lift"], p.force.lift);
    /// let bad = Obstacle { k: 2.0, ..o };
    /// let e = TheoryPoint::evaluate(bad, Stream::PAPER_FIG2, TheoryModel::Dilute { enlarged: false });
    /// assert!(e.unwrap_err().to_string().starts_with("theory at --a 10 --k 2 --phi -0.6"));
    /// # Ok::<(), granlift::report::TheoryPointError>(())
    /// ```
    pub fn evaluate(
        obstacle: Obstacle,
        stream: Stream,
        model: TheoryModel,
    ) -> Result<Self, TheoryPointError> {
        let at = |source| TheoryPointError { obstacle, source };
        // The fields both models' forces have, by name (`DiluteForce` and `LayerForce` are
        // distinct types), and the layer's separation.
        macro_rules! theory_force {
            ($f:expr, $separation:expr) => {
                TheoryForce {
                    lift: $f.lift,
                    drag: $f.drag,
                    lift_ad: $f.lift_ad,
                    lift_ac: $f.lift_ac,
                    drag_ad: $f.drag_ad,
                    drag_ac: $f.drag_ac,
                    points: $f.points,
                    separation: $separation,
                }
            };
        }
        let force = match &model {
            TheoryModel::Dilute { enlarged } => {
                let offset = if *enlarged { 0.5 * stream.d } else { 0.0 };
                let f = dilute_force(&obstacle, &stream, offset).map_err(at)?;
                theory_force!(f, None)
            }
            TheoryModel::Layer(layer) => {
                let f = layer_force(&obstacle, &stream, layer).map_err(at)?;
                theory_force!(f, Some((f.separation_ad, f.separation_ac)))
            }
        };
        Ok(Self {
            obstacle,
            stream,
            model,
            force,
        })
    }
}

/// The document of one theory evaluation (docs/theory.md), as `granlift theory --phi PHI
/// --json` prints it and Python's `granlift.theory()` returns it: `model`, the inputs `a`,
/// `k`, `phi`, `e`, `nu`, `u`, `m`, `d`, `enlarged`, the force `lift`, `drag`, `lift_ad`,
/// `lift_ac`, `drag_ad`, `drag_ac`, the extremal points `A`–`D` (`[x, y]` relative to the
/// ellipse centre, `points_frame`), in that order; the layer model adds `e_grains`, `mu`, its
/// constants `centrifugal`, `escape`, `packing`, `thin`, and `separation_ad`,
/// `separation_ac` (`null` where the layer stays attached).
pub fn theory_document(p: &TheoryPoint) -> serde_json::Value {
    let (o, s, f) = (&p.obstacle, &p.stream, &p.force);
    let pt = &f.points;
    let mut v = json!({
        "model": p.model.name(),
        "a": o.a, "k": o.k, "phi": o.phi, "e": s.e, "nu": s.nu, "u": s.u,
        "m": s.m, "d": s.d, "enlarged": p.model.enlarged(),
        "lift": f.lift, "drag": f.drag,
        "lift_ad": f.lift_ad, "lift_ac": f.lift_ac,
        "drag_ad": f.drag_ad, "drag_ac": f.drag_ac,
        "A": [pt.a.x, pt.a.y], "B": [pt.b.x, pt.b.y], "C": [pt.c.x, pt.c.y], "D": [pt.d.x, pt.d.y],
        "points_frame": "relative to the ellipse centre",
    });
    if let TheoryModel::Layer(layer) = &p.model {
        let c = &layer.constants;
        let (ad, ac) = f.separation.unwrap_or((None, None));
        v["e_grains"] = json!(layer.e_grains);
        v["mu"] = json!(layer.mu);
        v["centrifugal"] = json!(c.centrifugal);
        v["escape"] = json!(c.escape);
        v["packing"] = json!(c.packing);
        v["thin"] = json!(c.thin);
        v["separation_ad"] = json!(ad);
        v["separation_ac"] = json!(ac);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use granlift_theory::LayerConstants;
    use std::error::Error as _;

    /// The keys both models' documents have, in order, then the layer model's own.
    const BOTH: &str = "model a k phi e nu u m d enlarged lift drag lift_ad lift_ac drag_ad \
                        drag_ac A B C D points_frame";
    const LAYER: &str = "e_grains mu centrifugal escape packing thin separation_ad separation_ac";

    fn words(s: &str) -> Vec<&str> {
        s.split_whitespace().collect()
    }

    fn keys(v: &serde_json::Value) -> Vec<&str> {
        v.as_object().unwrap().keys().map(|k| k.as_str()).collect()
    }

    /// The force's six components and the points, as the document has them.
    fn force_of(v: &serde_json::Value) -> [f64; 14] {
        let f = |k: &str| v[k].as_f64().unwrap();
        let p = |k: &str, i: usize| v[k][i].as_f64().unwrap();
        [
            f("lift"),
            f("drag"),
            f("lift_ad"),
            f("lift_ac"),
            f("drag_ad"),
            f("drag_ac"),
            p("A", 0),
            p("A", 1),
            p("B", 0),
            p("B", 1),
            p("C", 0),
            p("C", 1),
            p("D", 0),
            p("D", 1),
        ]
    }

    fn want(
        [lift, drag, lift_ad, lift_ac, drag_ad, drag_ac]: [f64; 6],
        p: &ExtremalPoints,
    ) -> [f64; 14] {
        [
            lift, drag, lift_ad, lift_ac, drag_ad, drag_ac, p.a.x, p.a.y, p.b.x, p.b.y, p.c.x,
            p.c.y, p.d.x, p.d.y,
        ]
    }

    const O: Obstacle = Obstacle {
        a: 7.0,
        k: 0.4,
        phi: -0.7,
    };
    // d ≠ 1 and m ≠ 1, so that an offset of 0.5 instead of d/2, or a swapped input, shows.
    const S: Stream = Stream {
        nu: 0.15,
        u: 8.0,
        m: 1.5,
        d: 0.8,
        e: 0.9,
    };

    /// Every key in order, the inputs as given, and the dilute theory's force bit for bit, at
    /// the offset the model says (0, or d/2 enlarged).
    #[test]
    fn dilute_document_is_the_theory_s_force() {
        for (enlarged, offset) in [(false, 0.0), (true, 0.5 * S.d)] {
            let p = TheoryPoint::evaluate(O, S, TheoryModel::Dilute { enlarged }).unwrap();
            let v = theory_document(&p);
            assert_eq!(keys(&v), words(BOTH));
            let f = dilute_force(&O, &S, offset).unwrap();
            let parts = [f.lift, f.drag, f.lift_ad, f.lift_ac, f.drag_ad, f.drag_ac];
            assert_eq!(force_of(&v), want(parts, &f.points));
            assert_eq!(p.force.separation, None);
            assert_eq!(v["model"], "dilute");
            assert_eq!(v["enlarged"], enlarged);
            let inputs = [O.a, O.k, O.phi, S.e, S.nu, S.u, S.m, S.d];
            for (key, val) in words(BOTH)[1..9].iter().zip(inputs) {
                assert_eq!(v[*key].as_f64(), Some(val), "{key}");
            }
            assert_eq!(v["points_frame"], "relative to the ellipse centre");
        }
    }

    /// The layer model's document: the keys both have, then its own; its force and separation
    /// bit for bit; its inputs and the constants in use (not a fixed set).
    #[test]
    fn layer_document_is_the_model_s_force() {
        for constants in [LayerConstants::FITTED, LayerConstants::THIN_LAYER] {
            let layer = Layer {
                e_grains: 0.7,
                mu: 0.1,
                constants,
            };
            let p = TheoryPoint::evaluate(O, S, TheoryModel::Layer(layer)).unwrap();
            let v = theory_document(&p);
            assert_eq!(keys(&v), words(&format!("{BOTH} {LAYER}")));
            let f = layer_force(&O, &S, &layer).unwrap();
            let parts = [f.lift, f.drag, f.lift_ad, f.lift_ac, f.drag_ad, f.drag_ac];
            assert_eq!(force_of(&v), want(parts, &f.points));
            assert_eq!(v["model"], "layer");
            assert_eq!(v["enlarged"], true);
            assert_eq!(v["e_grains"].as_f64(), Some(0.7));
            assert_eq!(v["mu"].as_f64(), Some(0.1));
            assert_eq!(v["centrifugal"].as_f64(), Some(constants.centrifugal));
            assert_eq!(v["escape"].as_f64(), constants.escape);
            assert_eq!(v["packing"].as_f64(), constants.packing);
            assert_eq!(v["thin"].as_f64(), constants.thin);
            assert_eq!(v["separation_ad"].as_f64(), f.separation_ad);
            assert_eq!(v["separation_ac"].as_f64(), f.separation_ac);
            assert_eq!(p.force.separation, Some((f.separation_ad, f.separation_ac)));
        }
        // Some point where the layer lifts off one arc, so that the separations are checked
        // as numbers too.
        let lifts = (-15..=0).any(|j| {
            let o = Obstacle {
                phi: f64::from(j) * 0.1,
                ..O
            };
            let p = TheoryPoint::evaluate(o, S, TheoryModel::Layer(Layer::PAPER)).unwrap();
            let v = theory_document(&p);
            let (ad, ac) = p.force.separation.unwrap();
            assert_eq!(v["separation_ad"].as_f64(), ad);
            assert_eq!(v["separation_ac"].as_f64(), ac);
            ad.is_some() || ac.is_some()
        });
        assert!(lifts);
    }

    /// A refused point names the obstacle by the flags, numbers as the binary writes them,
    /// with the theory's error as its source.
    #[test]
    fn refused_point_names_the_obstacle() {
        let o = Obstacle {
            a: 1e9,
            k: 0.8,
            phi: 1e-5,
        };
        let e = TheoryPoint::evaluate(o, S, TheoryModel::Dilute { enlarged: false }).unwrap_err();
        assert_eq!(e.to_string(), "theory at --a 1e9 --k 0.8 --phi 1e-5");
        let source = e.source().unwrap().to_string();
        assert_eq!(source, dilute_force(&o, &S, 0.0).unwrap_err().to_string());
        assert!(source.contains("`a` = 1e9"), "{source}");
        let o = Obstacle { k: 2.0, ..O };
        let e = TheoryPoint::evaluate(o, S, TheoryModel::Layer(Layer::PAPER)).unwrap_err();
        assert_eq!(e.to_string(), "theory at --a 7 --k 2 --phi -0.7");
        assert!(e.source().unwrap().to_string().contains("`k` = 2"));
    }
}
