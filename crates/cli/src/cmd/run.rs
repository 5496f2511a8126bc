//! `granlift run`: one simulation from a config (or the defaults), written to a directory
//! (docs/outputs.md).
//!
//! Everything is validated, the physical sanity of the configuration checked
//! (docs/model.md, "Sanity checks"), the output directory reserved and its partial sibling
//! created before the first step, so that a bad input or an unwritable destination fails at
//! once. The run writes into `.NAME.partial-PID/` — frames as it goes, a checkpoint every
//! `run.checkpoint_every` steps — and the directory is renamed to its name at the end. A
//! signal (Ctrl-C, SIGTERM, SIGHUP, SIGUSR1) stops the run after the current step; it writes a
//! checkpoint and what was measured so far, flagged `"interrupted": true`, and exits with
//! 128 + the signal's number; `granlift run --resume DIR` continues it, or one that was killed
//! outright, from its last checkpoint, to the results the uninterrupted run would have given.
//!
//! Exit status: 0, 2 for bad input, 3 for a run past a hard sanity limit (refused before it
//! starts, or flagged `"valid": false` after; `--allow-unphysical` runs it and exits 0), 128 +
//! the signal's number when stopped.

use crate::interrupt::Stop;
use crate::rundir::{read_checkpoint, run_into, Resumed, CHECKPOINT};
use anyhow::{bail, Context};
use clap::Args;
use granlift_engine::sanity::{Finding, Severity};
use granlift_engine::{Simulation, Summary};
use granlift_runfile::{apply_override, RunFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `granlift run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Configuration file, TOML, or JSON by the extension `.json` (any case); absent: all
    /// defaults (the paper's a = 10, k = 0.8, γ_n = 10, φ = −π/4 case, N = 2500, L = 100,
    /// short run lengths).
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    pub config: Option<PathBuf>,
    /// Override one key, e.g. `--set obstacle.phi=-0.5 --set flow.boundary_y=walls`
    /// (repeatable; applied after the file).
    #[arg(
        long = "set",
        value_name = "SECTION.KEY=VALUE",
        conflicts_with = "resume"
    )]
    pub set: Vec<String>,
    /// Output directory [default: runs/<UTC timestamp>]; must not exist or be empty.
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the run of DIR (as given to --out) from its last checkpoint: one stopped by a
    /// signal, or one killed outright.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Run even past the hard sanity limits (docs/model.md); the results are still flagged
    /// `"valid": false`.
    #[arg(long)]
    pub allow_unphysical: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Reads a run file (or none: the defaults) and applies overrides.
pub fn load_config(path: Option<&Path>, sets: &[String]) -> anyhow::Result<RunFile> {
    let mut doc = match path {
        None => serde_json::Value::Object(Default::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read config {}", p.display()))?;
            let is_json = p
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json"));
            if is_json {
                crate::json::object(&text)
                    .with_context(|| format!("config {} is not valid JSON", p.display()))?
            } else {
                let t: toml::Value = toml::from_str(crate::json::without_bom(&text))
                    .with_context(|| format!("config {} is not valid TOML", p.display()))?;
                granlift_runfile::toml_tree(t)?
            }
        }
    };
    for s in sets {
        apply_override(&mut doc, s)?;
    }
    let cfg = RunFile::from_value(doc)?;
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
            let dir = crate::files::replaceable_dir(dir, "run")?;
            return Ok((dir, false));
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

/// Prints the findings of the sanity checks on standard error.
fn tell(findings: &[Finding]) {
    for f in findings {
        let what = match f.severity {
            Severity::Warning => "warning",
            Severity::Error => "unphysical",
        };
        eprintln!("granlift: {what} ({}): {}", f.code, f.message);
    }
}

/// Where to resume the run of `dir`: its own directory when a stopped run published partial
/// results there, else the newest partial sibling with a checkpoint whose process is gone.
fn resume_source(dir: &Path) -> anyhow::Result<PathBuf> {
    if dir.join(CHECKPOINT).exists() {
        return Ok(dir.to_path_buf());
    }
    let name = dir
        .file_name()
        .with_context(|| format!("{} has no name", dir.display()))?
        .to_string_lossy()
        .into_owned();
    let prefix = format!(".{name}.partial-");
    let parent = crate::files::parent_of(dir);
    let mut found: Vec<(std::time::SystemTime, PathBuf)> = Vec::new();
    for e in
        std::fs::read_dir(parent).with_context(|| format!("cannot read {}", parent.display()))?
    {
        let e = e?;
        let f = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = f.strip_prefix(&prefix) else {
            continue;
        };
        let ck = e.path().join(CHECKPOINT);
        if !ck.exists() {
            continue;
        }
        if pid
            .parse::<u32>()
            .is_ok_and(|p| p != std::process::id() && crate::files::granlift_alive(p))
        {
            bail!("{} is being run by process {pid}", dir.display());
        }
        let t = std::fs::metadata(&ck)
            .and_then(|m| m.modified())
            .unwrap_or(std::time::UNIX_EPOCH);
        found.push((t, e.path()));
    }
    found.sort();
    found.pop().map(|(_, p)| p).with_context(|| {
        format!("nothing to resume in {}: no checkpoint there or in a partial .{name}.partial-* beside it", dir.display())
    })
}

/// Refuses to resume `dir` when its checkpoint, already read as `ck` from `src`, is not of
/// the configuration the run records: a stopped run's published `summary.json` in `dir`, or
/// else the [`RECORD`](crate::rundir::RECORD) its partial directory `src` was given at its
/// start (a run killed before it wrote a summary). A checkpoint copied from another run is
/// refused, naming the first difference; a summary written by an older granlift, without a
/// key added since, counts as that key's default.
fn check_recorded_config(dir: &Path, src: &Path, ck: &Resumed) -> anyhow::Result<()> {
    let summary = dir.join("summary.json");
    let record = src.join(crate::rundir::RECORD);
    let (file, key) = if src == dir && summary.exists() {
        (summary, Some("config"))
    } else if record.exists() {
        (record, None)
    } else {
        return Ok(());
    };
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("cannot read {}", file.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON: restore it or remove it", file.display()))?;
    let recorded = match key {
        Some(k) => match doc.get(k) {
            Some(v) => v.clone(),
            None => bail!("{} has no `{k}`: restore it or remove it", file.display()),
        },
        None => doc,
    };
    let recorded = granlift_runfile::RunFile::from_value(recorded).map_err(|e| {
        anyhow::anyhow!(
            "{} records a configuration this granlift cannot read ({e}): restore it or remove it",
            file.display()
        )
    })?;
    let have = crate::rundir::config_doc(&recorded.engine, &recorded.output)?;
    let want = crate::rundir::config_doc(ck.sim.config(), &ck.output)?;
    let label = format!(
        "in {}",
        file.file_name().unwrap_or_default().to_string_lossy()
    );
    if let Some(d) = crate::cmd::sweep::layout::first_difference_in(
        &have,
        &want,
        "config",
        (&label, "in the checkpoint"),
    ) {
        bail!(
            "{} is not the checkpoint of the run {} records: {d}; nothing was resumed (restore the run's own checkpoint.bin, or start it again)",
            src.join(CHECKPOINT).display(),
            file.display()
        );
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let stop = crate::interrupt::stop_signals();
    type Start = Result<(Simulation, granlift_runfile::OutputConfig), Resumed>;
    let (out, partial, created, start): (PathBuf, PathBuf, bool, Start) = match &args.resume {
        Some(given) => {
            // A partial directory given itself (`.NAME.partial-PID`) resumes the run of NAME,
            // whose results then go to NAME, not into the hidden directory.
            let named = given.file_name().map(|n| n.to_string_lossy().into_owned());
            let dir = &match named
                .as_deref()
                .and_then(|n| n.strip_prefix('.'))
                .and_then(|n| n.rsplit_once(".partial-"))
            {
                Some((name, pid)) if !name.is_empty() && pid.parse::<u32>().is_ok() => {
                    crate::files::parent_of(given).join(name)
                }
                _ => given.clone(),
            };
            let src = resume_source(dir)?;
            // The checkpoint is read and checked before anything moves: a refused resume
            // leaves the directories as they were.
            let resumed = read_checkpoint(&src)?
                .with_context(|| format!("no checkpoint in {}", src.display()))?;
            // A stopped run's published results record its configuration: the checkpoint
            // beside them must be of that configuration.
            check_recorded_config(dir, &src, &resumed)?;
            let partial = crate::files::partial_sibling(dir)?;
            if src != partial {
                let _ = std::fs::remove_dir_all(&partial);
                std::fs::rename(&src, &partial).with_context(|| {
                    format!("cannot move {} to {}", src.display(), partial.display())
                })?;
            }
            // The published partial results, if any, are about to be replaced.
            let created = !dir.exists();
            if created {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            eprintln!(
                "granlift: resuming {} at step {} of {}",
                dir.display(),
                resumed.sim.steps(),
                resumed.sim.config().run.thermal_steps + resumed.sim.config().run.measure_steps
            );
            (dir.clone(), partial, created, Err(resumed))
        }
        None => {
            let cfg = load_config(args.config.as_deref(), &args.set)?;
            let before = granlift_engine::sanity::before(&cfg.engine);
            tell(&before);
            if !granlift_engine::sanity::valid(&before) && !args.allow_unphysical {
                eprintln!("granlift: error: the configuration is past a hard sanity limit (docs/model.md, \"Sanity checks\"); --allow-unphysical runs it anyway");
                return Ok(ExitCode::from(3));
            }
            // The output is reserved and its partial directory created before the first
            // step, so that an unwritable destination fails now and not after the run.
            let (out, created) = reserve_output(args.out.as_deref())?;
            let partial = crate::files::partial_sibling(&out)?;
            let _ = std::fs::remove_dir_all(&partial);
            let made = std::fs::create_dir(&partial)
                .with_context(|| format!("cannot create {}", partial.display()))
                .and_then(|()| {
                    // The record of the configuration is also the test that it can be written.
                    let doc = crate::rundir::config_doc(&cfg.engine, &cfg.output)?;
                    crate::files::write_file_durable(
                        &partial.join(crate::rundir::RECORD),
                        (serde_json::to_string_pretty(&doc)? + "\n").as_bytes(),
                    )
                });
            if let Err(e) = made {
                let _ = std::fs::remove_dir_all(&partial);
                if created {
                    let _ = std::fs::remove_dir(&out);
                }
                return Err(e);
            }
            let sim = match Simulation::new(cfg.engine) {
                Ok(s) => s,
                Err(e) => {
                    let _ = std::fs::remove_dir_all(&partial);
                    if created {
                        let _ = std::fs::remove_dir(&out);
                    }
                    return Err(e.into());
                }
            };
            (out, partial, created, Ok((sim, cfg.output)))
        }
    };
    let total = match &start {
        Ok((s, _)) => s.config().run.thermal_steps + s.config().run.measure_steps,
        Err(r) => r.sim.config().run.thermal_steps + r.sim.config().run.measure_steps,
    };
    let done = match &start {
        Ok(_) => 0,
        Err(r) => r.sim.steps(),
    };
    let thermal = match &start {
        Ok((s, _)) => s.config().run.thermal_steps,
        Err(r) => r.sim.config().run.thermal_steps,
    };
    let mut told: Vec<Finding> = Vec::new();
    let result = (|| -> anyhow::Result<(Summary, bool)> {
        let bar = crate::progress::bar(
            total,
            "{elapsed_precise} {msg} [{bar:40}] {pos}/{len} steps ({eta} left)",
            args.quiet,
        );
        bar.set_position(done);
        // The phase: thermalisation up to run.thermal_steps, measurement after.
        let phase = |at: u64| {
            if at < thermal {
                "thermalisation"
            } else {
                "measurement   "
            }
        };
        bar.set_message(phase(done));
        let r = run_into(
            start,
            &partial,
            &mut |k| {
                bar.inc(k);
                bar.set_message(phase(bar.position()));
            },
            &|| stop.requested(),
            &mut |f| {
                bar.suspend(|| tell(std::slice::from_ref(f)));
                told.push(f.clone());
            },
        )?;
        bar.finish_and_clear();
        crate::files::publish_dir(&partial, &out)?;
        if !r.1 {
            // Every result is in place: the finished run's checkpoint goes.
            crate::rundir::remove_checkpoint(&out)?;
        }
        Ok(r)
    })();
    let (summary, interrupted) = match result {
        Ok(r) => r,
        Err(e) => {
            // A run that could not write keeps its checkpoint, if it has one, for --resume
            // once the disk has room; one whose physics failed (deterministically: it would
            // fail again) leaves nothing.
            let physics = e.chain().any(|c| c.is::<granlift_engine::EngineError>());
            if partial.join(CHECKPOINT).exists() && !physics {
                eprintln!(
                    "granlift: nothing is lost: the last checkpoint is kept in {}; once the cause is fixed (disk space, file size limit...), granlift run --resume {} finishes the run",
                    partial.display(),
                    out.display()
                );
            } else {
                let _ = std::fs::remove_dir_all(&partial);
                if created {
                    let _ = std::fs::remove_dir(&out);
                }
                if !physics {
                    eprintln!(
                        "granlift: the run stopped before its first checkpoint was written, so there is nothing to resume: once the cause is fixed (disk space, file size limit...), run it again"
                    );
                }
            }
            return Err(e);
        }
    };
    report(args, &out, &summary, interrupted, &stop, total, &told)
}

/// Prints the outcome and chooses the exit status.
fn report(
    args: &RunArgs,
    out: &Path,
    summary: &Summary,
    interrupted: bool,
    stop: &Stop,
    total: u64,
    told: &[Finding],
) -> anyhow::Result<ExitCode> {
    // What the checks before the run and those during it have not said yet.
    let said = |w: &Finding| {
        granlift_engine::sanity::before(&summary.config).contains(w)
            || told
                .iter()
                .any(|t| t.code == w.code && t.severity == w.severity)
    };
    let fresh: Vec<Finding> = summary
        .warnings
        .iter()
        .filter(|w| !said(w))
        .cloned()
        .collect();
    tell(&fresh);
    if interrupted {
        eprintln!(
            "granlift: stopped by {} after {} of {total} steps; partial results and a checkpoint written to {} (granlift run --resume {} continues)",
            stop.name(),
            summary.steps,
            out.display(),
            out.display()
        );
        return Ok(ExitCode::from(stop.exit_code().unwrap_or(130)));
    }
    if !args.quiet {
        let est = |e: &granlift_engine::Estimate| match (e.mean, e.sem) {
            (None, _) => "n/a (no measured step)".to_string(),
            (Some(m), Some(s)) => format!("{m:.3} ± {s:.3}"),
            (Some(m), None) => format!("{m:.3} ± n/a (fewer than 2 complete blocks)"),
        };
        println!("wrote {}", out.display());
        println!(
            "lift = {}   drag = {}",
            est(&summary.lift),
            est(&summary.drag)
        );
        if let Ok(Some(t)) = granlift::report::theory_beside(summary) {
            println!(
                "theory at nu = {:.4}, e = {:.4}: lift = {:.3}, drag = {:.3} (enlarged by d/2: drag = {:.3}); expect about half the theory's lift at a = 10, a quarter at a = 40 (the shock, docs/reproduction.md)",
                t.nu, t.e, t.lift, t.drag, t.drag_enlarged
            );
        }
        println!(
            "{:.2} ns per particle-step",
            summary.perf.ns_per_particle_step
        );
    }
    if !summary.valid {
        eprintln!(
            "granlift: the run went past a hard sanity limit: its results are flagged \"valid\": false in {}/summary.json",
            out.display()
        );
        if !args.allow_unphysical {
            return Ok(ExitCode::from(3));
        }
    }
    Ok(ExitCode::SUCCESS)
}
