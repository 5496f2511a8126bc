//! `granlift run`: one simulation from a config (or the defaults), written to a directory.
//!
//! Everything is validated and the grains are placed before any file is written. Outputs are
//! written into a temporary sibling directory that is renamed to the final name at the end,
//! so a failed run leaves no half-written output directory. Ctrl-C (SIGINT) stops the run at
//! the next 1000-step boundary and writes what was measured so far, flagged
//! `"interrupted": true` in summary.json (exit status 130); a second Ctrl-C exits at once.

use anyhow::{bail, Context};
use clap::Args;
use granlift_engine::config::apply_override;
use granlift_engine::{Config, Simulation};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `granlift run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Configuration file, TOML (`.toml`) or JSON (`.json`); absent: all defaults (the paper's
    /// a = 10, k = 0.8, γ_n = 10, φ = −π/4 case, N = 2500, L = 100, short run lengths).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one key, e.g. `--set obstacle.phi=-0.5 --set flow.boundary_y=walls`
    /// (repeatable; applied after the file).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Output directory [default: runs/<UTC timestamp>]; must not exist or be empty.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Reads a config file (or none) and applies overrides.
pub fn load_config(path: Option<&Path>, sets: &[String]) -> anyhow::Result<Config> {
    let mut doc = match path {
        None => serde_json::Value::Object(Default::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read config {}", p.display()))?;
            let is_json = p.extension().is_some_and(|e| e == "json");
            if is_json {
                serde_json::from_str(&text)
                    .with_context(|| format!("config {} is not valid JSON", p.display()))?
            } else {
                toml::from_str(&text)
                    .with_context(|| format!("config {} is not valid TOML", p.display()))?
            }
        }
    };
    for s in sets {
        apply_override(&mut doc, s)?;
    }
    let cfg = Config::from_value(doc)?;
    cfg.validate()?;
    Ok(cfg)
}

/// `YYYYmmdd-HHMMSS` in UTC (Howard Hinnant's civil-from-days; no date crate needed for this).
fn utc_stamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Creates `dir` atomically from the files given.
pub fn write_dir(dir: &Path, files: &[(&str, String)]) -> anyhow::Result<()> {
    if dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        bail!("output directory {} exists and is not empty", dir.display());
    }
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create {}", parent.display()))?;
    let name = dir
        .file_name()
        .context("output directory has no name")?
        .to_string_lossy()
        .into_owned();
    let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    for (file, contents) in files {
        std::fs::write(tmp.join(file), contents).with_context(|| format!("cannot write {file}"))?;
    }
    if dir.exists() {
        std::fs::remove_dir(dir)
            .with_context(|| format!("cannot replace empty {}", dir.display()))?;
    }
    std::fs::rename(&tmp, dir).with_context(|| format!("cannot move output to {}", dir.display()))
}

fn forces_csv(sim: &Simulation) -> String {
    let f = &sim.measurements().forces;
    let mut s =
        String::from("step,lift,drag,lift_normal,lift_tangential,drag_normal,drag_tangential\n");
    for (b, step) in f.blocks.iter().zip(&f.end_steps) {
        let _ = writeln!(
            s,
            "{step},{:e},{:e},{:e},{:e},{:e},{:e}",
            b[1], b[0], b[3], b[5], b[2], b[4]
        );
    }
    s
}

fn fields_csv(sim: &Simulation) -> String {
    let f = &sim.measurements().fields;
    let mut s = String::from("ix,iy,x,y,number_density,area_fraction,mean_vx,mean_vy\n");
    let samples = f.samples.max(1) as f64;
    let area = f.wx * f.wy;
    for iy in 0..f.ny {
        for ix in 0..f.nx {
            let b = iy * f.nx + ix;
            let n = f.count[b];
            let rho = n / samples / area;
            let (vx, vy) = if n > 0.0 {
                (f.sum_vx[b] / n, f.sum_vy[b] / n)
            } else {
                (0.0, 0.0)
            };
            let _ = writeln!(
                s,
                "{ix},{iy},{},{},{rho:e},{:e},{vx:e},{vy:e}",
                (ix as f64 + 0.5) * f.wx,
                (iy as f64 + 0.5) * f.wy,
                rho * std::f64::consts::PI * 0.25
            );
        }
    }
    s
}

fn profiles_csv(sim: &Simulation) -> String {
    let m = sim.measurements();
    let p = &m.profiles;
    let steps = m.steps.max(1) as f64;
    let mut s = String::from("bin,alpha_lo,alpha_hi,contacts,contacts_per_step,mean_vx,mean_vy,mean_fn,mean_ft,fx_per_step,fy_per_step\n");
    for b in 0..p.bins {
        let n = p.count[b] as f64;
        let mean = |v: f64| if n > 0.0 { v / n } else { 0.0 };
        let _ = writeln!(
            s,
            "{b},{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            p.edge(b),
            p.edge(b + 1),
            p.count[b],
            n / steps,
            mean(p.sum_vx[b]),
            mean(p.sum_vy[b]),
            mean(p.sum_fn[b]),
            mean(p.sum_ft[b]),
            p.sum_fx[b] / steps,
            p.sum_fy[b] / steps
        );
    }
    s
}

fn snapshot_csv(sim: &Simulation) -> String {
    // Full-step velocities: the engine stores the leapfrog's half-step ones between steps.
    let p = &sim.full_step_state();
    let mut s = String::from("x,y,vx,vy,omega\n");
    for i in 0..p.len() {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i]
        );
    }
    s
}

/// Runs the subcommand.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let cfg = load_config(args.config.as_deref(), &args.set)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(utc_stamp()));
    if out.exists()
        && std::fs::read_dir(&out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        bail!("output directory {} exists and is not empty", out.display());
    }
    // Ctrl-C stops the run at the next 1000-step boundary and the results so far are written
    // (summary.json says `"interrupted": true`); a second Ctrl-C exits at once.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, std::sync::atomic::Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let mut sim = Simulation::new(cfg.clone())?;
    let total = (cfg.run.thermal_steps + cfg.run.measure_steps) as u64;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({eta} left)",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let (wall, interrupted) = sim.run_until(&mut |k| bar.inc(k), &|| {
        stop.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    bar.finish_and_clear();
    let summary = sim.summary(wall)?;
    let mut files = vec![(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    )];
    if cfg.output.forces {
        files.push(("forces.csv", forces_csv(&sim)));
    }
    if cfg.output.fields {
        files.push(("fields.csv", fields_csv(&sim)));
    }
    if cfg.output.profiles {
        files.push(("profiles.csv", profiles_csv(&sim)));
    }
    if cfg.output.snapshot {
        files.push(("snapshot.csv", snapshot_csv(&sim)));
    }
    write_dir(&out, &files)?;
    if interrupted {
        eprintln!(
            "granlift: interrupted after {} of {} steps; partial results written to {}",
            summary.steps,
            cfg.run.thermal_steps + cfg.run.measure_steps,
            out.display()
        );
        return Ok(ExitCode::from(130));
    }
    if !args.quiet {
        let sem = |s: Option<f64>| s.map_or("n/a".to_string(), |v| format!("{v:.3}"));
        println!("wrote {}", out.display());
        println!(
            "lift = {:.3} ± {}   drag = {:.3} ± {}",
            summary.lift.mean,
            sem(summary.lift.sem),
            summary.drag.mean,
            sem(summary.drag.sem)
        );
        if let Some(t) = &summary.theory {
            println!(
                "theory at nu = {:.4}, e = {:.4}: lift = {:.3}, drag = {:.3} (enlarged by d/2: drag = {:.3})",
                t.nu, t.e, t.lift, t.drag, t.drag_enlarged
            );
        }
        println!(
            "{:.2} ns per particle-step",
            summary.perf.ns_per_particle_step
        );
    }
    Ok(ExitCode::SUCCESS)
}
