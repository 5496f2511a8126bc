//! `granlift sweep`: grids of runs with ensembles, on one machine or a cluster
//! (docs/sweeps.md).
//!
//! - `plan FILE`: the task list and its cost.
//! - `tasks FILE`: one task id per line (for GNU parallel and other schedulers).
//! - `run FILE --out DIR`: runs the tasks (all, a shard, or one) into the sweep directory,
//!   skipping those already done, so that rerunning resumes.
//! - `status DIR`: done, running, stale, failed and missing tasks, per shard.
//! - `merge DIR... --out TABLE_DIR`: the ensemble table of one or several sweep directories.
//! - `slurm FILE --out DIR`: sbatch scripts for a SLURM job array and its merge job.

pub mod exec;
pub mod layout;
pub mod merge;
mod plan;
pub mod slurm;
mod status;

use anyhow::Context;
use clap::{Args, Subcommand};
use granlift_sweep::{Shard, Sweep, Task};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `granlift sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: SweepCommand,
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Print the task list (id, name, parameters, seed) and its estimated cost.
    Plan(plan::PlanArgs),
    /// Print the task ids, one per line (e.g. `granlift sweep tasks F | parallel granlift sweep run F --out D --task {}`).
    Tasks(TasksArgs),
    /// Run the tasks of a sweep into a sweep directory; rerun to resume.
    Run(exec::ExecArgs),
    /// Report which tasks of a sweep directory are done, running, stale, failed or missing.
    Status(status::StatusArgs),
    /// Combine sweep directories (shards from several machines) into the ensemble table.
    Merge(merge::MergeArgs),
    /// Write (and with --submit, submit) sbatch scripts for a SLURM job array and its merge.
    Slurm(slurm::SlurmArgs),
}

/// Flags of `granlift sweep tasks`.
#[derive(Debug, Args)]
struct TasksArgs {
    /// The sweep file (TOML, or JSON by the extension `.json`).
    file: PathBuf,
    /// Only the tasks of shard I of N (1 <= I <= N).
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
}

/// Reads and validates a sweep file: TOML, or JSON when the extension is `.json` (any case).
pub fn load_sweep(path: &Path) -> anyhow::Result<Sweep> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    let json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if json {
        crate::json::object(&text)
            .with_context(|| format!("sweep file {} is not valid JSON", path.display()))?;
    }
    Sweep::parse(crate::json::without_bom(&text), json)
        .with_context(|| format!("in sweep file {}", path.display()))
}

/// The tasks selected by `--shard` or `--task` (all when neither is given).
pub fn select(
    sweep: &Sweep,
    shard: Option<Shard>,
    task: Option<usize>,
) -> anyhow::Result<Vec<&Task>> {
    let tasks = sweep.tasks();
    if let Some(k) = task {
        let t = tasks.get(k).with_context(|| {
            format!(
                "--task {k}: the sweep has tasks 0..={}",
                tasks.len().saturating_sub(1)
            )
        })?;
        return Ok(vec![t]);
    }
    Ok(tasks
        .iter()
        .filter(|t| shard.is_none_or(|s| s.contains(t.id)))
        .collect())
}

/// The `--jobs` value: as given (at least 1), or the number of cores.
pub fn jobs(given: Option<usize>) -> anyhow::Result<usize> {
    match given {
        Some(0) => anyhow::bail!("--jobs must be >= 1"),
        Some(j) => Ok(j),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// Particle-steps of a task.
pub fn particle_steps(t: &Task) -> u64 {
    let r = &t.config.engine.run;
    t.config.engine.system.n * (r.thermal_steps + r.measure_steps)
}

/// Runs the subcommand.
pub fn run(args: &SweepArgs) -> anyhow::Result<ExitCode> {
    match &args.command {
        SweepCommand::Plan(a) => plan::run(a),
        SweepCommand::Tasks(a) => {
            let sweep = load_sweep(&a.file)?;
            let mut out = String::new();
            for t in select(&sweep, a.shard, None)? {
                out += &format!("{}\n", t.id);
            }
            print!("{out}");
            Ok(ExitCode::SUCCESS)
        }
        SweepCommand::Run(a) => exec::run(a),
        SweepCommand::Status(a) => status::run(a),
        SweepCommand::Merge(a) => merge::run(a),
        SweepCommand::Slurm(a) => slurm::run(a),
    }
}
