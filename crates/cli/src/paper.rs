//! The paper's figures and quantitative claims from a merged sweep table
//! (docs/reproduction.md): what `granlift reproduce` draws once its sweep is merged, and
//! `granlift plot paper TABLE_DIR --out DIR` on a table merged elsewhere.
//!
//! Points are found by their configuration values in `points.csv` (a = 10, k = 0.8, …), not by
//! grid names, so a user's own preset draws whatever figures its points allow; a figure whose
//! points are absent is skipped and listed in the report. Each figure is written as its data
//! (`NAME.csv`) and its plot (`NAME.svg`, `NAME.png`), named after the paper's LaTeX label
//! (`lift_ratio_a` and `lift_phi_scaled` are not the paper's: the simulated over the theory
//! lift versus a, and the lift with each a's theory scaled by that ratio). The report is
//! written twice: `report.md` beside the figures, `report.html` with them embedded.
//!
//! How the claims are formed (each `{value, sem}`; sems from the spread across runs):
//! - `ratio_a10`, `ratio_a40`: `Σ lift / Σ theory lift` over the interior φ of the grid (the
//!   end points φ = −π/2 and 0 excluded: there both vanish by symmetry), k = 0.8, e = 0.952
//!   (γ_n = 10), the theory at each point's measured ν;
//! - `beta`, `beta_e0608`: the slope of ln⟨L⟩ against ln a by weighted least squares, ⟨L⟩(a)
//!   the mean lift over the interior φ at k = 0.8, weights 1/σ² with σ the error of ln⟨L⟩;
//! - `friction_lift_change`: `Σ lift(friction) / Σ lift(standard) − 1` over the interior φ and
//!   both e at a = 10, k = 0.8, the same points in both sets;
//! - `friction_coulomb_fraction_contacts` / `_steps`: the mean over those friction points of
//!   the fraction of grain–obstacle contacts (each counted once) / contact-steps at the
//!   Coulomb limit.

use crate::cmd::plot::{
    cell_is, field_map, profile_series, snapshot_map, table_chart, Points, ProfileQuantity,
    Quantity,
};
use crate::plot::chart::{weighted_line_fit, Chart, Panels, Series};
use crate::plot::save_both;
use crate::plot::style::{self, Look};
use anyhow::Context;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod layer;

/// The standard contact parameters of the paper (γ_t = 0.1, μ = 1, the guard on).
const STANDARD: [(&str, &str); 3] = [
    ("contact.gamma_t", "0.1"),
    ("contact.mu", "1"),
    ("contact.tangential_guard", "true"),
];
/// The paper's friction variant.
const FRICTION: [(&str, &str); 3] = [
    ("contact.gamma_t", "5000"),
    ("contact.mu", "0.1"),
    ("contact.tangential_guard", "true"),
];
const FRICTION_NOGUARD: [(&str, &str); 3] = [
    ("contact.gamma_t", "5000"),
    ("contact.mu", "0.1"),
    ("contact.tangential_guard", "false"),
];

/// The rows of the table: each physical point once (a point of two grids is one row).
struct Rows {
    pts: Points,
    unique: Vec<usize>,
    /// A point's configuration: the value of every key the table has no column for (the keys
    /// that do not vary in the sweep).
    fixed: Value,
}

impl Rows {
    fn read(table: &Path) -> anyhow::Result<Self> {
        let pts = Points::read(table)?;
        let key: Vec<usize> = pts.axes.iter().filter_map(|a| pts.col(a).ok()).collect();
        let mut seen: Vec<Vec<&str>> = Vec::new();
        let mut unique = Vec::new();
        for (i, r) in pts.rows.iter().enumerate() {
            let k: Vec<&str> = key.iter().map(|&c| r[c].as_str()).collect();
            if !seen.contains(&k) {
                seen.push(k);
                unique.push(i);
            }
        }
        let c = pts.col("point")?;
        let first = pts
            .rows
            .first()
            .with_context(|| format!("{} has no points", table.display()))?;
        let pj = table.join("points").join(&first[c]).join("point.json");
        let v: Value = serde_json::from_str(
            &std::fs::read_to_string(&pj)
                .with_context(|| format!("cannot read {}", pj.display()))?,
        )
        .with_context(|| format!("{} is not JSON", pj.display()))?;
        Ok(Self {
            pts,
            unique,
            fixed: v["config"].clone(),
        })
    }

    /// Whether `row` has `key = value` (a key without a column has the value every point has).
    fn has(&self, row: &[String], key: &str, value: &str) -> bool {
        match self.pts.col(key) {
            Ok(c) => cell_is(&row[c], value),
            Err(_) => {
                let (s, k) = key.split_once('.').unwrap_or((key, ""));
                match &self.fixed[s][k] {
                    Value::Number(n) => n.as_f64().is_some_and(|x| cell_is(&x.to_string(), value)),
                    Value::Bool(b) => b.to_string() == value,
                    Value::String(t) => t == value,
                    _ => false,
                }
            }
        }
    }

    /// The rows with every `key = value`.
    fn select(&self, filters: &[(&str, String)]) -> Vec<&Vec<String>> {
        self.unique
            .iter()
            .map(|&i| &self.pts.rows[i])
            .filter(|r| filters.iter().all(|(k, v)| self.has(r, k, v)))
            .collect()
    }

    fn num(&self, row: &[String], name: &str) -> Option<f64> {
        self.pts.num(row, name)
    }

    /// The point directory of a row.
    fn dir(&self, table: &Path, row: &[String]) -> Option<PathBuf> {
        let c = self.pts.col("point").ok()?;
        Some(table.join("points").join(&row[c]))
    }
}

/// `filters` as owned pairs.
fn with(
    base: &[(&'static str, &'static str)],
    more: &[(&'static str, String)],
) -> Vec<(&'static str, String)> {
    let mut v: Vec<(&'static str, String)> =
        base.iter().map(|(k, v)| (*k, v.to_string())).collect();
    v.extend(more.iter().cloned());
    v
}

/// φ as a string that matches the table's values within rounding.
fn phi(x: f64) -> String {
    format!("{x}")
}

/// The interior φ values of a set of rows (all but the smallest and largest).
fn interior(rows: &Rows, sel: &[&Vec<String>]) -> Vec<f64> {
    let mut phis: Vec<f64> = sel
        .iter()
        .filter_map(|r| rows.num(r, "obstacle.phi"))
        .collect();
    phis.sort_by(f64::total_cmp);
    phis.dedup();
    if phis.len() <= 2 {
        return Vec::new();
    }
    phis[1..phis.len() - 1].to_vec()
}

fn at_phi<'a>(rows: &Rows, sel: &[&'a Vec<String>], p: f64) -> Option<&'a Vec<String>> {
    sel.iter().copied().find(|r| {
        rows.num(r, "obstacle.phi")
            .is_some_and(|v| (v - p).abs() <= 1e-9)
    })
}

/// A value with its standard error.
#[derive(Debug, Clone, Copy)]
struct Val {
    value: f64,
    sem: Option<f64>,
}

fn val_json(v: Option<Val>) -> Value {
    match v {
        Some(v) => json!({"value": v.value, "sem": v.sem}),
        None => json!({"value": null, "sem": null}),
    }
}

/// The theories the measured lift is compared with in `lift_ratio_a` and `lift_phi_scaled`:
/// the column of `points.csv` holding each point's theory lift, and the theory's name in
/// legends. A theory added here gets its series in the first figure and its row of panels
/// in the second.
const THEORIES: [(&str, &str); 1] = [("theory_lift", "dilute theory")];

/// `Σ lift / Σ theory` over the interior φ of the selected rows, the theory's lift from the
/// column `theory`, its relative error that of the point's ν.
fn lift_ratio(rows: &Rows, sel: &[&Vec<String>], theory: &str) -> Option<Val> {
    sum_ratio(rows, sel, |r| {
        let rel_nu = rows
            .num(r, "nu_sem")
            .zip(rows.num(r, "nu"))
            .map(|(s, m)| s / m);
        Some((rows.num(r, theory)?, rel_nu))
    })
}

/// `Σ lift / Σ theory` over the interior φ of the selected rows, `theory(row)` giving a
/// point's theory lift and its relative error; the error of the ratio combines those of the
/// lifts (`lift_sem`) and of the theories as independent. `None` where a point lacks a
/// number, or the theories sum to zero.
fn sum_ratio(
    rows: &Rows,
    sel: &[&Vec<String>],
    theory: impl Fn(&Vec<String>) -> Option<(f64, Option<f64>)>,
) -> Option<Val> {
    let (mut l, mut sl2, mut t, mut st2, mut n) = (0.0, 0.0, 0.0, 0.0, 0);
    for p in interior(rows, sel) {
        let r = at_phi(rows, sel, p)?;
        let (lm, ls) = (rows.num(r, "lift_mean")?, rows.num(r, "lift_sem"));
        let (tl, rel) = theory(r)?;
        l += lm;
        sl2 += ls.unwrap_or(f64::NAN).powi(2);
        t += tl;
        st2 += (tl * rel.unwrap_or(f64::NAN)).powi(2);
        n += 1;
    }
    if n == 0 || t == 0.0 {
        return None;
    }
    let value = l / t;
    let sem = ((sl2.sqrt() / t).powi(2) + (value * st2.sqrt() / t).powi(2)).sqrt();
    Some(Val {
        value,
        sem: sem.is_finite().then_some(sem),
    })
}

/// ⟨L⟩ over the interior φ of the selected rows, and its error.
fn mean_lift(rows: &Rows, sel: &[&Vec<String>]) -> Option<(f64, f64, usize)> {
    let ps = interior(rows, sel);
    let mut v = Vec::new();
    for p in &ps {
        let r = at_phi(rows, sel, *p)?;
        v.push((rows.num(r, "lift_mean")?, rows.num(r, "lift_sem")?));
    }
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    Some((
        v.iter().map(|x| x.0).sum::<f64>() / n,
        v.iter().map(|x| x.1 * x.1).sum::<f64>().sqrt() / n,
        v.len(),
    ))
}

/// The verdict on a value against a range the paper gives: agrees when the value's ±2σ
/// interval reaches the range.
fn verdict(v: Option<Val>, lo: f64, hi: f64) -> String {
    let Some(v) = v else {
        return "no data".into();
    };
    let s = v.sem.unwrap_or(0.0);
    if v.value + 2.0 * s >= lo && v.value - 2.0 * s <= hi {
        "agrees".into()
    } else {
        let gap = if v.value < lo {
            lo - v.value
        } else {
            v.value - hi
        };
        if s > 0.0 {
            format!(
                "differs: {:.2} outside the paper's range, {:.1} standard errors",
                gap,
                gap / s
            )
        } else {
            format!("differs: {gap:.2} outside the paper's range")
        }
    }
}

/// What the figures and claims step produced.
pub struct Outcome {
    /// Figures written (names).
    pub figures: Vec<String>,
    /// Figures skipped, with the reason.
    pub skipped: Vec<String>,
}

/// The e of a γ_n at κ = 50000 as the paper quotes it.
fn e_of(g: f64) -> f64 {
    crate::cmd::plot::paper_e(g).unwrap_or(f64::NAN)
}

/// Appends a chart's points to CSV text: `[panel,]series,x,y,y_sem` rows.
fn series_csv(csv: &mut String, panel: Option<&str>, ch: &Chart) {
    for s in &ch.series {
        for (x, y, e) in &s.points {
            let _ = writeln!(
                csv,
                "{}{},{x},{y},{}",
                panel.map_or(String::new(), |p| format!("{},", crate::csv::text_cell(p))),
                crate::csv::text_cell(&s.label),
                e.map_or(String::new(), |e| e.to_string())
            );
        }
    }
}

/// Writes a chart as NAME.svg/.png and its points as NAME.csv.
fn chart_files(ch: &Chart, out: &Path, name: &str, force: bool) -> anyhow::Result<()> {
    let mut csv = String::from("series,x,y,y_sem\n");
    series_csv(&mut csv, None, ch);
    write_new(&out.join(format!("{name}.csv")), csv.as_bytes(), force)?;
    save_both(ch, &out.join(name), force)
}

fn write_new(path: &Path, bytes: &[u8], force: bool) -> anyhow::Result<()> {
    if path.exists() && !force {
        anyhow::bail!("{} exists (--force replaces it)", path.display());
    }
    crate::files::write_atomic(path, bytes)
}

fn copy_data(src: &Path, dst: &Path, force: bool) -> anyhow::Result<()> {
    let bytes = std::fs::read(src).with_context(|| format!("cannot read {}", src.display()))?;
    write_new(dst, &bytes, force)
}

/// The configuration of the table's first point, less the keys the table has a column for
/// (they vary): `(section.key, value)` in the config's order.
fn params(rows: &Rows) -> Vec<(String, String)> {
    let mut v = Vec::new();
    for (sec, keys) in rows.fixed.as_object().into_iter().flatten() {
        for (k, val) in keys.as_object().into_iter().flatten() {
            let key = format!("{sec}.{k}");
            if rows.pts.col(&key).is_ok() {
                continue;
            }
            let text = match val {
                Value::String(t) => t.clone(),
                other => other.to_string(),
            };
            v.push((key, text));
        }
    }
    v
}

/// Draws every figure the table allows into `out` and writes `report.md`, `report.html` and
/// `claims.json`.
/// `about` describes the run (preset, statistics) for the report.
pub fn figures(table: &Path, out: &Path, about: &str, force: bool) -> anyhow::Result<Outcome> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let rows = Rows::read(table)?;
    let mut done = Vec::new();
    let mut skipped = Vec::new();
    let mut figure = |name: &str, r: anyhow::Result<bool>| -> anyhow::Result<()> {
        match r {
            Ok(true) => done.push(name.to_string()),
            Ok(false) => skipped.push(format!("{name}: its points are not in the table")),
            Err(e) => return Err(e.context(format!("figure {name}"))),
        }
        Ok(())
    };

    // lift_theo_k: the dilute theory, a = 10, ν = 0.196, U = 10, e = 0.952, m = d = 1.
    figure(
        "lift_theo_k",
        (|| {
            let mut ch = Chart::new(
                "Dilute-stream theory (eq. lift_AD): a = 10, ν = 0.196, U = 10, e = 0.952",
                "φ / π (tilt of the major axis from +x, counter-clockwise)",
                "lift [m d per time unit²]",
            );
            ch.zero_line = true;
            let stream = granlift_theory::Stream {
                nu: 0.196,
                u: 10.0,
                m: 1.0,
                d: 1.0,
                e: 0.952,
            };
            for (c, k) in [0.8, 0.5, 0.2].into_iter().enumerate() {
                let mut pts = Vec::new();
                for i in 0..=100 {
                    let p = -PI / 2.0 + PI / 2.0 * i as f64 / 100.0;
                    let f = granlift_theory::dilute_force(
                        &granlift_theory::Obstacle { a: 10.0, k, phi: p },
                        &stream,
                        0.0,
                    )?;
                    pts.push((p / PI, f.lift));
                }
                ch.series
                    .push(Series::solid_curve(format!("k = {k}"), c, pts));
            }
            chart_files(&ch, out, "lift_theo_k", force)?;
            Ok(true)
        })(),
    )?;

    let gammas = [10.0, 100.0];
    // lift_k: a = 10, the three k, both e, with the theory at the measured ν.
    figure(
        "lift_k",
        (|| {
            let sel = rows.select(&with(&STANDARD, &[("obstacle.a", "10".into())]));
            let sel: Vec<&Vec<String>> = sel
                .into_iter()
                .filter(|r| {
                    [0.8, 0.5, 0.2]
                        .iter()
                        .any(|k| rows.has(r, "obstacle.k", &k.to_string()))
                })
                .collect();
            if sel.is_empty() {
                return Ok(false);
            }
            let ch = table_chart(&rows.pts, &sel, "obstacle.phi", "lift", Some("theory_lift"),
            "Lift versus tilt, a = 10 (± one standard error across runs; theory at the measured ν)")?;
            chart_files(&ch, out, "lift_k", force)?;
            Ok(true)
        })(),
    )?;

    // The layer model (docs/theory.md): its table, and lift versus φ beside the simulation
    // and the dilute theory, a = 10 by k and k = 0.8 by a, each e.
    layer::table_csv(&rows, table, out, force)?;
    for (g, tag) in gammas.iter().zip(["", "_e0608"]) {
        let pick = |key: &'static str, v: f64| {
            let more = [
                (key, v.to_string()),
                ("contact.gamma_n", g.to_string()),
                if key == "obstacle.k" {
                    ("obstacle.a", "10".to_string())
                } else {
                    ("obstacle.k", "0.8".to_string())
                },
            ];
            (
                format!("{} = {v}", &key[9..]),
                rows.select(&with(&STANDARD, &more)),
            )
        };
        let by_k: Vec<_> = [0.8, 0.5, 0.2].map(|k| pick("obstacle.k", k)).into();
        let by_a: Vec<_> = [5.0, 10.0, 20.0, 30.0, 40.0]
            .map(|a| pick("obstacle.a", a))
            .into();
        for (name, groups, what) in [("k", by_k, "a = 10"), ("a", by_a, "k = 0.8")] {
            let name = format!("lift_layer_{name}{tag}");
            let title = format!("Lift versus tilt, {what}, e = {}: simulation (± one standard error), dilute theory, layer model", e_of(*g));
            figure(
                &name,
                layer::figure(&rows, table, &groups, &title, &name, out, force),
            )?;
        }
    }

    // lift_phi: k = 0.8, the five a, both e.
    figure(
        "lift_phi",
        (|| {
            let sel = rows.select(&with(&STANDARD, &[("obstacle.k", "0.8".into())]));
            if sel.is_empty() {
                return Ok(false);
            }
            let ch = table_chart(&rows.pts, &sel, "obstacle.phi", "lift", None,
            "Lift versus tilt for the obstacle sizes a, k = 0.8 (± one standard error across runs)")?;
            chart_files(&ch, out, "lift_phi", force)?;
            Ok(true)
        })(),
    )?;

    // lift_vs_a: ⟨L⟩ against a, log–log, with the fitted exponent for each e.
    let mut betas: Vec<Option<Val>> = Vec::new();
    figure(
        "lift_vs_a",
        (|| {
            let mut ch = Chart::new(
            "Mean lift over the interior tilts versus obstacle size, k = 0.8 (log-log, weighted fit)",
            "a [d]",
            "<L> [m d per time unit²]",
        );
            ch.log = true;
            let mut any = false;
            for (c, g) in gammas.iter().enumerate() {
                let mut pts = Vec::new();
                for a in [5.0f64, 10.0, 20.0, 30.0, 40.0] {
                    let sel = rows.select(&with(
                        &STANDARD,
                        &[
                            ("obstacle.k", "0.8".into()),
                            ("obstacle.a", a.to_string()),
                            ("contact.gamma_n", g.to_string()),
                        ],
                    ));
                    if let Some((m, s, _)) = mean_lift(&rows, &sel) {
                        pts.push((a, m, s));
                    }
                }
                let fit_in: Vec<(f64, f64, f64)> = pts
                    .iter()
                    .filter(|p| p.1 > 0.0)
                    .map(|&(a, m, s)| (a.ln(), m.ln(), s / m))
                    .collect();
                let fit = weighted_line_fit(&fit_in);
                betas.push(fit.map(|(b, e, _, _)| Val {
                    value: b,
                    sem: Some(e),
                }));
                if pts.is_empty() {
                    continue;
                }
                any = true;
                let label = format!("e = {}", e_of(*g));
                // e by colour and marker (and the fit's dash pattern) alike.
                let look = Look::grouped(c, c, gammas.len());
                ch.series.push(Series::measured(
                    label.clone(),
                    look,
                    pts.iter().map(|&(a, m, s)| (a, m, Some(s))).collect(),
                ));
                if let Some((b, e, c0, _)) = fit {
                    let (a0, a1) = (pts[0].0, pts[pts.len() - 1].0);
                    ch.series.push(Series::curve(
                        format!("fit: <L> ~ a^({b:.2} ± {e:.2})"),
                        look,
                        [a0, a1]
                            .iter()
                            .map(|&a| (a, (c0 + b * a.ln()).exp()))
                            .collect(),
                    ));
                }
            }
            if !any {
                return Ok(false);
            }
            chart_files(&ch, out, "lift_vs_a", force)?;
            Ok(true)
        })(),
    )?;

    // lift_ratio_a: Σ lift / Σ theory over the interior φ versus a, k = 0.8, each e (marker)
    // and theory (colour), with the paper's values at a = 10 and 40 (the ranges the claims
    // take). lift_phi_scaled: lift versus φ for every a, the theory scaled by that ratio, a
    // panel per e (and theory).
    let sizes = [5.0f64, 10.0, 20.0, 30.0, 40.0];
    let standard_at = |a: f64, g: f64| {
        rows.select(&with(
            &STANDARD,
            &[
                ("obstacle.k", "0.8".into()),
                ("obstacle.a", a.to_string()),
                ("contact.gamma_n", g.to_string()),
            ],
        ))
    };
    figure(
        "lift_ratio_a",
        (|| {
            let mut ch = Chart::new(
                "Simulated over theory lift, Σ lift / Σ theory over the interior tilts, k = 0.8",
                "a [d]",
                "simulation / theory [1]",
            );
            for (ti, (col, name)) in THEORIES.iter().enumerate() {
                for (gi, g) in gammas.iter().enumerate() {
                    let pts: Vec<(f64, f64, Option<f64>)> = sizes
                        .iter()
                        .filter_map(|&a| {
                            lift_ratio(&rows, &standard_at(a, *g), col).map(|v| (a, v.value, v.sem))
                        })
                        .collect();
                    if !pts.is_empty() {
                        ch.series.push(Series::measured(
                            format!("{name}, e = {}", e_of(*g)),
                            Look::grouped(ti, gi, gammas.len()),
                            pts,
                        ));
                    }
                }
            }
            if ch.series.is_empty() {
                return Ok(false);
            }
            // The paper's "factor of 2" at a = 10 and "about 4" at a = 40 (dilute theory,
            // e = 0.952) as the ranges the claims take.
            let mut paper = Series::measured(
                "the paper (dilute theory, e = 0.952)",
                Look {
                    color: 6,
                    marker: Some(style::Marker::Diamond),
                    dash: style::Dash::Solid,
                },
                vec![(10.0, 0.515, Some(0.115)), (40.0, 0.255, Some(0.055))],
            );
            paper.line = false;
            ch.series.push(paper);
            ch.zero_line = true;
            chart_files(&ch, out, "lift_ratio_a", force)?;
            Ok(true)
        })(),
    )?;
    figure(
        "lift_phi_scaled",
        (|| {
            let mut panels = Panels {
                title: "Lift versus tilt, k = 0.8, and the theory scaled by the ratio of lift_ratio_a for each a".into(),
                charts: Vec::new(),
                cols: gammas.len(),
            };
            for (col, name) in THEORIES {
                for g in gammas {
                    let mut ch = Chart::new(
                        format!("e = {}: {name} × (Σ lift / Σ theory at that a)", e_of(g)),
                        "φ / π (tilt of the major axis from +x, counter-clockwise)",
                        "lift [m d per time unit²]",
                    );
                    ch.zero_line = true;
                    ch.size = (760, 600);
                    for (ai, &a) in sizes.iter().enumerate() {
                        let sel = standard_at(a, g);
                        let Some(ratio) = lift_ratio(&rows, &sel, col) else {
                            continue;
                        };
                        let mut sim = Vec::new();
                        let mut theory = Vec::new();
                        for r in &sel {
                            let Some(p) = rows.num(r, "obstacle.phi") else {
                                continue;
                            };
                            if let Some(l) = rows.num(r, "lift_mean") {
                                sim.push((p / PI, l, rows.num(r, "lift_sem")));
                            }
                            if let Some(t) = rows.num(r, col) {
                                theory.push((p / PI, t * ratio.value));
                            }
                        }
                        sim.sort_by(|a, b| a.0.total_cmp(&b.0));
                        theory.sort_by(|a, b| a.0.total_cmp(&b.0));
                        let look = Look::nth(ai);
                        ch.series
                            .push(Series::measured(format!("a = {a}"), look, sim));
                        ch.series.push(Series::curve(
                            format!("{name} × {:.2}, a = {a}", ratio.value),
                            look,
                            theory,
                        ));
                    }
                    if !ch.series.is_empty() {
                        panels.charts.push(ch);
                    }
                }
            }
            if panels.charts.is_empty() {
                return Ok(false);
            }
            let mut csv = String::from("panel,series,x,y,y_sem\n");
            for ch in &panels.charts {
                series_csv(&mut csv, Some(&ch.title), ch);
            }
            write_new(&out.join("lift_phi_scaled.csv"), csv.as_bytes(), force)?;
            save_both(&panels, &out.join("lift_phi_scaled"), force)?;
            Ok(true)
        })(),
    )?;

    // The spatial figures, each from one point's directory.
    let point = |filters: Vec<(&'static str, String)>| -> Option<PathBuf> {
        let sel = rows.select(&filters);
        sel.first().and_then(|r| rows.dir(table, r))
    };
    let spot = |a: f64, k: f64, g: f64, p: f64| {
        point(with(
            &STANDARD,
            &[
                ("obstacle.a", a.to_string()),
                ("obstacle.k", k.to_string()),
                ("contact.gamma_n", g.to_string()),
                ("obstacle.phi", phi(p)),
            ],
        ))
    };
    let snapshot =
        |name: &str, dir: Option<PathBuf>, window: Option<&str>| -> anyhow::Result<bool> {
            let Some(d) = dir.filter(|d| d.join("snapshot.csv").exists()) else {
                return Ok(false);
            };
            let m = snapshot_map(&d, window)?;
            save_both(&m, &out.join(name), force)?;
            copy_data(
                &d.join("snapshot.csv"),
                &out.join(format!("{name}.csv")),
                force,
            )?;
            Ok(true)
        };
    figure(
        "config_4_6",
        snapshot("config_4_6", spot(40.0, 0.8, 10.0, -PI / 4.0), None),
    )?;
    figure(
        "configs_k0.8",
        snapshot("configs_k0.8", spot(10.0, 0.8, 100.0, -PI / 4.0), None),
    )?;
    figure(
        "configs_k0.2",
        snapshot("configs_k0.2", spot(10.0, 0.2, 100.0, -PI / 4.0), None),
    )?;
    let field = |name: &str,
                 dir: Option<PathBuf>,
                 q: Quantity,
                 arrows: bool,
                 window: Option<&str>|
     -> anyhow::Result<bool> {
        let Some(d) = dir.filter(|d| d.join("fields.csv").exists()) else {
            return Ok(false);
        };
        let m = field_map(&d, q, arrows, window)?;
        save_both(&m, &out.join(name), force)?;
        copy_data(
            &d.join("fields.csv"),
            &out.join(format!("{name}.csv")),
            force,
        )?;
        Ok(true)
    };
    figure(
        "vel_fields_e0952",
        field(
            "vel_fields_e0952",
            spot(10.0, 0.8, 10.0, 0.0),
            Quantity::Density,
            true,
            Some("obstacle"),
        ),
    )?;
    figure(
        "vel_fields_e0608",
        field(
            "vel_fields_e0608",
            spot(10.0, 0.8, 100.0, 0.0),
            Quantity::Density,
            true,
            Some("obstacle"),
        ),
    )?;
    figure(
        "rho_f",
        field(
            "rho_f",
            spot(10.0, 0.8, 100.0, -PI / 2.0),
            Quantity::Density,
            false,
            None,
        ),
    )?;

    // coll_ang_prof: a = 10, e = 0.608, k = 0.8 and 0.2, three φ.
    for k in [0.8, 0.2] {
        let name = format!("coll_ang_prof_k{k}");
        figure(
            &name,
            (|| {
                let mut ch = Chart::new(
                    format!(
                        "Angular collision profiles, a = 10, e = {}, k = {k}",
                        e_of(100.0)
                    ),
                    "α [deg] (contact point seen from the centre; 0 = +x, 180 = upstream)",
                    "contacts per step in the bin",
                );
                for (c, p) in [-PI / 2.0, -PI / 4.0, 0.0].into_iter().enumerate() {
                    let Some(d) =
                        spot(10.0, k, 100.0, p).filter(|d| d.join("profiles.csv").exists())
                    else {
                        continue;
                    };
                    let mut s = Series::measured(
                        format!("φ = {}", crate::cmd::plot::pi_fraction(p)),
                        c,
                        profile_series(&d, ProfileQuantity::Contacts)?,
                    );
                    s.markers = false;
                    ch.series.push(s);
                }
                if ch.series.is_empty() {
                    return Ok(false);
                }
                chart_files(&ch, out, &name, force)?;
                Ok(true)
            })(),
        )?;
    }

    // vx_ratio, vy_ratio (k = 0.8, every a) and vx_ratio_k, vy_ratio_k (a = 10, every k).
    // The paper's frame is the mirror image of granlift's (docs/conventions.md): its arc AD,
    // the longer one on which it finds most collisions, is granlift's AC. Its AD/AC ratios are
    // therefore granlift's AC/AD, the inverse of the table's ad_ac columns, drawn here.
    for (name, col, filters, title) in [
        (
            "vx_ratio",
            "ad_ac_mean_vx",
            ("obstacle.k", "0.8"),
            "Paper's AD/AC (granlift's AC/AD) of the contacting grains' mean vx, k = 0.8",
        ),
        (
            "vy_ratio",
            "ad_ac_mean_vy",
            ("obstacle.k", "0.8"),
            "|Paper's AD/AC| (granlift's AC/AD) of the contacting grains' mean vy, k = 0.8",
        ),
        (
            "vx_ratio_k",
            "ad_ac_mean_vx",
            ("obstacle.a", "10"),
            "Paper's AD/AC (granlift's AC/AD) of the contacting grains' mean vx, a = 10",
        ),
        (
            "vy_ratio_k",
            "ad_ac_mean_vy",
            ("obstacle.a", "10"),
            "|Paper's AD/AC| (granlift's AC/AD) of the contacting grains' mean vy, a = 10",
        ),
    ] {
        figure(
            name,
            (|| {
                let sel = rows.select(&with(&STANDARD, &[(filters.0, filters.1.to_string())]));
                if sel.is_empty() {
                    return Ok(false);
                }
                // A table of one quantity: the ratio as `…_mean` (absolute for vy, as the paper).
                let mut pts = Points {
                    header: rows.pts.header.clone(),
                    rows: sel.iter().map(|r| (*r).clone()).collect(),
                    axes: rows.pts.axes.clone(),
                };
                pts.header.push("ratio_mean".into());
                let c = rows.pts.col(col)?;
                for r in &mut pts.rows {
                    let v = r[c].parse::<f64>().ok().filter(|v| *v != 0.0).map(|v| {
                        if col.ends_with("vy") {
                            (1.0 / v).abs()
                        } else {
                            1.0 / v
                        }
                    });
                    r.push(v.map_or(String::new(), |v| v.to_string()));
                }
                let refs: Vec<&Vec<String>> = pts.rows.iter().collect();
                let mut ch = table_chart(&pts, &refs, "obstacle.phi", "ratio", None, title)?;
                ch.y_label = "the paper's AD/AC = granlift's AC/AD [1]".into();
                ch.zero_line = false;
                chart_files(&ch, out, name, force)?;
                Ok(true)
            })(),
        )?;
    }

    // The claims.
    let sel = |a: &str, g: &str, set: &[(&'static str, &'static str)]| {
        rows.select(&with(
            set,
            &[
                ("obstacle.a", a.into()),
                ("obstacle.k", "0.8".into()),
                ("contact.gamma_n", g.into()),
            ],
        ))
    };
    let ratio_a10 = lift_ratio(&rows, &sel("10", "10", &STANDARD), "theory_lift");
    let ratio_a40 = lift_ratio(&rows, &sel("40", "10", &STANDARD), "theory_lift");
    let layer_a10 = layer::ratio(&rows, table, &sel("10", "10", &STANDARD));
    let layer_a40 = layer::ratio(&rows, table, &sel("40", "10", &STANDARD));
    let layer_beta = |g: &str| {
        let by_a: Vec<_> = [5.0, 10.0, 20.0, 30.0, 40.0]
            .map(|a| (a, sel(&a.to_string(), g, &STANDARD)))
            .into();
        layer::beta(&rows, table, &by_a)
    };
    let (layer_beta, layer_beta_e0608) = (layer_beta("10"), layer_beta("100"));
    let (beta, beta_e0608) = (
        betas.first().copied().flatten(),
        betas.get(1).copied().flatten(),
    );
    // Friction: the same interior points of both sets, both e.
    let change = {
        let (mut f, mut s, mut ef, mut es, mut n) = (0.0, 0.0, 0.0, 0.0, 0);
        for g in ["10", "100"] {
            let (fs, ss) = (sel("10", g, &FRICTION), sel("10", g, &STANDARD));
            for p in interior(&rows, &fs) {
                let (Some(a), Some(b)) = (at_phi(&rows, &fs, p), at_phi(&rows, &ss, p)) else {
                    continue;
                };
                let (Some(lf), Some(ls)) = (rows.num(a, "lift_mean"), rows.num(b, "lift_mean"))
                else {
                    continue;
                };
                f += lf;
                s += ls;
                ef += rows.num(a, "lift_sem").unwrap_or(f64::NAN).powi(2);
                es += rows.num(b, "lift_sem").unwrap_or(f64::NAN).powi(2);
                n += 1;
            }
        }
        (n > 0 && s != 0.0).then(|| {
            let r = f / s;
            let sem = r * ((ef.sqrt() / f).powi(2) + (es.sqrt() / s).powi(2)).sqrt();
            Val {
                value: r - 1.0,
                sem: sem.is_finite().then_some(sem.abs()),
            }
        })
    };
    // Over the friction points at the interior φ of the standard grid (the friction grid may
    // hold only those).
    let std_interior = interior(&rows, &sel("10", "10", &STANDARD));
    let coulomb = |set: &[(&'static str, &'static str)], col: &str| -> Option<Val> {
        let mut v = Vec::new();
        for g in ["10", "100"] {
            let fs = sel("10", g, set);
            for &p in &std_interior {
                if let Some(r) = at_phi(&rows, &fs, p) {
                    if let Some(x) = rows.num(r, col) {
                        v.push((x, rows.num(r, &format!("{col}_sem"))));
                    }
                }
            }
        }
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let sem = v
            .iter()
            .map(|x| x.1.map(|s| s * s))
            .sum::<Option<f64>>()
            .map(|s| s.sqrt() / n);
        Some(Val {
            value: v.iter().map(|x| x.0).sum::<f64>() / n,
            sem,
        })
    };
    let cf_contacts = coulomb(&FRICTION, "coulomb_fraction_contacts");
    let cf_steps = coulomb(&FRICTION, "coulomb_fraction");
    let ng_contacts = coulomb(&FRICTION_NOGUARD, "coulomb_fraction_contacts");
    let ng_steps = coulomb(&FRICTION_NOGUARD, "coulomb_fraction");

    let beta_vs = beta.zip(beta_e0608).map(|(a, b)| Val {
        value: b.value - a.value,
        sem: a.sem.zip(b.sem).map(|(x, y)| x.hypot(y)),
    });
    let claims: Vec<(&str, Option<Val>, &str, String)> = vec![
        (
            "ratio_a10",
            ratio_a10,
            "sim/theory ≈ 0.5 (\"overestimates ... by roughly a factor of 2\"; taken as 0.40–0.63)",
            verdict(ratio_a10, 0.40, 0.63),
        ),
        (
            "ratio_a40",
            ratio_a40,
            "sim/theory ≈ 0.25 (\"for a = 40 the factor is about 4\"; taken as 0.20–0.31)",
            verdict(ratio_a40, 0.20, 0.31),
        ),
        (
            "beta",
            beta,
            "<L> ~ a^0.78(2) (taken as 0.74–0.82, 2σ)",
            verdict(beta, 0.74, 0.82),
        ),
        (
            "beta_e0608",
            beta_e0608,
            "grows faster with a than for e = 0.952: beta_e0608 − beta > 0",
            match beta_vs {
                Some(d) => format!(
                    "{} (beta_e0608 − beta = {:.2} ± {:.2})",
                    if d.value - 2.0 * d.sem.unwrap_or(0.0) > 0.0 {
                        "agrees"
                    } else if d.value > 0.0 {
                        "agrees in sign, within 2σ of none"
                    } else {
                        "differs"
                    },
                    d.value,
                    d.sem.unwrap_or(f64::NAN)
                ),
                None => "no data".into(),
            },
        ),
        (
            "friction_lift_change",
            change,
            "lift reduced by 5 % to 10 % (−0.10 to −0.05)",
            verdict(change, -0.10, -0.05),
        ),
        (
            "friction_coulomb_fraction_contacts",
            cf_contacts,
            "about 99.5 % of contacts reach the Coulomb limit (taken as 0.99–1)",
            verdict(cf_contacts, 0.99, 1.0),
        ),
        (
            "friction_coulomb_fraction_steps",
            cf_steps,
            "not a claim of the paper (it counts contacts): reported for comparison",
            "—".into(),
        ),
        (
            "layer_ratio_a10",
            layer_a10,
            "not a claim of the paper: sim/layer model (docs/theory.md), 1 is agreement",
            layer::verdict(layer_a10),
        ),
        (
            "layer_ratio_a40",
            layer_a40,
            "not a claim of the paper: sim/layer model (docs/theory.md), 1 is agreement",
            layer::verdict(layer_a40),
        ),
        (
            "layer_beta",
            layer_beta,
            "not a claim of the paper: β of the layer model's <L> ∝ a^β (no error: the model has no noise), e = 0.952, against `beta`",
            layer::beta_gap(beta, layer_beta),
        ),
        (
            "layer_beta_e0608",
            layer_beta_e0608,
            "not a claim of the paper: as `layer_beta`, e = 0.608, against `beta_e0608`",
            layer::beta_gap(beta_e0608, layer_beta_e0608),
        ),
    ];
    let mut doc = serde_json::Map::new();
    for (k, v, paper, verdict) in &claims {
        let mut o = val_json(*v);
        o["paper"] = json!(paper);
        o["verdict"] = json!(verdict);
        doc.insert(k.to_string(), o);
    }
    doc.insert(
        "friction_coulomb_fraction_contacts_noguard".into(),
        val_json(ng_contacts),
    );
    doc.insert(
        "friction_coulomb_fraction_steps_noguard".into(),
        val_json(ng_steps),
    );
    write_new(
        &out.join("claims.json"),
        (serde_json::to_string_pretty(&Value::Object(doc))? + "\n").as_bytes(),
        force,
    )?;

    // The report.
    // Two significant digits of the error, and the value to the same decimal.
    let fmt = |v: Option<Val>| match v {
        Some(Val {
            value,
            sem: Some(s),
        }) if s > 0.0 => {
            let d = ((-s.log10()).floor() as i64 + 1).clamp(3, 8) as usize;
            format!("{value:.d$} ± {s:.d$}")
        }
        Some(Val {
            value,
            sem: Some(s),
        }) => format!("{value:.3} ± {s:.3}"),
        Some(Val { value, sem: None }) => format!("{value:.3} (no error: too few runs)"),
        None => "no data".into(),
    };
    let mut md = String::new();
    let _ = writeln!(md, "# The paper's claims, reproduced\n");
    let _ = writeln!(md, "{about}\n");
    let _ = writeln!(md, "Figures, their data (CSV) and the merged table (`{}`) are beside this report; how each number below is formed is in docs/reproduction.md. Errors are one standard error, from the spread of the independent runs of each point.\n", table.display());
    let _ = writeln!(
        md,
        "| claim | the paper | granlift | verdict |\n|---|---|---|---|"
    );
    for (k, v, paper, verdict) in &claims {
        let _ = writeln!(md, "| `{k}` | {paper} | {} | {verdict} |", fmt(*v));
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "## Friction, contacts and the guard\n");
    let _ = writeln!(md, "The paper counts *contacts* that reach the Coulomb limit; granlift counts both contacts (each once, from its first step to its last, at the limit on at least one step) and contact-steps. With γ_t = 5000 the viscous friction γ_t m Δt = 5 exceeds the grain's tangential effective mass m_t = m/3: `contact.tangential_guard` (on by default) then caps friction at m_t |v_t|/Δt so that it cannot reverse the sliding within one step, and a contact held by that cap is not at the Coulomb limit. With the guard off (LAMMPS `gran/hooke`), the viscous force is capped by Coulomb alone:\n");
    let _ = writeln!(md, "| friction set | contacts at the Coulomb limit | contact-steps at the Coulomb limit |\n|---|---|---|");
    let _ = writeln!(
        md,
        "| γ_t = 5000, μ = 0.1, guard on | {} | {} |",
        fmt(cf_contacts),
        fmt(cf_steps)
    );
    let _ = writeln!(
        md,
        "| γ_t = 5000, μ = 0.1, guard off | {} | {} |\n",
        fmt(ng_contacts),
        fmt(ng_steps)
    );
    let _ = writeln!(md, "## Figures\n");
    for f in &done {
        let _ = writeln!(
            md,
            "- `{f}`: ![{f}]({f}.png) ([svg]({f}.svg), [data]({f}.csv))"
        );
    }
    for s in &skipped {
        let _ = writeln!(md, "- skipped: {s}");
    }
    write_new(&out.join("report.md"), md.as_bytes(), force)?;

    // The same on one page, the figures embedded.
    let mut figs = Vec::new();
    for f in &done {
        let p = out.join(format!("{f}.png"));
        figs.push((
            f.clone(),
            std::fs::read(&p).with_context(|| format!("cannot read {}", p.display()))?,
        ));
    }
    let page = crate::html::Page {
        title: "The paper's claims, reproduced",
        about,
        params: params(&rows),
        claims: claims
            .iter()
            .map(|(k, v, paper, verdict)| crate::html::Claim {
                key: k.to_string(),
                paper: paper.to_string(),
                value: fmt(*v),
                verdict: verdict.clone(),
            })
            .collect(),
        tables: vec![crate::html::Table {
            heading: "Friction, contacts and the guard".into(),
            text: "The fraction of grain–obstacle contacts (each counted once) and of contact-steps at the Coulomb limit, with the tangential guard on (the default) and off (LAMMPS gran/hooke); report.md says why they differ.".into(),
            columns: vec![
                "friction set".into(),
                "contacts at the Coulomb limit".into(),
                "contact-steps at the Coulomb limit".into(),
            ],
            rows: vec![
                vec!["γ_t = 5000, μ = 0.1, guard on".into(), fmt(cf_contacts), fmt(cf_steps)],
                vec!["γ_t = 5000, μ = 0.1, guard off".into(), fmt(ng_contacts), fmt(ng_steps)],
            ],
        }],
        figures: figs,
        skipped: skipped.clone(),
    };
    write_new(
        &out.join("report.html"),
        crate::html::page(&page).as_bytes(),
        force,
    )?;
    Ok(Outcome {
        figures: done,
        skipped,
    })
}
