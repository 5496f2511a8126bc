//! `granlift reproduce`: the paper's study in one command (docs/reproduction.md).
//!
//! A preset is a sweep file shipped with granlift (`presets/paper-full.toml`,
//! `presets/paper-quick.toml`, built into the binary; `--print` shows it). `reproduce` runs its
//! tasks into `DIR/sweep/` exactly as `granlift sweep run` does — resumable, `--jobs`,
//! `--shard I/N` — and once every task is done, merges them into `DIR/table/` and draws the
//! figures, `report.md`, `report.html` and `claims.json` into `DIR`. With `--slurm` it writes (and with
//! `--submit` submits) the job array of the tasks and a last job that runs this command again
//! to merge and draw.

use super::sweep::exec::{execute, ExecOptions};
use super::sweep::layout::{Layout, State};
use super::sweep::merge::MergeArgs;
use super::sweep::slurm::{scripts, LastJob, SlurmOptions};
use anyhow::Context;
use clap::{Args, ValueEnum};
use granlift_sweep::{Shard, Sweep};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The shipped presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// Every figure and claim in under 30 minutes on 2 cores: 5 tilts, 4 (N = 2500) and 3
    /// (N = 10000) runs per point, 1.2·10⁵ steps per run.
    Quick,
    /// The study as published: 11 tilts, 20 and 10 runs per point, 10⁵ + 10⁶ steps
    /// (`granlift sweep plan` of it gives its cost: about 19 hours on 2 cores here).
    Full,
}

impl Preset {
    fn name(self) -> &'static str {
        match self {
            Preset::Quick => "quick",
            Preset::Full => "full",
        }
    }

    /// The preset's sweep file.
    pub fn text(self) -> &'static str {
        match self {
            Preset::Quick => include_str!("../../../../presets/paper-quick.toml"),
            Preset::Full => include_str!("../../../../presets/paper-full.toml"),
        }
    }
}

/// Flags of `granlift reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Which preset [one of --preset and --sweep is needed].
    #[arg(long, value_enum, required_unless_present = "sweep")]
    preset: Option<Preset>,
    /// A sweep file of your own instead of a preset (e.g. a copy of one, changed).
    #[arg(long, value_name = "FILE", conflicts_with = "preset")]
    sweep: Option<PathBuf>,
    /// Print the preset's sweep file and exit.
    #[arg(long)]
    print: bool,
    /// Output directory: DIR/sweep (the runs), DIR/table (merged), figures and report.
    #[arg(long, value_name = "DIR", required_unless_present = "print")]
    out: Option<PathBuf>,
    /// Runs at once, each on one thread [default: the number of cores].
    #[arg(long, value_name = "J", allow_hyphen_values = true)]
    jobs: Option<usize>,
    /// Only the tasks of shard I of N; the figures are drawn by the run that finds every
    /// task done.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Write a SLURM job array for the tasks and a last job that merges and draws, instead of
    /// running here (see `granlift sweep slurm`).
    #[arg(long)]
    slurm: bool,
    #[command(flatten)]
    slurm_opts: SlurmOptions,
    /// No progress bar and no line per task.
    #[arg(long)]
    quiet: bool,
}

/// A paragraph on what was run, for the report.
fn about(sweep: &Sweep, source: &str) -> String {
    let mut s = format!(
        "From {source}: {} runs of {} grid points in {} grids.",
        sweep.tasks().len(),
        sweep.point_count(),
        sweep.grids().len()
    );
    for g in sweep.grids() {
        let Some(p) = g.points.first() else { continue };
        let c = &sweep.tasks()[p.tasks[0]].config;
        s += &format!(
            " Grid `{}`: {} points x {} runs, N = {}, L = {} x {}, {} + {} steps.",
            g.name.as_deref().unwrap_or("-"),
            g.points.len(),
            g.members.len(),
            c.engine.system.n,
            c.engine.system.lx,
            c.engine.system.ly,
            c.engine.run.thermal_steps,
            c.engine.run.measure_steps
        );
    }
    s
}

/// Merges the sweep directory and draws the paper's figures into `out`.
pub fn merge_and_draw(sweep_dir: &Path, out: &Path, about: &str) -> anyhow::Result<ExitCode> {
    let code = super::sweep::merge::run(&MergeArgs {
        dirs: vec![sweep_dir.to_path_buf()],
        out: out.join("table"),
        allow_missing: false,
        force: true,
    })?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    let o = crate::paper::figures(&out.join("table"), out, about, true)?;
    let claims = std::fs::read_to_string(out.join("claims.json")).unwrap_or_default();
    println!(
        "wrote {} figures, report.md, report.html and claims.json to {}{}",
        o.figures.len(),
        out.display(),
        if o.skipped.is_empty() {
            String::new()
        } else {
            format!(" ({} skipped: see report.md)", o.skipped.len())
        }
    );
    let v: serde_json::Value = serde_json::from_str(&claims).unwrap_or_default();
    for (k, c) in v.as_object().into_iter().flatten() {
        if let Some(verdict) = c.get("verdict").and_then(|x| x.as_str()) {
            println!(
                "  {k}: {} ± {}: {verdict}",
                c["value"]
                    .as_f64()
                    .map_or("-".into(), |x| format!("{x:.3}")),
                c["sem"].as_f64().map_or("-".into(), |x| format!("{x:.3}"))
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs the subcommand.
pub fn run(args: &ReproduceArgs) -> anyhow::Result<ExitCode> {
    let (text, json, source) = match (args.preset, &args.sweep) {
        (Some(p), _) => (
            p.text().to_string(),
            false,
            format!("preset `{}` (presets/paper-{}.toml)", p.name(), p.name()),
        ),
        (None, Some(f)) => (
            std::fs::read_to_string(f).with_context(|| format!("cannot read {}", f.display()))?,
            f.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json")),
            format!("sweep file {}", f.display()),
        ),
        (None, None) => anyhow::bail!("give --preset or --sweep"),
    };
    if args.print {
        print!("{text}");
        return Ok(ExitCode::SUCCESS);
    }
    let sweep = Sweep::parse(&text, json).with_context(|| format!("in {source}"))?;
    let out = args.out.clone().context("--out is needed")?;
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let out = std::fs::canonicalize(&out)?;
    let sweep_dir = out.join("sweep");
    let mut about = about(&sweep, &source);
    if args.preset == Some(Preset::Quick) {
        about += " Against the full study (presets/paper-full.toml), the quick preset has 5 tilts instead of 11 (steps of π/8, not π/20), 4 and 3 runs per point instead of 20 and 10, and runs of 1.2·10⁵ steps instead of 1.1·10⁶; the unguarded friction variant has 2 runs at the 3 interior tilts. Its errors are honest for what it ran, and themselves uncertain by ±30–40 % with 3 or 4 runs.";
    }
    if args.slurm {
        let mut again = vec!["reproduce".to_string()];
        match (args.preset, &args.sweep) {
            (Some(p), _) => again.extend(["--preset".into(), p.name().into()]),
            (None, Some(f)) => again.extend([
                "--sweep".into(),
                std::fs::canonicalize(f)?.to_string_lossy().into_owned(),
            ]),
            _ => {}
        }
        again.extend([
            "--out".into(),
            out.to_string_lossy().into_owned(),
            "--jobs".into(),
            "1".into(),
            "--quiet".into(),
        ]);
        return scripts(
            &sweep,
            &sweep_dir,
            false,
            &args.slurm_opts,
            LastJob::Granlift(again, out),
        );
    }
    let code = execute(
        &sweep,
        &ExecOptions {
            out: sweep_dir.clone(),
            jobs: args.jobs,
            shard: args.shard,
            task: None,
            update: false,
            allow_unphysical: false,
            quiet: args.quiet,
        },
    )?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    let layout = Layout::new(&sweep_dir);
    let mut left = 0;
    for t in sweep.tasks() {
        if !matches!(layout.state(t)?, State::Done) {
            left += 1;
        }
    }
    if left > 0 {
        println!(
            "{left} task(s) of other shards are not done yet; once they are (in {}), run `granlift reproduce` without --shard on it to merge and draw",
            sweep_dir.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    merge_and_draw(&sweep_dir, &out, &about)
}
