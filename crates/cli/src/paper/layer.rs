//! The layer model beside the reproduction (docs/theory.md, "Layer model"): its lift and drag
//! at every point of the merged table (`layer.csv`), the figures `lift_layer_*` (simulation
//! with its errors, the dilute theory dashed, the layer model solid) and the claims
//! `layer_ratio_a10`, `layer_ratio_a40` (`Σ lift / Σ layer lift` over the interior φ, k = 0.8,
//! e = 0.952, the form of `ratio_a10`).
//!
//! The model is evaluated from each point's configuration (a, k, φ, U, the contact law's
//! grain–obstacle and grain–grain restitutions, its effective wall friction
//! `min(μ, γ_t √(m/κ))`) and the area fraction of the free stream, measured in the point's
//! merged `fields.csv` over `0.02 L_X ≤ x ≤ 0.1 L_X`: upstream of any shock. The table's `nu`
//! (0.1 L_X ≤ x ≤ 0.3 L_X) reaches into the dense region in front of the largest obstacles
//! (16–23 % high at a = 40 in the quick preset); where `fields.csv` is missing it is used.

use super::{at_phi, chart_files, interior, mean_lift, sum_ratio, write_new, Rows, Val};
use crate::plot::chart::weighted_line_fit;
use crate::plot::chart::{Chart, Series};
use granlift_contact::restitution::{restitution, RestitutionFormula};
use granlift_theory::{
    dilute_force, layer_force, wall_friction, Layer, LayerConstants, Obstacle, Stream,
};
use serde_json::Value;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// The layer model at one row of the table.
#[derive(Debug, Clone, Copy)]
pub(super) struct LayerAt {
    /// The free-stream area fraction used.
    pub nu_free: f64,
    /// Lift and drag of the model.
    pub lift: f64,
    /// Drag of the model.
    pub drag: f64,
    /// Relative error of the model's lift from that of ν.
    pub lift_rel: Option<f64>,
    /// The stream the model was evaluated with (its speed and restitution, for `layer.csv`).
    pub stream: Stream,
    /// The layer it was evaluated with (the grains' restitution and the wall friction).
    pub layer: Layer,
}

/// A configuration value of a row: its column, or the value every point has.
fn value(rows: &Rows, r: &[String], key: &str) -> Option<Value> {
    if let Ok(c) = rows.pts.col(key) {
        let cell = &r[c];
        return Some(match cell.parse::<f64>() {
            Ok(x) => Value::from(x),
            Err(_) => match cell.as_str() {
                "true" => Value::Bool(true),
                "false" => Value::Bool(false),
                s => Value::from(s),
            },
        });
    }
    let (s, k) = key.split_once('.')?;
    let v = rows.fixed.get(s)?.get(k)?;
    (!v.is_null()).then(|| v.clone())
}

fn number(rows: &Rows, r: &[String], key: &str) -> Option<f64> {
    value(rows, r, key)?.as_f64()
}

/// The mean area fraction over `0.02 L_X ≤ x ≤ 0.1 L_X` in a point's `fields.csv`.
fn nu_free(dir: &Path, lx: f64) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("fields.csv")).ok()?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next()?.split(',').collect();
    let (cx, cf) = (
        head.iter().position(|h| *h == "x")?,
        head.iter().position(|h| *h == "area_fraction")?,
    );
    let (mut sum, mut n) = (0.0, 0usize);
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let (Some(x), Some(f)) = (
            c.get(cx).and_then(|v| v.parse::<f64>().ok()),
            c.get(cf).and_then(|v| v.parse::<f64>().ok()),
        ) else {
            continue;
        };
        if (0.02 * lx..=0.1 * lx).contains(&x) {
            sum += f;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// The model's inputs at a row: the obstacle, the stream at the free-stream ν, the layer, and
/// the table's ν. `None` for an obstacle other than the ellipse, a contact law other than the
/// linear one (no closed-form restitution), or a row without ν.
fn inputs(rows: &Rows, table: &Path, r: &[String]) -> Option<(Obstacle, Stream, Layer, f64)> {
    let text = |k: &str| value(rows, r, k).and_then(|v| v.as_str().map(String::from));
    if text("obstacle.shape").is_some_and(|s| s != "ellipse")
        || text("contact.law").is_some_and(|s| s != "hooke")
    {
        return None;
    }
    let (a, k, phi) = (
        number(rows, r, "obstacle.a")?,
        number(rows, r, "obstacle.k")?,
        number(rows, r, "obstacle.phi")?,
    );
    let (kappa, gamma_n, gamma_t, mu) = (
        number(rows, r, "contact.kappa")?,
        number(rows, r, "contact.gamma_n")?,
        number(rows, r, "contact.gamma_t")?,
        number(rows, r, "contact.mu")?,
    );
    let clip = value(rows, r, "contact.clip").and_then(|v| v.as_bool()) == Some(true);
    let (m, d) = (granlift_engine::MASS, 2.0 * granlift_engine::RADIUS);
    let e = |m_eff: f64| restitution(kappa, gamma_n, m_eff, RestitutionFormula::Exact, clip).ok();
    let nu_table = rows.num(r, "nu")?;
    let nu = rows
        .dir(table, r)
        .zip(number(rows, r, "system.lx"))
        .and_then(|(dir, lx)| nu_free(&dir, lx))
        .unwrap_or(nu_table);
    let layer = Layer {
        e_grains: e(0.5 * m)?,
        mu: wall_friction(mu, gamma_t, kappa, m),
        constants: LayerConstants::FITTED,
    };
    let stream = Stream {
        nu,
        u: number(rows, r, "flow.u").unwrap_or(10.0),
        m,
        d,
        e: e(m)?,
    };
    Some((Obstacle { a, k, phi }, stream, layer, nu_table))
}

/// The layer model at a row (`None` as for [`inputs`]).
pub(super) fn at(rows: &Rows, table: &Path, r: &[String]) -> Option<LayerAt> {
    let (o, stream, layer, nu_table) = inputs(rows, table, r)?;
    let f = layer_force(&o, &stream, &layer).ok()?;
    // The model's sensitivity to ν (it is not linear in ν), times ν's relative error.
    let rel = rows.num(r, "nu_sem").and_then(|s| {
        let up = Stream {
            nu: stream.nu * 1.01,
            ..stream
        };
        let up = layer_force(&o, &up, &layer).ok()?;
        let slope = (up.lift / f.lift - 1.0) / 0.01;
        Some((slope * s / nu_table).abs())
    });
    Some(LayerAt {
        nu_free: stream.nu,
        lift: f.lift,
        drag: f.drag,
        lift_rel: rel.filter(|x| x.is_finite()),
        stream,
        layer,
    })
}

/// `Σ lift / Σ layer lift` over the interior φ of the selected rows (the form of `ratio_a10`).
pub(super) fn ratio(rows: &Rows, table: &Path, sel: &[&Vec<String>]) -> Option<Val> {
    sum_ratio(rows, sel, |r| {
        at(rows, table, r).map(|lay| (lay.lift, lay.lift_rel))
    })
}

/// Writes `layer.csv`: every row of the table the model applies to, the simulation beside both
/// theories.
pub(super) fn table_csv(rows: &Rows, table: &Path, out: &Path, force: bool) -> anyhow::Result<()> {
    let mut csv = String::from(
        "point,a,k,gamma_n,gamma_t,mu,phi,nu,nu_free,lift_mean,lift_sem,theory_lift,layer_lift,lift_over_layer,drag_mean,drag_sem,theory_drag_enlarged,layer_drag,drag_over_layer,u,e,e_grains,mu_wall\n",
    );
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for &i in &rows.unique {
        let r = &rows.pts.rows[i];
        let Some(lay) = at(rows, table, r) else {
            continue;
        };
        let n = |k: &str| rows.num(r, k);
        let c = |k: &str| cell(number(rows, r, k));
        let point = rows
            .pts
            .col("point")
            .map_or(String::new(), |c| r[c].clone());
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            crate::csv::text_cell(&point),
            c("obstacle.a"),
            c("obstacle.k"),
            c("contact.gamma_n"),
            c("contact.gamma_t"),
            c("contact.mu"),
            c("obstacle.phi"),
            cell(n("nu")),
            lay.nu_free,
            cell(n("lift_mean")),
            cell(n("lift_sem")),
            cell(n("theory_lift")),
            lay.lift,
            // No ratio where the model's lift vanishes by symmetry (φ = 0, −π/2).
            cell(
                n("lift_mean")
                    .filter(|_| lay.lift.abs() > 1e-9 * lay.drag.abs())
                    .map(|l| l / lay.lift)
            ),
            cell(n("drag_mean")),
            cell(n("drag_sem")),
            cell(n("theory_drag_enlarged")),
            lay.drag,
            cell(n("drag_mean").map(|d| d / lay.drag)),
            lay.stream.u,
            lay.stream.e,
            lay.layer.e_grains,
            lay.layer.mu,
        );
    }
    write_new(&out.join("layer.csv"), csv.as_bytes(), force)
}

/// Lift versus φ for `groups` (label, rows): the simulation ± one standard error, the dilute
/// theory at the group's mean table ν (dashed) and the layer model at its mean free-stream ν
/// (solid), both on 101 tilts, one colour per group. `Ok(false)` when no group has points.
pub(super) fn figure(
    rows: &Rows,
    table: &Path,
    groups: &[(String, Vec<&Vec<String>>)],
    title: &str,
    name: &str,
    out: &Path,
    force: bool,
) -> anyhow::Result<bool> {
    let mut ch = Chart::new(
        title,
        "φ / π (tilt of the major axis from +x, counter-clockwise)",
        "lift [m d per time unit²]",
    );
    ch.zero_line = true;
    for (c, (label, sel)) in groups.iter().enumerate() {
        let mut sim = Vec::new();
        let (mut nu_t, mut nu_f, mut n) = (0.0, 0.0, 0.0);
        let mut first = None;
        for r in sel {
            let (Some(p), Some(l)) = (rows.num(r, "obstacle.phi"), rows.num(r, "lift_mean")) else {
                continue;
            };
            sim.push((p / PI, l, rows.num(r, "lift_sem")));
            if let Some(i) = inputs(rows, table, r) {
                nu_t += i.3;
                nu_f += i.1.nu;
                n += 1.0;
                first.get_or_insert(i);
            }
        }
        if sim.is_empty() {
            continue;
        }
        sim.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut m = Series::measured(label.clone(), c, sim);
        m.line = false;
        ch.series.push(m);
        let Some((o, s, layer, _)) = first else {
            continue;
        };
        let (mut dil, mut lay) = (Vec::new(), Vec::new());
        for i in 0..=100 {
            let p = -PI / 2.0 + PI / 2.0 * i as f64 / 100.0;
            let o = Obstacle { phi: p, ..o };
            let d = dilute_force(&o, &Stream { nu: nu_t / n, ..s }, 0.0)?;
            let l = layer_force(&o, &Stream { nu: nu_f / n, ..s }, &layer)?;
            dil.push((p / PI, d.lift));
            lay.push((p / PI, l.lift));
        }
        let legend = c == 0;
        ch.series.push(Series::curve(
            if legend { "dilute theory (dashed)" } else { "" },
            c,
            dil,
        ));
        ch.series.push(Series::solid_curve(
            if legend { "layer model (solid)" } else { "" },
            c,
            lay,
        ));
    }
    if ch.series.is_empty() {
        return Ok(false);
    }
    chart_files(&ch, out, name, force)?;
    Ok(true)
}

/// The verdict on a sim/layer ratio: agreement within 10 % when its ±2σ interval reaches
/// [0.9, 1.1].
pub(super) fn verdict(v: Option<Val>) -> String {
    let Some(v) = v else {
        return "no data".into();
    };
    let s = v.sem.unwrap_or(0.0);
    if v.value + 2.0 * s >= 0.9 && v.value - 2.0 * s <= 1.1 {
        "agrees within 10 %".into()
    } else {
        format!(
            "differs: the model is off by {:+.0} %",
            (v.value - 1.0) * 100.0
        )
    }
}

/// β of the model's ⟨L⟩ ∝ a^β: ⟨L⟩(a) the model's mean lift over the interior φ of each
/// selection `by_a` (a, rows), fitted with the weights of the simulation's fit (`beta`), so that
/// the two exponents weigh the sizes alike. No error: the model has no noise.
pub(super) fn beta(rows: &Rows, table: &Path, by_a: &[(f64, Vec<&Vec<String>>)]) -> Option<Val> {
    let mut pts = Vec::new();
    for (a, sel) in by_a {
        let Some((m, s, _)) = mean_lift(rows, sel) else {
            continue;
        };
        let ps = interior(rows, sel);
        let lay: Option<Vec<f64>> = ps
            .iter()
            .map(|&p| Some(at(rows, table, at_phi(rows, sel, p)?)?.lift))
            .collect();
        let Some(lay) = lay.filter(|v| !v.is_empty()) else {
            continue;
        };
        let mean = lay.iter().sum::<f64>() / lay.len() as f64;
        if m > 0.0 && mean > 0.0 {
            pts.push((a.ln(), mean.ln(), s / m));
        }
    }
    weighted_line_fit(&pts).map(|(b, _, _, _)| Val {
        value: b,
        sem: None,
    })
}

/// The simulation's β against the model's: the difference and the simulation's error.
pub(super) fn beta_gap(sim: Option<Val>, model: Option<Val>) -> String {
    match sim.zip(model) {
        Some((s, m)) => format!(
            "simulation − model = {:.2} ± {:.2}",
            s.value - m.value,
            s.sem.unwrap_or(f64::NAN)
        ),
        None => "no data".into(),
    }
}
