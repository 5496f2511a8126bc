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

/// Reserves the output directory before anything runs: an explicit one must not exist or be
/// empty (it is created empty); the default `runs/<UTC timestamp>` takes the first free name
/// of `runs/<stamp>`, `runs/<stamp>-2`, … (created atomically, so two runs started in the same
/// second get different names). Returns it and whether this call created it.
fn reserve_output(out: Option<&Path>) -> anyhow::Result<(PathBuf, bool)> {
    if let Some(dir) = out {
        if crate::files::non_empty_dir(dir) {
            bail!("output directory {} exists and is not empty", dir.display());
        }
        if dir.exists() {
            if !dir.is_dir() {
                bail!("output {} exists and is not a directory", dir.display());
            }
            return Ok((dir.to_path_buf(), false));
        }
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
        return Ok((dir.to_path_buf(), true));
    }
    std::fs::create_dir_all("runs").context("cannot create runs/")?;
    let stamp = utc_stamp();
    for k in 1..1000 {
        let dir = if k == 1 {
            PathBuf::from("runs").join(&stamp)
        } else {
            PathBuf::from("runs").join(format!("{stamp}-{k}"))
        };
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok((dir, true)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e).with_context(|| format!("cannot create {}", dir.display())),
        }
    }
    bail!("no free output directory name runs/{stamp}-K")
}

/// Runs the subcommand.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let cfg = load_config(args.config.as_deref(), &args.set)?;
    // The output is reserved and its partial directory created before the first step, so
    // that an unwritable destination fails now and not after the run.
    let (out, created) = reserve_output(args.out.as_deref())?;
    let partial = crate::files::partial_sibling(&out)?;
    let _ = std::fs::remove_dir_all(&partial);
    let made = std::fs::create_dir(&partial)
        .with_context(|| format!("cannot create {}", partial.display()))
        .and_then(|()| {
            let probe = partial.join(".write-test");
            crate::files::write_file_durable(&probe, b"granlift\n")?;
            std::fs::remove_file(&probe)
                .with_context(|| format!("cannot remove {}", probe.display()))
        });
    let give_up = || {
        let _ = std::fs::remove_dir_all(&partial);
        if created {
            let _ = std::fs::remove_dir(&out);
        }
    };
    if let Err(e) = made {
        give_up();
        return Err(e);
    }
    let result = (|| -> anyhow::Result<(granlift_engine::Summary, bool)> {
        // Ctrl-C stops the run at the next 1000-step boundary and the results so far are
        // written (summary.json says `"interrupted": true`); a second Ctrl-C exits at once.
        let stop = crate::interrupt::stop_flag();
        let mut sim = Simulation::new(cfg.clone())?;
        let total = (cfg.run.thermal_steps + cfg.run.measure_steps) as u64;
        let bar = crate::progress::bar(
            total,
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({eta} left)",
            args.quiet,
        );
        let r = crate::rundir::run_into(&mut sim, &partial, &mut |k| bar.inc(k), &|| {
            stop.load(std::sync::atomic::Ordering::SeqCst)
        })?;
        bar.finish_and_clear();
        crate::files::publish_dir(&partial, &out)?;
        Ok(r)
    })();
    let (summary, interrupted) = match result {
        Ok(r) => r,
        Err(e) => {
            give_up();
            return Err(e);
        }
    };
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
