//! `granlift theory`: the dilute-stream lift and drag (docs/theory.md).
//!
//! With no `--phi`, prints lift and drag versus φ on the paper's 11-point grid
//! φ = −π/2, −9π/20, …, 0 for each k (default k ∈ {0.8, 0.5, 0.2}: the paper's Fig. 2 curves);
//! with `--phi`, evaluates one point.

use crate::plot::chart::{Chart, Series};
use anyhow::{bail, Context};
use clap::Args;
use granlift_theory::{dilute_force, DiluteForce, Obstacle, Stream};
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `granlift theory`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct TheoryArgs {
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
    /// Area fraction ν of the incoming stream.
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
    #[arg(long)]
    enlarged: bool,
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

struct Row {
    k: f64,
    phi: f64,
    f: DiluteForce,
}

fn point_json(args: &TheoryArgs, r: &Row) -> serde_json::Value {
    let p = &r.f.points;
    json!({
        "a": args.a, "k": r.k, "phi": r.phi, "e": args.e, "nu": args.nu, "u": args.u,
        "m": args.m, "d": args.d, "enlarged": args.enlarged,
        "lift": r.f.lift, "drag": r.f.drag,
        "lift_ad": r.f.lift_ad, "lift_ac": r.f.lift_ac,
        "drag_ad": r.f.drag_ad, "drag_ac": r.f.drag_ac,
        "A": [p.a.x, p.a.y], "B": [p.b.x, p.b.y], "C": [p.c.x, p.c.y], "D": [p.d.x, p.d.y],
        "points_frame": "relative to the ellipse centre",
    })
}

/// A number for messages: plain, or in exponent form when very large or small.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Runs the subcommand.
pub fn run(args: &TheoryArgs) -> anyhow::Result<ExitCode> {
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
    let offset = if args.enlarged { 0.5 * args.d } else { 0.0 };
    let mut rows = Vec::new();
    for &k in &ks {
        for &phi in &phis {
            let f = dilute_force(&Obstacle { a: args.a, k, phi }, &stream, offset).with_context(
                || format!("theory at --a {} --k {k} --phi {}", num(args.a), num(phi)),
            )?;
            rows.push(Row { k, phi, f });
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
                r.k,
                r.phi,
                r.f.lift,
                r.f.drag,
                r.f.lift_ad,
                r.f.lift_ac,
                r.f.drag_ad,
                r.f.drag_ac
            );
        }
        crate::files::write_atomic(path, s.as_bytes())?;
    }
    if let Some(path) = &args.plot {
        let mut ch = Chart::new(
            format!(
                "Dilute-stream lift: a = {}, ν = {}, U = {}, e = {}",
                args.a, args.nu, args.u, args.e
            ),
            "φ / π (tilt of the major axis from +x, counter-clockwise)",
            "lift [m d per time unit²]",
        );
        ch.zero_line = true;
        for (c, &k) in ks.iter().enumerate() {
            let pts = rows
                .iter()
                .filter(|r| r.k == k)
                .map(|r| (r.phi / PI, r.f.lift, None))
                .collect();
            let mut s = Series::measured(format!("k = {k}"), c, pts);
            s.markers = rows.len() <= ks.len() * 11;
            ch.series.push(s);
        }
        crate::plot::save(&ch, path, args.force)?;
    }

    if args.json {
        let v = if args.phi.is_some() {
            point_json(args, &rows[0])
        } else {
            json!({ "rows": rows.iter().map(|r| point_json(args, r)).collect::<Vec<_>>() })
        };
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if args.phi.is_some() {
        let r = &rows[0];
        let p = &r.f.points;
        println!("dilute-stream theory (docs/theory.md), a = {}, k = {}, phi = {} rad, e = {}, nu = {}, U = {}{}",
            args.a, r.k, r.phi, args.e, args.nu, args.u, if args.enlarged { ", enlarged by d/2" } else { "" });
        println!(
            "lift = {:.10}   (AD {:.10}, AC {:.10})",
            r.f.lift, r.f.lift_ad, r.f.lift_ac
        );
        println!(
            "drag = {:.10}   (AD {:.10}, AC {:.10})",
            r.f.drag, r.f.drag_ad, r.f.drag_ac
        );
        println!("A = ({:.6}, {:.6})  B = ({:.6}, {:.6})  C = ({:.6}, {:.6})  D = ({:.6}, {:.6})  (relative to the centre)",
            p.a.x, p.a.y, p.b.x, p.b.y, p.c.x, p.c.y, p.d.x, p.d.y);
    } else {
        println!("# dilute-stream lift and drag (docs/theory.md): a = {}, nu = {}, U = {}, e = {}, m = {}, d = {}{}",
            args.a, args.nu, args.u, args.e, args.m, args.d, if args.enlarged { ", enlarged by d/2" } else { "" });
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
                line += &format!(" {:>13.6}", rows[j * phis.len() + i].f.lift);
            }
            for j in 0..ks.len() {
                line += &format!(" {:>13.6}", rows[j * phis.len() + i].f.drag);
            }
            println!("{line}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
