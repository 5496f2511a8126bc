//! The dilute-stream theory (`granlift theory`, docs/theory.md) and the head-on collision
//! (`granlift collide`) as functions returning the documents of their `--json` output, with
//! the same keys and defaults.

use crate::{chain, engine_error, ConfigError};
use granlift_engine::collide::{head_on, Collision, Target};
use granlift_engine::ContactLawKind;
use granlift_theory::{dilute_force, Obstacle, Stream};
use pyo3::prelude::*;
use serde_json::json;

/// A number for messages as the binary writes it: plain, or in exponent form when very large
/// or small.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The lift and drag of the dilute-stream theory at one point: the document of
/// `granlift theory --phi PHI --json` (JSON text).
#[pyfunction]
#[pyo3(signature = (*, a = 10.0, k = 0.8, phi, nu = 0.196, e = 0.952, u = 10.0, m = 1.0, d = 1.0, enlarged = false))]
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
) -> PyResult<String> {
    let stream = Stream { nu, u, m, d, e };
    let offset = if enlarged { 0.5 * d } else { 0.0 };
    let f = dilute_force(&Obstacle { a, k, phi }, &stream, offset).map_err(|err| {
        ConfigError::new_err(format!(
            "theory at --a {} --k {k} --phi {}: {}",
            num(a),
            num(phi),
            chain(&err)
        ))
    })?;
    let p = &f.points;
    Ok(json!({
        "model": "dilute",
        "a": a, "k": k, "phi": phi, "e": e, "nu": nu, "u": u,
        "m": m, "d": d, "enlarged": enlarged,
        "lift": f.lift, "drag": f.drag,
        "lift_ad": f.lift_ad, "lift_ac": f.lift_ac,
        "drag_ad": f.drag_ad, "drag_ac": f.drag_ac,
        "A": [p.a.x, p.a.y], "B": [p.b.x, p.b.y], "C": [p.c.x, p.c.y], "D": [p.d.x, p.d.y],
        "points_frame": "relative to the ellipse centre",
    })
    .to_string())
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
