//! `granlift theory`: the lift and drag of the dilute-stream theory (the default) or of the
//! layer model, `--model layer` (docs/theory.md).
//!
//! With no `--phi`, prints lift and drag versus φ on the paper's 11-point grid
//! φ = −π/2, −9π/20, …, 0 for each k (default k ∈ {0.8, 0.5, 0.2}: the paper's Fig. 2 curves);
//! with `--phi`, evaluates one point. Each point is evaluated, and its JSON object built, by
//! the facade (`granlift::report::TheoryPoint`, `theory_document`), as for Python's
//! `granlift.theory()`.

use crate::plot::chart::{Chart, Series};
use anyhow::bail;
use clap::{Args, ValueEnum};
use granlift::report::{theory_document, TheoryModel, TheoryPoint};
use granlift_theory::{Layer, LayerConstants, Obstacle, Stream};
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `granlift theory`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct TheoryArgs {
    /// The model: `dilute` (every grain strikes the bare surface once) or `layer` (grains
    /// pile up into a dense layer on the upstream face; docs/theory.md).
    #[arg(long, value_enum, default_value_t = Model::Dilute)]
    model: Model,
    /// Major semi-axis a of the ellipse (unit: d).
    #[arg(long, default_value_t = 10.0)]
    a: f64,
    /// Aspect ratio k = b/a in (0, 1]; repeat or comma-separate for several curves
    /// [default: 0.8,0.5,0.2; with --phi, 0.8].
    #[arg(long, value_delimiter = ',')]
    k: Vec<f64>,
    /// Tilt φ of the major axis from +x, radians, counter-clockwise positive. Given: evaluate
    /// this one point; absent: the 11-point grid φ ∈ [−π/2, 0] in steps of π/20.
    #[arg(long, allow_hyphen_values = true)]
    phi: Option<f64>,
    /// Grain–obstacle normal restitution e in [0, 1].
    #[arg(long, default_value_t = 0.952)]
    e: f64,
    /// Area fraction ν of the incoming stream, below the densest packing of disks π/(2√3) ≈
    /// 0.9069 (the layer model: below its packing fraction 0.82).
    #[arg(long, default_value_t = 0.196)]
    nu: f64,
    /// Stream speed U along +x (unit: d per time unit).
    #[arg(long, default_value_t = 10.0)]
    u: f64,
    /// Grain mass m (unit: m).
    #[arg(long, default_value_t = 1.0)]
    m: f64,
    /// Grain diameter d (unit: d).
    #[arg(long, default_value_t = 1.0)]
    d: f64,
    /// Use the obstacle enlarged by d/2 (grain centres hit the curve parallel to the ellipse
    /// at distance d/2; adds the drag of a circle of radius d/2, leaves the lift unchanged).
    /// The layer model always uses it.
    #[arg(long)]
    enlarged: bool,
    /// Layer model: grain–grain normal restitution e_g in [0, 1] [default: 0.952].
    #[arg(long)]
    e_grains: Option<f64>,
    /// Layer model: Coulomb friction coefficient of the layer sliding on the obstacle (the
    /// contact law's effective value is min(μ, γ_t √(m/κ)): 0.1 for the paper's friction
    /// variant, ≈ 0 for its standard set; docs/theory.md) [default: 0].
    #[arg(long)]
    mu: Option<f64>,
    /// Write the table (or the point) as CSV to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Print JSON on stdout instead of the text table.
    #[arg(long)]
    json: bool,
    /// Draw lift versus φ to FILE, SVG or PNG by its extension.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Replace existing --csv and --plot files.
    #[arg(long)]
    force: bool,
}

/// The theory's model.
impl TheoryArgs {
    /// `--e-grains`, or its default.
    fn e_grains(&self) -> f64 {
        self.e_grains.unwrap_or(0.952)
    }
    /// `--mu`, or its default.
    fn mu(&self) -> f64 {
        self.mu.unwrap_or(0.0)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Model {
    /// The dilute-stream theory (the paper's).
    Dilute,
    /// The layer model.
    Layer,
}

fn title(m: Model) -> &'static str {
    match m {
        Model::Dilute => "Dilute-stream",
        Model::Layer => "Layer-model",
    }
}

fn heading(m: Model) -> &'static str {
    match m {
        Model::Dilute => "dilute-stream theory",
        Model::Layer => "layer model",
    }
}

/// The inputs a heading adds besides the dilute theory's.
fn extra(args: &TheoryArgs) -> String {
    match args.model {
        Model::Dilute if args.enlarged => ", enlarged by d/2".into(),
        Model::Dilute => String::new(),
        Model::Layer => format!(
            ", e_grains = {}, mu = {}, enlarged by d/2",
            args.e_grains(),
            args.mu()
        ),
    }
}

/// Runs the subcommand.
pub fn run(args: &TheoryArgs) -> anyhow::Result<ExitCode> {
    if args.model == Model::Dilute && (args.e_grains.is_some() || args.mu.is_some()) {
        bail!("--e-grains and --mu are inputs of the layer model only (the dilute stream has no grain–grain collisions and no wall friction): add --model layer, or leave them out");
    }
    // One point (--phi) is at k = 0.8 unless --k says otherwise; the table has the paper's
    // three k.
    let ks = match (args.k.is_empty(), args.phi.is_some()) {
        (false, _) => args.k.clone(),
        (true, true) => vec![0.8],
        (true, false) => vec![0.8, 0.5, 0.2],
    };
    let phis: Vec<f64> = match args.phi {
        Some(p) => vec![p],
        None => granlift_theory::paper_phis(),
    };
    if args.phi.is_some() && ks.len() != 1 {
        bail!(
            "--phi selects one point: give a single --k (got {} values)",
            ks.len()
        );
    }
    let stream = Stream {
        nu: args.nu,
        u: args.u,
        m: args.m,
        d: args.d,
        e: args.e,
    };
    let model = match args.model {
        Model::Dilute => TheoryModel::Dilute {
            enlarged: args.enlarged,
        },
        Model::Layer => TheoryModel::Layer(Layer {
            e_grains: args.e_grains(),
            mu: args.mu(),
            constants: LayerConstants::FITTED,
        }),
    };
    let mut rows = Vec::new();
    for &k in &ks {
        for &phi in &phis {
            let o = Obstacle { a: args.a, k, phi };
            rows.push(TheoryPoint::evaluate(o, stream, model)?);
        }
    }

    for path in args.csv.iter().chain(&args.plot) {
        if path.is_dir() {
            bail!("{} is a directory; give a file name", path.display());
        }
    }
    if let Some(path) = &args.csv {
        if path.exists() && !args.force {
            bail!("{} exists (--force replaces it)", path.display());
        }
        let mut s = String::from("a,k,phi,lift,drag,lift_ad,lift_ac,drag_ad,drag_ac\n");
        for r in &rows {
            s += &format!(
                "{},{},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}\n",
                args.a,
                r.obstacle.k,
                r.obstacle.phi,
                r.force.lift,
                r.force.drag,
                r.force.lift_ad,
                r.force.lift_ac,
                r.force.drag_ad,
                r.force.drag_ac
            );
        }
        crate::files::write_atomic(path, s.as_bytes())?;
    }
    if let Some(path) = &args.plot {
        let mut ch = Chart::new(
            format!(
                "{} lift: a = {}, ν = {}, U = {}, e = {}",
                title(args.model),
                args.a,
                args.nu,
                args.u,
                args.e
            ),
            "φ / π (tilt of the major axis from +x, counter-clockwise)",
            "lift [m d per time unit²]",
        );
        ch.zero_line = true;
        for (c, &k) in ks.iter().enumerate() {
            let pts = rows
                .iter()
                .filter(|r| r.obstacle.k == k)
                .map(|r| (r.obstacle.phi / PI, r.force.lift, None))
                .collect();
            let mut s = Series::measured(format!("k = {k}"), c, pts);
            s.markers = rows.len() <= ks.len() * 11;
            ch.series.push(s);
        }
        crate::plot::save(&ch, path, args.force)?;
    }

    if args.json {
        let v = if args.phi.is_some() {
            theory_document(&rows[0])
        } else {
            json!({ "rows": rows.iter().map(theory_document).collect::<Vec<_>>() })
        };
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if args.phi.is_some() {
        let r = &rows[0];
        let p = &r.force.points;
        println!(
            "{} (docs/theory.md), a = {}, k = {}, phi = {} rad, e = {}, nu = {}, U = {}{}",
            heading(args.model),
            args.a,
            r.obstacle.k,
            r.obstacle.phi,
            args.e,
            args.nu,
            args.u,
            extra(args)
        );
        println!(
            "lift = {:.10}   (AD {:.10}, AC {:.10})",
            r.force.lift, r.force.lift_ad, r.force.lift_ac
        );
        println!(
            "drag = {:.10}   (AD {:.10}, AC {:.10})",
            r.force.drag, r.force.drag_ad, r.force.drag_ac
        );
        println!("A = ({:.6}, {:.6})  B = ({:.6}, {:.6})  C = ({:.6}, {:.6})  D = ({:.6}, {:.6})  (relative to the centre)",
            p.a.x, p.a.y, p.b.x, p.b.y, p.c.x, p.c.y, p.d.x, p.d.y);
        if let Some((ad, ac)) = r.force.separation {
            let at = |s: Option<f64>| {
                s.map_or("does not lift off".to_string(), |t| {
                    format!("lifts off at normal angle {t:.6} rad")
                })
            };
            println!("layer: on AD {}, on AC {}", at(ad), at(ac));
        }
    } else {
        println!("# {} lift and drag (docs/theory.md): a = {}, nu = {}, U = {}, e = {}, m = {}, d = {}{}",
            match args.model { Model::Dilute => "dilute-stream", Model::Layer => "layer-model" }, args.a, args.nu, args.u, args.e, args.m, args.d, extra(args));
        let mut head = format!("{:>8} {:>10}", "phi/pi", "phi");
        for &k in &ks {
            head += &format!(" {:>13}", format!("lift(k={k})"));
        }
        for &k in &ks {
            head += &format!(" {:>13}", format!("drag(k={k})"));
        }
        println!("{head}");
        for (i, &phi) in phis.iter().enumerate() {
            let mut line = format!("{:>8.3} {:>10.6}", phi / PI, phi);
            for j in 0..ks.len() {
                line += &format!(" {:>13.6}", rows[j * phis.len() + i].force.lift);
            }
            for j in 0..ks.len() {
                line += &format!(" {:>13.6}", rows[j * phis.len() + i].force.drag);
            }
            println!("{line}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
