//! The dilute-stream theory and the layer model (`granlift theory`, docs/theory.md) and the head-on collision
//! (`granlift collide`) as functions returning the documents of their `--json` output, with
//! the same keys and defaults.

use crate::{chain, config_error, engine_error, ConfigError};
use granlift::report::{theory_document, TheoryModel, TheoryPoint};
use granlift_engine::collide::{head_on, Collision, Target};
use granlift_engine::ContactLawKind;
use granlift_theory::{Layer, Obstacle, Stream};
use pyo3::prelude::*;
use serde_json::json;

/// The lift and drag at one point, of the dilute-stream theory (`model = "dilute"`) or the
/// layer model (`model = "layer"`, with `e_grains` and `mu`): the document of
/// `granlift theory --model MODEL --phi PHI --json` (JSON text), built by the same function
/// (`granlift::report::theory_document`). As the binary does, `e_grains` and `mu` are refused
/// with the dilute model, and the layer model always uses the obstacle enlarged by d/2.
#[pyfunction]
#[pyo3(signature = (*, a = 10.0, k = 0.8, phi, nu = 0.196, e = 0.952, u = 10.0, m = 1.0, d = 1.0, enlarged = false, model = "dilute", e_grains = None, mu = None))]
#[allow(clippy::too_many_arguments)]
pub fn theory(
    a: f64,
    k: f64,
    phi: f64,
    nu: f64,
    e: f64,
    u: f64,
    m: f64,
    d: f64,
    enlarged: bool,
    model: &str,
    e_grains: Option<f64>,
    mu: Option<f64>,
) -> PyResult<String> {
    let model = match model {
        "dilute" => {
            if e_grains.is_some() || mu.is_some() {
                return Err(ConfigError::new_err(
                    "e_grains and mu are inputs of the layer model only (the dilute stream has no grain–grain collisions and no wall friction): pass model=\"layer\", or leave them out",
                ));
            }
            TheoryModel::Dilute { enlarged }
        }
        "layer" => TheoryModel::Layer(Layer {
            e_grains: e_grains.unwrap_or(Layer::PAPER.e_grains),
            mu: mu.unwrap_or(0.0),
            ..Layer::PAPER
        }),
        other => {
            return Err(ConfigError::new_err(format!(
                "unknown theory model {other:?}: expected \"dilute\" or \"layer\" (docs/theory.md)"
            )))
        }
    };
    let stream = Stream { nu, u, m, d, e };
    let point = TheoryPoint::evaluate(Obstacle { a, k, phi }, stream, model)
        .map_err(|err| config_error(&err))?;
    Ok(theory_document(&point).to_string())
}

/// The restitution the engine's integrator delivers in a head-on collision: the document of
/// `granlift collide --json` (JSON text).
#[pyfunction]
#[pyo3(signature = (*, gamma_n = None, e = None, kappa = 50_000.0, dt = 0.001, speed = 10.0, against = "disk", clip = false, law = "hooke"))]
#[allow(clippy::too_many_arguments)]
pub fn collide(
    gamma_n: Option<f64>,
    e: Option<f64>,
    kappa: f64,
    dt: f64,
    speed: f64,
    against: &str,
    clip: bool,
    law: &str,
) -> PyResult<String> {
    let (target, m_eff) = match against {
        "disk" => (Target::Disk, 0.5),
        "obstacle" => (Target::Obstacle, 1.0),
        other => {
            return Err(ConfigError::new_err(format!(
                "against = `{other}`: expected `disk` or `obstacle`"
            )))
        }
    };
    let kind = ContactLawKind::from_name(law)
        .ok_or_else(|| ConfigError::new_err(format!("unknown contact law `{law}`")))?;
    let gamma_n = match (gamma_n, e) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::new_err(
                "give gamma_n or e, not both".to_string(),
            ))
        }
        (Some(g), None) => g,
        (None, Some(e)) => kind
            .gamma_n_for(e, kappa, m_eff, clip)
            .map_err(|err| ConfigError::new_err(chain(&err)))?
            .ok_or_else(|| {
                ConfigError::new_err(format!(
                    "e: the {} law has no closed-form restitution to convert it with; give gamma_n",
                    kind.name()
                ))
            })?,
        (None, None) => 10.0,
    };
    let c = Collision {
        kappa,
        gamma_n,
        clip,
        dt,
        speed,
        target,
        law: kind,
    };
    let r = head_on(&c).map_err(engine_error)?;
    Ok(json!({
        "measured": r.measured, "measured_min": r.measured_min, "measured_max": r.measured_max,
        "exact": r.exact, "approx": r.approx, "m_eff": r.m_eff, "contact_steps": r.contact_steps,
        "gamma_n": gamma_n, "kappa": kappa, "dt": dt, "speed": speed,
        "against": against, "clip": clip, "law": kind.name(),
    })
    .to_string())
}
