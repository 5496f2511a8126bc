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

/// Runs the subcommand.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let cfg = load_config(args.config.as_deref(), &args.set)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(utc_stamp()));
    if crate::files::non_empty_dir(&out) {
        bail!("output directory {} exists and is not empty", out.display());
    }
    // Ctrl-C stops the run at the next 1000-step boundary and the results so far are written
    // (summary.json says `"interrupted": true`); a second Ctrl-C exits at once.
    let stop = crate::interrupt::stop_flag();
    let mut sim = Simulation::new(cfg.clone())?;
    let total = (cfg.run.thermal_steps + cfg.run.measure_steps) as u64;
    let bar = crate::progress::bar(
        total,
        "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({eta} left)",
        args.quiet,
    );
    let (wall, interrupted) = sim.run_until(&mut |k| bar.inc(k), &|| {
        stop.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    bar.finish_and_clear();
    let summary = sim.summary(wall)?;
    let files = crate::rundir::run_files(&sim, &summary)?;
    crate::files::write_dir(&out, &files)?;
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
