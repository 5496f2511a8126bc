//! `granlift plot`: plots of single runs, merged grid points and sweep tables (docs/cli.md).
//!
//! A *run directory* is what `granlift run` writes (or `DIR/runs/NAME/` of a sweep); a
//! *point directory* is `TABLE_DIR/points/[GRID/]NAME/` of a merged sweep, with the fields and
//! profiles averaged over the point's runs; a *table directory* is what `granlift sweep merge`
//! writes. Without `--out`, a plot is written next to its data as `plot-KIND[-QUANTITY].svg`
//! and `.png`; with it, to that one file (SVG or PNG by the extension). Existing files are
//! kept unless `--force`.

use crate::csv::read_table;
use crate::export::outline;
use crate::plot::chart::{Chart, Series};
use crate::plot::map::{Layer, Map};
use crate::plot::style::Look;
use crate::plot::{save, save_both};
use anyhow::{bail, Context};
use clap::{Args, Subcommand, ValueEnum};
use granlift_engine::config::ObstacleShape;
use granlift_engine::Config;
use granlift_geom::Obstacle as _;
use granlift_sweep::ensemble::Table;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `granlift plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    #[command(subcommand)]
    kind: Kind,
}

#[derive(Debug, Subcommand)]
enum Kind {
    /// Lift versus a swept key (default φ) from a merged table, one series per combination of
    /// the other axes, with error bars (± one standard error across runs) and the theory at
    /// the measured ν dashed.
    Lift(LiftArgs),
    /// A field (density, area fraction, mean velocity components or speed) over its bins, with
    /// the obstacle outline; optionally velocity arrows.
    Field(FieldArgs),
    /// Angular collision profiles versus α (contacts per step, or the contacting grains' mean
    /// velocity or force).
    Profiles(ProfilesArgs),
    /// The grains of the final snapshot (`output.snapshot = true`), coloured by speed, with
    /// the obstacle and its points A, B, C, D.
    Snapshot(SnapshotArgs),
    /// The force on the obstacle, block by block (forces.csv), versus time.
    Forces(OutArgs),
    /// Every figure of the paper that a merged table allows, with report.md and claims.json
    /// (what `granlift reproduce` draws; for a table merged from several machines).
    Paper(PaperArgs),
}

#[derive(Debug, Args)]
struct PaperArgs {
    /// Table directory (`granlift sweep merge --out`).
    table: PathBuf,
    /// Output directory of the figures, report.md and claims.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Replace existing files.
    #[arg(long)]
    force: bool,
}

/// Output flags shared by every plot.
#[derive(Debug, Args)]
struct OutArgs {
    /// Run or point directory.
    dir: PathBuf,
    /// Output file, `.svg` or `.png` [default: DIR/plot-KIND.svg and .png].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Replace existing files.
    #[arg(long)]
    force: bool,
}

#[derive(Debug, Args)]
struct LiftArgs {
    /// Table directory (`granlift sweep merge --out`).
    table: PathBuf,
    /// The key on the horizontal axis (an axis of the sweep).
    #[arg(long, default_value = "obstacle.phi")]
    x: String,
    /// Only the points of these grids (repeatable).
    #[arg(long = "grid", value_name = "NAME")]
    grids: Vec<String>,
    /// Only the points where KEY has VALUE (repeatable), e.g. `--where obstacle.a=10`.
    #[arg(long = "where", value_name = "KEY=VALUE")]
    filters: Vec<String>,
    /// Output file, `.svg` or `.png` [default: TABLE/plot-lift.svg and .png].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Replace existing files.
    #[arg(long)]
    force: bool,
}

/// A field quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Quantity {
    /// Grains per unit area.
    Density,
    /// Area fraction.
    AreaFraction,
    /// Mean vx of the grains in a bin.
    Vx,
    /// Mean vy.
    Vy,
    /// Speed of the mean velocity.
    Speed,
}

#[derive(Debug, Args)]
struct FieldArgs {
    #[command(flatten)]
    out: OutArgs,
    /// What to colour the bins by.
    #[arg(long, value_enum, default_value_t = Quantity::Density)]
    quantity: Quantity,
    /// Draw the mean velocity as arrows.
    #[arg(long)]
    arrows: bool,
    /// `box` (all), `obstacle` (a square of 3a around it) or `X0,X1,Y0,Y1` [default: box].
    #[arg(long, value_name = "WINDOW", allow_hyphen_values = true)]
    window: Option<String>,
}

/// A profile quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProfileQuantity {
    /// Contacts per step in each α bin.
    Contacts,
    /// Mean vx of the contacting grains.
    Vx,
    /// Mean vy of the contacting grains.
    Vy,
    /// Mean normal force per contact.
    Fn,
}

#[derive(Debug, Args)]
struct ProfilesArgs {
    #[command(flatten)]
    out: OutArgs,
    /// What to plot versus α.
    #[arg(long, value_enum, default_value_t = ProfileQuantity::Contacts)]
    quantity: ProfileQuantity,
}

#[derive(Debug, Args)]
struct SnapshotArgs {
    #[command(flatten)]
    out: OutArgs,
    /// `box` (all), `obstacle` (a square of 3a around it) or `X0,X1,Y0,Y1` [default: box].
    #[arg(long, value_name = "WINDOW", allow_hyphen_values = true)]
    window: Option<String>,
}

/// The configuration of a run directory (summary.json) or a point directory (point.json).
pub fn config_of(dir: &Path) -> anyhow::Result<Config> {
    Ok(run_file_of(dir)?.engine)
}

/// The file `name` of a run or point directory, refused with the `[output]` switch that
/// turns it on where the run was made without it.
fn output_file(dir: &Path, name: &str) -> anyhow::Result<std::path::PathBuf> {
    let file = dir.join(name);
    if file.exists() {
        return Ok(file);
    }
    let out = run_file_of(dir)?.output;
    let off = match name {
        "forces.csv" => (!out.forces).then_some("output.forces"),
        "fields.csv" => (!out.fields).then_some("output.fields"),
        "profiles.csv" => (!out.profiles).then_some("output.profiles"),
        "snapshot.csv" => (!out.snapshot).then_some("output.snapshot"),
        _ => None,
    };
    match off {
        Some(key) => bail!(
            "{} has no {name}: the run was made with {key} = false; run it again with --set {key}=true",
            dir.display()
        ),
        None => Ok(file),
    }
}

/// The run file (configuration and output switches) of a run or point directory.
fn run_file_of(dir: &Path) -> anyhow::Result<granlift_runfile::RunFile> {
    for (file, key) in [("summary.json", "config"), ("point.json", "config")] {
        let p = dir.join(file);
        if p.exists() {
            let text = std::fs::read_to_string(&p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("{} is not JSON", p.display()))?;
            return granlift_runfile::RunFile::from_value(v[key].clone())
                .with_context(|| format!("the configuration in {}", p.display()));
        }
    }
    bail!(
        "{} is neither a run directory (summary.json) nor a point directory (point.json)",
        dir.display()
    )
}

/// A window of the box: `box`, `obstacle` (1.5 times the obstacle's circumscribed circle,
/// plus d) or `X0,X1,Y0,Y1`.
pub fn window_of(cfg: &Config, spec: Option<&str>) -> anyhow::Result<(f64, f64, f64, f64)> {
    let w = window_spec(cfg, spec)?;
    // The map's height follows the window's aspect: bounded, so that a sliver of a window
    // is refused, not drawn as an image of millions of pixels.
    let aspect = (w.3 - w.2) / (w.1 - w.0);
    if !(1.0 / MAX_ASPECT..=MAX_ASPECT).contains(&aspect) {
        bail!(
            "--window {}: its height over its width is {aspect:.3e}, beyond 1/{MAX_ASPECT} … {MAX_ASPECT}: give a window closer to square (X0,X1,Y0,Y1)",
            spec.unwrap_or("box")
        );
    }
    Ok(w)
}

/// The largest height-over-width (and width-over-height) of a map's window.
const MAX_ASPECT: f64 = 20.0;

fn window_spec(cfg: &Config, spec: Option<&str>) -> anyhow::Result<(f64, f64, f64, f64)> {
    let (lx, ly) = (cfg.system.lx, cfg.system.ly);
    match spec.unwrap_or("box") {
        "box" => Ok((0.0, lx, 0.0, ly)),
        "obstacle" => {
            let Some(shape) = cfg.obstacle_shape()? else {
                anyhow::bail!("--window obstacle: the run has no obstacle (obstacle.enabled = false); give `box` or X0,X1,Y0,Y1");
            };
            let r = shape.circumradius();
            let (cx, cy, h) = (0.5 * lx, 0.5 * ly, 1.5 * r + 1.0);
            Ok((
                (cx - h).max(0.0),
                (cx + h).min(lx),
                (cy - h).max(0.0),
                (cy + h).min(ly),
            ))
        }
        s => {
            let v: Vec<f64> = s
                .split(',')
                .map(|p| p.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    anyhow::anyhow!("--window `{s}`: expected box, obstacle or X0,X1,Y0,Y1")
                })?;
            if v.len() != 4 || !v.iter().all(|x| x.is_finite()) || v[1] <= v[0] || v[3] <= v[2] {
                bail!("--window `{s}`: expected X0,X1,Y0,Y1 with X0 < X1, Y0 < Y1");
            }
            // A window that misses the box would draw an empty map without a word.
            if v[1] <= 0.0 || v[0] >= lx || v[3] <= 0.0 || v[2] >= ly {
                bail!(
                    "--window `{s}` lies outside the box [0, {lx}] x [0, {ly}] (system.lx, system.ly): nothing to draw; give a window that overlaps it, or `box`"
                );
            }
            Ok((v[0], v[1], v[2], v[3]))
        }
    }
}

fn column(t: &Table, name: &str, file: &Path) -> anyhow::Result<usize> {
    t.header
        .iter()
        .position(|h| h == name)
        .with_context(|| format!("{} has no column `{name}`", file.display()))
}

/// An outline (closed polyline) and labelled points.
type Decorations = (Vec<(f64, f64)>, Vec<(String, f64, f64)>);

/// The obstacle's outline and, for the ellipse, its labelled points A, B, C, D.
fn decorations(cfg: &Config) -> anyhow::Result<Decorations> {
    Ok(match cfg.obstacle_shape()? {
        Some(s) => {
            let pts = match s.as_ellipse() {
                Some(e) => {
                    let p = e.extremal_points();
                    [("A", p.a), ("B", p.b), ("C", p.c), ("D", p.d)]
                        .into_iter()
                        .map(|(n, q)| (n.to_string(), q.x, q.y))
                        .collect()
                }
                None => Vec::new(),
            };
            (outline(&s, 360), pts)
        }
        None => (Vec::new(), Vec::new()),
    })
}

/// A short description of a configuration for titles.
pub fn describe(cfg: &Config) -> String {
    let o = &cfg.obstacle;
    let e = match (cfg.contact.kappa, cfg.gamma_n()) {
        (50_000.0, Ok(g)) => paper_e(g).unwrap_or(f64::NAN),
        (k, Ok(g)) => granlift_contact::restitution::restitution(
            k,
            g,
            0.5,
            granlift_contact::restitution::RestitutionFormula::Approx,
            false,
        )
        .map_or(f64::NAN, |e| (e * 1000.0).round() / 1000.0),
        _ => f64::NAN,
    };
    let shape = match o.shape {
        ObstacleShape::Ellipse => String::new(),
        other => format!("{}, ", other.name()),
    };
    let axes = if o.shape.uses_axes() {
        format!("a = {}, k = {}, ", o.a, o.k)
    } else {
        String::new()
    };
    format!("{shape}{axes}φ = {}, e = {e}", pi_fraction(o.phi))
}

/// An angle as a fraction of π where it is a multiple of π/120 (`−π/4`, `−3π/8`, `0`),
/// else in units of π to three decimals.
pub fn pi_fraction(x: f64) -> String {
    let n = x / PI * 120.0;
    if (n - n.round()).abs() > 1e-6 {
        return format!("{:.3}π", x / PI);
    }
    let n = n.round() as i64;
    if n == 0 {
        return "0".into();
    }
    let gcd = |mut a: i64, mut b: i64| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a.abs()
    };
    let g = gcd(n, 120);
    let (p, q) = (n / g, 120 / g);
    let sign = if p < 0 { "−" } else { "" };
    let num = if p.abs() == 1 {
        "π".to_string()
    } else {
        format!("{}π", p.abs())
    };
    if q == 1 {
        format!("{sign}{num}")
    } else {
        format!("{sign}{num}/{q}")
    }
}

/// The map of a field of a run or point directory.
pub fn field_map(
    dir: &Path,
    quantity: Quantity,
    arrows: bool,
    window: Option<&str>,
) -> anyhow::Result<Map> {
    let cfg = config_of(dir)?;
    let file = output_file(dir, "fields.csv")?;
    let t = read_table(&file)?;
    let c = |n: &str| column(&t, n, &file);
    let (ix, iy, dens, af, vx, vy) = (
        c("ix")?,
        c("iy")?,
        c("number_density")?,
        c("area_fraction")?,
        c("mean_vx")?,
        c("mean_vy")?,
    );
    let nx = t.rows.iter().filter_map(|r| r[ix]).fold(0.0f64, f64::max) as usize + 1;
    let ny = t.rows.iter().filter_map(|r| r[iy]).fold(0.0f64, f64::max) as usize + 1;
    if nx * ny != t.rows.len() {
        bail!(
            "{}: {} rows for {nx} x {ny} bins",
            file.display(),
            t.rows.len()
        );
    }
    let (w, h) = (cfg.system.lx / nx as f64, cfg.system.ly / ny as f64);
    let values: Vec<Option<f64>> = t
        .rows
        .iter()
        .map(|r| match quantity {
            Quantity::Density => r[dens],
            Quantity::AreaFraction => r[af],
            Quantity::Vx => r[vx],
            Quantity::Vy => r[vy],
            Quantity::Speed => r[vx].zip(r[vy]).map(|(a, b)| a.hypot(b)),
        })
        .collect();
    let window = window_of(&cfg, window)?;
    // About 28 arrows across the window, each the mean velocity of its bin.
    let mut list = Vec::new();
    if arrows {
        let stride = (((window.1 - window.0) / w / 28.0).round() as usize).max(1);
        for r in t.rows.iter() {
            let (Some(i), Some(j), Some(u), Some(v)) = (r[ix], r[iy], r[vx], r[vy]) else {
                continue;
            };
            let (i, j) = (i as usize, j as usize);
            if i % stride == stride / 2 && j % stride == stride / 2 {
                list.push(((i as f64 + 0.5) * w, (j as f64 + 0.5) * h, u, v));
            }
        }
    }
    let (outline, points) = decorations(&cfg)?;
    let (what, unit) = match quantity {
        Quantity::Density => ("Density", "[grains per d²]"),
        Quantity::AreaFraction => ("Area fraction", "[1]"),
        Quantity::Vx => ("Mean vx", "[d per time unit]"),
        Quantity::Vy => ("Mean vy", "[d per time unit]"),
        Quantity::Speed => ("Mean speed", "[d per time unit]"),
    };
    let label = unit;
    Ok(Map {
        title: format!(
            "{what} {unit}{}: {}",
            if arrows { " and mean velocity" } else { "" },
            describe(&cfg)
        ),
        window,
        layer: Layer::Field {
            nx,
            w,
            h,
            values,
            label: label.into(),
            arrows: list,
        },
        outline,
        points: if arrows { Vec::new() } else { points },
        width: 640,
    })
}

/// The grains of a snapshot.
pub fn snapshot_map(dir: &Path, window: Option<&str>) -> anyhow::Result<Map> {
    let cfg = config_of(dir)?;
    let file = output_file(dir, "snapshot.csv")?;
    if !file.exists() {
        bail!(
            "{} has no snapshot.csv (run with --set output.snapshot=true)",
            dir.display()
        );
    }
    let t = read_table(&file)?;
    let c = |n: &str| column(&t, n, &file);
    let (x, y, vx, vy) = (c("x")?, c("y")?, c("vx")?, c("vy")?);
    let grains = t
        .rows
        .iter()
        .filter_map(|r| Some((r[x]?, r[y]?, r[vx]?.hypot(r[vy]?))))
        .collect();
    let (outline, points) = decorations(&cfg)?;
    Ok(Map {
        title: format!(
            "Grains coloured by speed [d per time unit]: {}",
            describe(&cfg)
        ),
        window: window_of(&cfg, window)?,
        layer: Layer::Grains(grains),
        outline,
        points,
        // At least 4.5 pixels per d, so that a grain is a dot of 2 pixels or more.
        width: (cfg.system.lx * 4.5).clamp(700.0, 1000.0) as u32,
    })
}

/// Degrees of an angle in radians.
fn deg(x: f64) -> f64 {
    x * 180.0 / PI
}

/// One profile series of a run or point directory: `(α at the bin centre [deg, 0–360], value)`.
pub fn profile_series(
    dir: &Path,
    q: ProfileQuantity,
) -> anyhow::Result<Vec<(f64, f64, Option<f64>)>> {
    let file = output_file(dir, "profiles.csv")?;
    let t = read_table(&file)?;
    let c = |n: &str| column(&t, n, &file);
    let (lo, hi) = (c("alpha_lo")?, c("alpha_hi")?);
    let col = c(match q {
        ProfileQuantity::Contacts => "contacts_per_step",
        ProfileQuantity::Vx => "mean_vx",
        ProfileQuantity::Vy => "mean_vy",
        ProfileQuantity::Fn => "mean_fn",
    })?;
    // α in [0°, 360°), so that the upstream face (α near 180°) is in one piece.
    let mut pts: Vec<(f64, f64, Option<f64>)> = t
        .rows
        .iter()
        .filter_map(|r| {
            Some((
                deg(0.5 * (r[lo]? + r[hi]?)).rem_euclid(360.0),
                r[col]?,
                None,
            ))
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(pts)
}

/// The label of a profile quantity, with units.
pub fn profile_label(q: ProfileQuantity) -> &'static str {
    match q {
        ProfileQuantity::Contacts => "contacts per step in the bin",
        ProfileQuantity::Vx => "mean vx of contacting grains [d per time unit]",
        ProfileQuantity::Vy => "mean vy of contacting grains [d per time unit]",
        ProfileQuantity::Fn => "mean normal force per contact [m d per time unit²]",
    }
}

/// The profile chart of one run or point directory.
pub fn profile_chart(dir: &Path, q: ProfileQuantity) -> anyhow::Result<Chart> {
    let cfg = config_of(dir)?;
    let mut ch = Chart::new(
        format!("Angular collision profile: {}", describe(&cfg)),
        "α [deg] (contact point seen from the centre; 0 = +x, 180 = upstream)",
        profile_label(q),
    );
    let pts = profile_series(dir, q)?;
    let mut s = Series::measured("", 0, pts);
    s.markers = false;
    ch.series.push(s);
    ch.zero_line = true;
    Ok(ch)
}

/// The block time series of forces.csv.
pub fn forces_chart(dir: &Path) -> anyhow::Result<Chart> {
    let cfg = config_of(dir)?;
    let file = output_file(dir, "forces.csv")?;
    let t = read_table(&file)?;
    let c = |n: &str| column(&t, n, &file);
    let (step, lift, drag) = (c("step")?, c("lift")?, c("drag")?);
    let dt = cfg.run.dt;
    let mut ch = Chart::new(
        format!(
            "Force on the obstacle, blocks of {} steps: {}",
            cfg.run.block,
            describe(&cfg)
        ),
        "time at the end of the block [time units]",
        "force [m d per time unit²]",
    );
    for (k, (col, name)) in [(lift, "lift (+y)"), (drag, "drag (+x)")]
        .into_iter()
        .enumerate()
    {
        let pts = t
            .rows
            .iter()
            .filter_map(|r| Some((r[step]? * dt, r[col]?, None)))
            .collect();
        let mut s = Series::measured(name, k, pts);
        s.markers = false;
        ch.series.push(s);
    }
    ch.zero_line = true;
    Ok(ch)
}

/// The rows of a numeric-and-text CSV file: header and cells as text.
pub fn read_text_table(path: &Path) -> anyhow::Result<(Vec<String>, Vec<Vec<String>>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let split = |l: &str| -> Vec<String> {
        // Quoted cells (RFC 4180) as `csv::text_cell` writes them.
        let mut out = Vec::new();
        let mut cur = String::new();
        let mut quoted = false;
        let mut chars = l.chars().peekable();
        while let Some(ch) = chars.next() {
            match ch {
                '"' if quoted && chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                '"' => quoted = !quoted,
                ',' if !quoted => out.push(std::mem::take(&mut cur)),
                c => cur.push(c),
            }
        }
        out.push(cur);
        out
    };
    let mut lines = text.lines();
    let header = split(
        lines
            .next()
            .with_context(|| format!("{} is empty", path.display()))?,
    );
    let rows = lines.filter(|l| !l.is_empty()).map(split).collect();
    Ok((header, rows))
}

/// The points of a merged table (points.csv).
pub struct Points {
    /// Column names.
    pub header: Vec<String>,
    /// Rows as text.
    pub rows: Vec<Vec<String>>,
    /// The axis columns (before `n_runs`, `grid` excluded).
    pub axes: Vec<String>,
}

impl Points {
    /// Reads `TABLE_DIR/points.csv`.
    pub fn read(table: &Path) -> anyhow::Result<Self> {
        let (header, rows) = read_text_table(&table.join("points.csv"))?;
        let n = header
            .iter()
            .position(|h| h == "n_runs")
            .with_context(|| format!("{} is not a merged table", table.display()))?;
        let axes = header[..n]
            .iter()
            .filter(|h| *h != "grid")
            .cloned()
            .collect();
        // Every row whole, every statistic (the columns from `n_runs` on, the point's name
        // aside) a finite number or empty (no data): a damaged table is named, not plotted
        // with rows missing.
        let file = table.join("points.csv");
        for (k, r) in rows.iter().enumerate() {
            let line = k + 2;
            if r.len() != header.len() {
                bail!(
                    "{} line {line} has {} cells, the header {}: the table is damaged; merge it again (granlift sweep merge ... --force)",
                    file.display(),
                    r.len(),
                    header.len()
                );
            }
            for (cell, name) in r.iter().zip(&header).skip(n) {
                if name != "point"
                    && !cell.is_empty()
                    && !cell.parse::<f64>().is_ok_and(f64::is_finite)
                {
                    bail!(
                        "{} line {line}, column `{name}`: `{cell}` is not a finite number: the table is damaged; merge it again (granlift sweep merge ... --force)",
                        file.display()
                    );
                }
            }
        }
        Ok(Self { header, rows, axes })
    }

    /// The index of a column.
    pub fn col(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("points.csv has no column `{name}`"))
    }

    /// A numeric cell.
    pub fn num(&self, row: &[String], name: &str) -> Option<f64> {
        self.col(name).ok().and_then(|c| row[c].parse().ok())
    }
}

/// The grain–grain restitution of γ_n at κ = 50000 for labels: the values the paper quotes
/// for its two γ_n (0.952 for 10, 0.608 for 100), else Silbert's `exp(−γ_n t_c/2)` to three
/// decimals.
pub fn paper_e(gamma_n: f64) -> Option<f64> {
    if gamma_n == 10.0 {
        return Some(0.952);
    }
    if gamma_n == 100.0 {
        return Some(0.608);
    }
    granlift_contact::restitution::restitution(
        50_000.0,
        gamma_n,
        0.5,
        granlift_contact::restitution::RestitutionFormula::Approx,
        false,
    )
    .ok()
    .map(|e| (e * 1000.0).round() / 1000.0)
}

/// The name of a config key in labels.
fn key_label(k: &str) -> String {
    match k {
        "obstacle.phi" => "φ".into(),
        "obstacle.a" => "a".into(),
        "obstacle.k" => "k".into(),
        "contact.gamma_n" => "γ_n".into(),
        "contact.gamma_t" => "γ_t".into(),
        "contact.mu" => "μ".into(),
        "flow.u" => "U".into(),
        other => other.rsplit('.').next().unwrap_or(other).to_string(),
    }
}

/// A label for a group of rows: `key = value` of the keys that vary between groups (γ_n as
/// the restitution it gives).
fn group_label(keys: &[String], values: &[String]) -> String {
    keys.iter()
        .zip(values)
        .map(
            |(k, v)| match (k.as_str(), v.parse::<f64>().ok().and_then(paper_e)) {
                ("contact.gamma_n", Some(e)) => format!("e = {e}"),
                _ => format!("{} = {v}", key_label(k)),
            },
        )
        .collect::<Vec<_>>()
        .join(", ")
}

/// Lift (or another `QUANTITY_mean` column) versus `x` of the selected rows, a series per
/// combination of the other axis values, with the theory dashed where the table has it.
pub fn table_chart(
    pts: &Points,
    rows: &[&Vec<String>],
    x: &str,
    quantity: &str,
    theory: Option<&str>,
    title: &str,
) -> anyhow::Result<Chart> {
    let xc = pts.col(x)?;
    let others: Vec<String> = pts.axes.iter().filter(|a| *a != x).cloned().collect();
    let oc: Vec<usize> = others
        .iter()
        .map(|o| pts.col(o))
        .collect::<Result<_, _>>()?;
    // The groups in order of appearance; only the keys that differ between groups label them.
    let mut groups: Vec<Vec<String>> = Vec::new();
    for r in rows {
        let g: Vec<String> = oc.iter().map(|&c| r[c].clone()).collect();
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    // The keys that label the groups: those that vary between them, less any that the others
    // already tell apart (n, L_X and L_Y go with a in the paper's study), from the last back.
    let mut varying: Vec<usize> = (0..others.len())
        .filter(|&i| groups.iter().any(|g| g[i] != groups[0][i]))
        .collect();
    let distinct = |keys: &[usize]| {
        let mut seen: Vec<Vec<&String>> = Vec::new();
        groups.iter().all(|g| {
            let k: Vec<&String> = keys.iter().map(|&i| &g[i]).collect();
            let new = !seen.contains(&k);
            seen.push(k);
            new
        })
    };
    for pos in (0..varying.len()).rev() {
        let mut fewer = varying.clone();
        fewer.remove(pos);
        if !fewer.is_empty() && distinct(&fewer) {
            varying = fewer;
        }
    }
    let phi = x == "obstacle.phi";
    let scale = if phi { 1.0 / PI } else { 1.0 };
    let x_label = if phi {
        "φ / π (tilt of the major axis from +x, counter-clockwise)".to_string()
    } else {
        key_label(x)
    };
    let what = quantity.replace('_', " ");
    let mut ch = Chart::new(title, x_label, format!("{what} [m d per time unit²]"));
    ch.zero_line = true;
    // One channel per variable: the varying key with the most values (γ_n only when it is the
    // one key) picks the colour; the values of the others, together, the marker of the
    // measured series and the dash pattern of their theory.
    let count = |i: usize| {
        let mut v: Vec<&String> = groups.iter().map(|g| &g[i]).collect();
        v.dedup();
        v.sort();
        v.dedup();
        v.len()
    };
    let primary = varying
        .iter()
        .copied()
        .max_by_key(|&i| (others[i] != "contact.gamma_n", count(i), usize::MAX - i));
    // The labelling keys, the primary first; each group's primary and secondary values, each
    // set in ascending (numeric where they are numbers) order.
    let keys: Vec<usize> = primary
        .iter()
        .copied()
        .chain(varying.iter().copied().filter(|&i| Some(i) != primary))
        .collect();
    let split = |g: &Vec<String>| -> (Vec<String>, Vec<String>) {
        let v: Vec<String> = keys.iter().map(|&i| g[i].clone()).collect();
        let n = primary.iter().count();
        (v[..n].to_vec(), v[n..].to_vec())
    };
    let order = |a: &Vec<String>, b: &Vec<String>| {
        a.iter()
            .zip(b)
            .map(|(x, y)| match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(p), Ok(q)) => p.total_cmp(&q),
                _ => x.cmp(y),
            })
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    let distinct = |f: &dyn Fn(&Vec<String>) -> Vec<String>| {
        let mut v: Vec<Vec<String>> = Vec::new();
        for g in &groups {
            let x = f(g);
            if !v.contains(&x) {
                v.push(x);
            }
        }
        v.sort_by(order);
        v
    };
    let firsts = distinct(&|g| split(g).0);
    let seconds = distinct(&|g| split(g).1);
    let mut coded: Vec<(usize, usize, &Vec<String>)> = groups
        .iter()
        .map(|g| {
            let (p, q) = split(g);
            let at =
                |set: &[Vec<String>], x: &Vec<String>| set.iter().position(|y| y == x).unwrap_or(0);
            (at(&firsts, &p), at(&seconds, &q), g)
        })
        .collect();
    coded.sort_by_key(|c| (c.0, c.1));
    let ns = seconds.len();
    for &(i, j, g) in &coded {
        let names: Vec<String> = keys.iter().map(|&i| others[i].clone()).collect();
        let vals: Vec<String> = keys.iter().map(|&i| g[i].clone()).collect();
        let label = group_label(&names, &vals);
        let mine: Vec<&&Vec<String>> = rows
            .iter()
            .filter(|r| oc.iter().zip(g).all(|(&c, v)| r[c] == *v))
            .collect();
        let mut measured = Vec::new();
        let mut curve = Vec::new();
        for r in &mine {
            let Ok(xv) = r[xc].parse::<f64>() else {
                continue;
            };
            if let Some(y) = pts.num(r, &format!("{quantity}_mean")) {
                measured.push((xv * scale, y, pts.num(r, &format!("{quantity}_sem"))));
            }
            if let Some(t) = theory.and_then(|t| pts.num(r, t)) {
                curve.push((xv * scale, t));
            }
        }
        measured.sort_by(|a, b| a.0.total_cmp(&b.0));
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        let look = Look::grouped(i, j, ns);
        ch.series.push(Series::measured(
            if label.is_empty() {
                "simulation".to_string()
            } else {
                label.clone()
            },
            look,
            measured,
        ));
        if !curve.is_empty() {
            ch.series.push(Series::curve(
                if label.is_empty() {
                    "dilute theory".to_string()
                } else {
                    format!("dilute theory, {label}")
                },
                look,
                curve,
            ));
        }
    }
    Ok(ch)
}

/// Parses `KEY=VALUE`.
fn filter(s: &str) -> anyhow::Result<(String, String)> {
    let (k, v) = s
        .split_once('=')
        .with_context(|| format!("--where `{s}`: expected KEY=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}

/// Whether a cell holds `value` (numerically, to 10⁻⁹ relative, where both are numbers: a
/// range's φ = −π/2 + (π/2)·3/4 is −3π/8 only to rounding).
pub fn cell_is(cell: &str, value: &str) -> bool {
    match (cell.parse::<f64>(), value.parse::<f64>()) {
        (Ok(a), Ok(b)) => a == b || (a - b).abs() <= 1e-9 * b.abs(),
        _ => cell == value,
    }
}

fn write(
    fig: &impl crate::plot::Figure,
    out: Option<&Path>,
    stem: PathBuf,
    force: bool,
) -> anyhow::Result<()> {
    match out {
        Some(p) => {
            save(fig, p, force)?;
            println!("wrote {}", p.display());
        }
        None => {
            save_both(fig, &stem, force)?;
            println!("wrote {0}.svg, {0}.png", stem.display());
        }
    }
    Ok(())
}

/// Refuses a chart with nothing to draw (a header-only file, cells all empty), naming
/// where the data should have come from.
fn with_data(ch: Chart, source: &Path) -> anyhow::Result<Chart> {
    let any = ch
        .series
        .iter()
        .any(|s| s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()));
    if !any {
        bail!(
            "nothing to plot: {} has no data rows (a run without measured steps, or no point with data)",
            source.display()
        );
    }
    Ok(ch)
}

/// Runs the subcommand.
pub fn run(args: &PlotArgs) -> anyhow::Result<ExitCode> {
    match &args.kind {
        Kind::Lift(a) => {
            let pts = Points::read(&a.table)?;
            let filters: Vec<(String, String)> = a
                .filters
                .iter()
                .map(|f| filter(f))
                .collect::<Result<_, _>>()?;
            let mut fc = Vec::new();
            for (k, v) in &filters {
                fc.push((pts.col(k)?, v.clone()));
            }
            let gc = pts.col("grid").ok();
            let rows: Vec<&Vec<String>> = pts
                .rows
                .iter()
                .filter(|r| fc.iter().all(|(c, v)| cell_is(&r[*c], v)))
                .filter(|r| a.grids.is_empty() || gc.is_some_and(|c| a.grids.contains(&r[c])))
                .collect();
            if rows.is_empty() {
                bail!("no point of {} matches", a.table.display());
            }
            let ch = table_chart(
                &pts,
                &rows,
                &a.x,
                "lift",
                Some("theory_lift"),
                "Lift on the obstacle (± one standard error across runs; theory at the measured ν)",
            )?;
            let ch = with_data(ch, &a.table.join("points.csv"))?;
            write(&ch, a.out.as_deref(), a.table.join("plot-lift"), a.force)?;
        }
        Kind::Field(a) => {
            let m = field_map(&a.out.dir, a.quantity, a.arrows, a.window.as_deref())?;
            let q = a
                .quantity
                .to_possible_value()
                .map_or("field".into(), |v| v.get_name().to_string());
            write(
                &m,
                a.out.out.as_deref(),
                a.out.dir.join(format!("plot-field-{q}")),
                a.out.force,
            )?;
        }
        Kind::Profiles(a) => {
            let ch = with_data(
                profile_chart(&a.out.dir, a.quantity)?,
                &a.out.dir.join("profiles.csv"),
            )?;
            let q = a
                .quantity
                .to_possible_value()
                .map_or("profiles".into(), |v| v.get_name().to_string());
            write(
                &ch,
                a.out.out.as_deref(),
                a.out.dir.join(format!("plot-profiles-{q}")),
                a.out.force,
            )?;
        }
        Kind::Snapshot(a) => {
            let m = snapshot_map(&a.out.dir, a.window.as_deref())?;
            write(
                &m,
                a.out.out.as_deref(),
                a.out.dir.join("plot-snapshot"),
                a.out.force,
            )?;
        }
        Kind::Forces(a) => {
            let ch = with_data(forces_chart(&a.dir)?, &a.dir.join("forces.csv"))?;
            write(&ch, a.out.as_deref(), a.dir.join("plot-forces"), a.force)?;
        }
        Kind::Paper(a) => {
            let o = crate::paper::figures(
                &a.table,
                &a.out,
                &format!("From the merged table {}.", a.table.display()),
                a.force,
            )?;
            println!(
                "wrote {} figures, report.md, report.html and claims.json to {} ({} skipped)",
                o.figures.len(),
                a.out.display(),
                o.skipped.len()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_read_as_fractions_of_pi() {
        assert_eq!(pi_fraction(-PI / 4.0), "−π/4");
        assert_eq!(pi_fraction(-3.0 * PI / 8.0), "−3π/8");
        assert_eq!(pi_fraction(0.0), "0");
        assert_eq!(pi_fraction(-PI / 2.0), "−π/2");
        assert_eq!(pi_fraction(-9.0 * PI / 20.0), "−9π/20");
        assert_eq!(pi_fraction(0.3), "0.095π");
        assert!(cell_is("10", "10.0") && !cell_is("0.8", "0.5") && cell_is("walls", "walls"));
    }
}
