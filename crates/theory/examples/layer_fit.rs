//! The fit of the layer model's constants (docs/theory.md, "Layer model"): a grid search over
//! the centrifugal fraction λ, the stream-escape coefficient `c` and the thin-layer escape
//! coefficient `c_h` (the packing fraction fixed at [`RANDOM_CLOSE_PACKING`]), minimising the
//! mean of `ln²(sim/model)` of lift and drag over the fit set, with [`layer_force`] itself.
//!
//! Input: a `layer.csv` written by `granlift plot paper TABLE --out DIR` (or `granlift
//! reproduce`), whose columns give each point's geometry, free-stream area fraction, the
//! model's other inputs (`u`, `e`, `e_grains`, `mu_wall`) and the simulated lift and drag.
//! The fit set is the points whose name starts with the prefix given (default `k/`: the
//! a = 10 series of the quick preset, every k, both restitutions); every other point is held
//! out. Only the interior tilts count (φ strictly between −π/2 and 0), and the points of the
//! quick preset's `friction-noguard` grid are left out (a check of the integrator's tangential
//! guard, not another physical point: docs/theory.md counts 48 interior points without them).
//!
//! ```text
//! cargo run --release -p granlift-theory --example layer_fit -- DIR/layer.csv [PREFIX]
//! ```
//!
//! Prints each grid point's rms of ln(sim/model) on the fit set, the best five with their
//! counts within 10 % (lift, drag) on the held-out points and on all, and the constants in
//! use (`LayerConstants::FITTED`) for comparison.

use granlift_theory::{layer_force, Layer, LayerConstants, Obstacle, Stream, RANDOM_CLOSE_PACKING};

/// One interior point of the table: the model's inputs and the simulated forces.
struct Point {
    name: String,
    obstacle: Obstacle,
    stream: Stream,
    layer: Layer,
    lift: f64,
    drag: f64,
}

/// The fields of one CSV line (double-quoted fields may hold commas and doubled quotes).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn read(path: &str) -> Result<Vec<Point>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text.lines();
    let head = fields(lines.next().ok_or(format!("{path}: empty"))?);
    let col = |name: &str| {
        head.iter().position(|h| h == name).ok_or(format!(
            "{path}: no column `{name}` (a layer.csv of this version?)"
        ))
    };
    let cols = [
        "point",
        "a",
        "k",
        "phi",
        "nu_free",
        "u",
        "e",
        "e_grains",
        "mu_wall",
        "lift_mean",
        "drag_mean",
    ]
    .map(col);
    let mut c = [0usize; 11];
    for (i, r) in cols.into_iter().enumerate() {
        c[i] = r?;
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate() {
        let f = fields(line);
        let num = |i: usize| -> Result<f64, String> {
            f.get(c[i]).and_then(|v| v.parse().ok()).ok_or(format!(
                "{path}: line {}: column `{}` is not a number",
                n + 2,
                head[c[i]]
            ))
        };
        let phi = num(3)?;
        if !(phi > -0.5 * std::f64::consts::PI + 1e-9 && phi < -1e-9)
            || f[c[0]].starts_with("friction-noguard/")
        {
            continue;
        }
        out.push(Point {
            name: f[c[0]].clone(),
            obstacle: Obstacle {
                a: num(1)?,
                k: num(2)?,
                phi,
            },
            stream: Stream {
                nu: num(4)?,
                u: num(5)?,
                m: 1.0,
                d: 1.0,
                e: num(6)?,
            },
            layer: Layer {
                e_grains: num(7)?,
                mu: num(8)?,
                ..Layer::PAPER
            },
            lift: num(9)?,
            drag: num(10)?,
        });
    }
    Ok(out)
}

/// (sim/model of the lift, of the drag) at each point with these constants.
fn ratios(points: &[&Point], constants: LayerConstants) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| {
            let layer = Layer {
                constants,
                ..p.layer
            };
            let f = layer_force(&p.obstacle, &p.stream, &layer)
                .expect("the table's inputs are in range");
            (p.lift / f.lift, p.drag / f.drag)
        })
        .collect()
}

fn rms_log(r: &[(f64, f64)]) -> f64 {
    (r.iter()
        .map(|(l, d)| l.ln().powi(2) + d.ln().powi(2))
        .sum::<f64>()
        / (2 * r.len()) as f64)
        .sqrt()
}

fn within(r: &[(f64, f64)]) -> (usize, usize) {
    let ok = |x: f64| (x - 1.0).abs() <= 0.1;
    (
        r.iter().filter(|x| ok(x.0)).count(),
        r.iter().filter(|x| ok(x.1)).count(),
    )
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: layer_fit LAYER_CSV [PREFIX]")?;
    let prefix = args.get(2).map_or("k/", String::as_str);
    let points = read(path)?;
    let (fit, held): (Vec<&Point>, Vec<&Point>) =
        points.iter().partition(|p| p.name.starts_with(prefix));
    if fit.is_empty() {
        return Err(format!("no interior point's name starts with {prefix:?}"));
    }
    let all: Vec<&Point> = points.iter().collect();
    println!(
        "fit set: {} interior points named {prefix}*; held out: {}",
        fit.len(),
        held.len()
    );
    let constants = |lam: f64, c: f64, ch: f64| LayerConstants {
        centrifugal: lam,
        escape: Some(c),
        thin: Some(ch),
        packing: Some(RANDOM_CLOSE_PACKING),
    };
    // The two stages of the search of docs/theory.md: a coarse grid, then a finer one.
    let mut grid = Vec::new();
    for (lams, chs, cs) in [
        (
            &[0.2, 0.3, 0.4, 0.5][..],
            &[1.0, 2.0, 4.0, 8.0][..],
            &[3.0, 4.0, 6.0][..],
        ),
        (&[0.25, 0.3, 0.35], &[1.5, 2.0, 3.0], &[3.5, 4.0, 5.0]),
    ] {
        for &lam in lams {
            for &ch in chs {
                for &c in cs {
                    let rms = rms_log(&ratios(&fit, constants(lam, c, ch)));
                    println!("λ = {lam:<5} c_h = {ch:<4} c = {c:<4} rms ln(sim/model) on the fit set {rms:.4}");
                    grid.push((rms, lam, c, ch));
                }
            }
        }
    }
    grid.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!("best five (counts within 10 %: lift, drag):");
    for &(rms, lam, c, ch) in grid.iter().take(5) {
        let k = constants(lam, c, ch);
        let (h, a) = (within(&ratios(&held, k)), within(&ratios(&all, k)));
        println!(
            "  λ = {lam}, c = {c}, c_h = {ch}: rms {rms:.4}; held out {}/{} lift, {}/{} drag; all {}/{} lift, {}/{} drag",
            h.0, held.len(), h.1, held.len(), a.0, all.len(), a.1, all.len()
        );
    }
    let f = LayerConstants::FITTED;
    let (h, a) = (within(&ratios(&held, f)), within(&ratios(&all, f)));
    println!(
        "in use (LayerConstants::FITTED: λ = {}, c = {:?}, c_h = {:?}): rms {:.4} on the fit set; held out {}/{} lift, {}/{} drag; all {}/{} lift, {}/{} drag",
        f.centrifugal, f.escape, f.thin, rms_log(&ratios(&fit, f)),
        h.0, held.len(), h.1, held.len(), a.0, all.len(), a.1, all.len()
    );
    Ok(())
}
