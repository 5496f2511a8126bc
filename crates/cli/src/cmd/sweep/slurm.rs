//! `granlift sweep slurm`: sbatch scripts that run a sweep as a SLURM job array, one task per
//! array element, and a merge job that starts when every element has succeeded
//! (docs/sweeps.md, "On a SLURM cluster").
//!
//! Written into `DIR/slurm/`: `array.sbatch` (element `i` runs `granlift sweep run
//! DIR/sweep.json --out DIR --task i`), `merge.sbatch` (`granlift sweep merge DIR --out
//! TABLE_DIR --force`) and `submit.sh`, which submits the array and then the merge with
//! `--dependency=afterok:ARRAY --kill-on-invalid-dep=yes`; logs go to `DIR/slurm/logs/`. A
//! sweep with more tasks than the cluster's `MaxArraySize` allows elements is split into
//! fewer elements that each run one shard (`--shard i+1/E`), several tasks apiece. Because
//! every element is a `sweep run`, a resubmission skips the tasks already done.

use super::layout::Layout;
use super::{load_sweep, particle_steps};
use anyhow::{bail, Context};
use clap::Args;
use granlift_sweep::Sweep;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// A path as the value of an `#SBATCH` option: double-quoted where it holds white space
/// (sbatch splits its directives at white space outside quotes); a path with a double quote
/// or a line break cannot be written there.
fn sbatch_path(p: &std::path::Path) -> anyhow::Result<String> {
    let s = p.to_string_lossy();
    if s.contains('"') || s.contains('\n') {
        bail!(
            "{} holds a double quote or a line break, which an #SBATCH line cannot carry: give another --out",
            p.display()
        );
    }
    Ok(if s.contains(char::is_whitespace) {
        format!("\"{s}\"")
    } else {
        s.into_owned()
    })
}

/// Flags of `granlift sweep slurm`.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The sweep file (TOML, or JSON by the extension `.json`).
    file: PathBuf,
    /// The sweep directory (on a filesystem the compute nodes share).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Output directory of the merged table [default: DIR/table].
    #[arg(long, value_name = "TABLE_DIR")]
    table: Option<PathBuf>,
    /// Record this sweep in DIR even if DIR holds another one (as for `sweep run`).
    #[arg(long)]
    update: bool,
    #[command(flatten)]
    opts: SlurmOptions,
}

/// How to run a sweep on SLURM (`granlift sweep slurm`, `granlift reproduce --slurm`).
#[derive(Debug, Args, Clone, Default)]
pub struct SlurmOptions {
    /// At most P array elements running at once (sbatch `--array=...%P`).
    #[arg(long, value_name = "P")]
    pub array_limit: Option<usize>,
    /// Wall-time limit of each array element [default: 1.5 x the estimate at 30 ns per
    /// particle-step, at least 00:10:00].
    #[arg(long, value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// SLURM partition.
    #[arg(long, value_name = "NAME")]
    pub partition: Option<String>,
    /// Submit the array and the final job (needs `sbatch` on PATH).
    #[arg(long)]
    pub submit: bool,
    /// The granlift binary as the compute nodes see it [default: this binary].
    #[arg(long, value_name = "PATH")]
    pub granlift: Option<PathBuf>,
    /// Largest array the cluster accepts [default: MaxArraySize from `scontrol show config`,
    /// or SLURM's default 1001].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub max_array_size: Option<usize>,
    /// Further `#SBATCH` options for both jobs, e.g. `--sbatch=--account=myproject`
    /// (repeatable).
    #[arg(long = "sbatch", value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
}

/// The job that runs once the whole array has succeeded.
pub enum LastJob {
    /// `granlift sweep merge DIR --out TABLE --force` (TABLE default `DIR/table`).
    Merge(Option<PathBuf>),
    /// `granlift ARGS...` (e.g. a `reproduce` that draws the figures), with a name and where
    /// its result goes (for the messages).
    Granlift(Vec<String>, PathBuf),
}

/// Quotes a string for the shell (single quotes).
fn sh(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

fn sh_path(p: &Path) -> String {
    sh(&p.to_string_lossy())
}

/// Checks a SLURM time limit: `MM:SS`, `HH:MM:SS` or `D-HH:MM:SS`.
fn check_time(t: &str) -> anyhow::Result<()> {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let numeric = |s: &str| !s.is_empty() && s.len() <= 3 && s.bytes().all(|b| b.is_ascii_digit());
    let ok = days.is_none_or(numeric)
        && (2..=3).contains(&parts.len())
        && parts.iter().all(|p| numeric(p))
        && parts[1..]
            .iter()
            .all(|p| p.parse::<u32>().is_ok_and(|v| v < 60));
    if !ok {
        bail!("--time `{t}`: expected HH:MM:SS, MM:SS or D-HH:MM:SS");
    }
    Ok(())
}

/// `D-HH:MM:SS` (or `HH:MM:SS` under a day) for a number of seconds.
fn format_time(s: u64) -> String {
    let (d, h, m, sec) = (s / 86_400, s % 86_400 / 3600, s % 3600 / 60, s % 60);
    if d > 0 {
        format!("{d}-{h:02}:{m:02}:{sec:02}")
    } else {
        format!("{h:02}:{m:02}:{sec:02}")
    }
}

/// The cluster's `MaxArraySize`, if `scontrol` answers.
fn max_array_size() -> Option<usize> {
    let out = std::process::Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .ok()?;
    String::from_utf8_lossy(&out.stdout).lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// Runs `sbatch --parsable ARGS...` and returns the job id.
fn sbatch(args: &[&str]) -> anyhow::Result<String> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .context("cannot run sbatch (is SLURM installed here?); the scripts are written, submit them with submit.sh")?;
    if !out.status.success() {
        bail!(
            "sbatch {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let id = String::from_utf8_lossy(&out.stdout);
    let id = id.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        bail!("sbatch answered `{id}` instead of a job id");
    }
    Ok(id)
}

/// Runs the subcommand.
pub fn run(args: &SlurmArgs) -> anyhow::Result<ExitCode> {
    let sweep = load_sweep(&args.file)?;
    let table = match &args.table {
        Some(t) if t.is_absolute() => Some(t.clone()),
        Some(t) => Some(std::env::current_dir()?.join(t)),
        None => None,
    };
    scripts(
        &sweep,
        &args.out,
        args.update,
        &args.opts,
        LastJob::Merge(table),
    )
}

/// Writes (and with `submit`, submits) the array of `sweep` into the sweep directory `out`
/// and the job that follows it.
pub fn scripts(
    sweep: &Sweep,
    out: &Path,
    update: bool,
    args: &SlurmOptions,
    last: LastJob,
) -> anyhow::Result<ExitCode> {
    if let Some(t) = &args.time {
        check_time(t)?;
    }
    if let Some(p) = &args.partition {
        if p.is_empty()
            || !p
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"_-.,".contains(&b))
        {
            bail!("--partition `{p}`: expected a SLURM partition name");
        }
    }
    if args.max_array_size == Some(0) {
        bail!("--max-array-size must be >= 1 (the cluster's MaxArraySize, `scontrol show config`)");
    }
    if args.array_limit == Some(0) {
        bail!("--array-limit must be >= 1");
    }
    if let Some(o) = args
        .sbatch
        .iter()
        .find(|o| !o.starts_with('-') || o.contains('\n'))
    {
        bail!("--sbatch `{o}`: expected one sbatch option such as --account=NAME");
    }
    let layout = Layout::new(out);
    layout.prepare(sweep, update)?;
    let root =
        std::fs::canonicalize(out).with_context(|| format!("cannot resolve {}", out.display()))?;
    let slurm = root.join("slurm");
    std::fs::create_dir_all(slurm.join("logs"))
        .with_context(|| format!("cannot create {}", slurm.display()))?;
    let exe = match &args.granlift {
        Some(p) => p.clone(),
        None => std::env::current_exe()
            .and_then(std::fs::canonicalize)
            .context("cannot find this binary; give --granlift")?,
    };
    let (last_cmd, result) = match last {
        LastJob::Merge(t) => {
            let table = t.unwrap_or_else(|| root.join("table"));
            (
                format!(
                    "sweep merge {} --out {} --force",
                    sh_path(&root),
                    sh_path(&table)
                ),
                table,
            )
        }
        LastJob::Granlift(a, result) => (
            a.iter().map(|s| sh(s)).collect::<Vec<_>>().join(" "),
            result,
        ),
    };
    let tasks = sweep.tasks().len();
    let max = args
        .max_array_size
        .or_else(max_array_size)
        .unwrap_or(1001)
        .max(1);
    // Elements 0..E-1: one task each when the cluster allows that many, else one shard each.
    let per = tasks.div_ceil(max);
    let elements = tasks.div_ceil(per);
    let time = match &args.time {
        Some(t) => t.clone(),
        None => {
            let biggest = sweep.tasks().iter().map(particle_steps).max().unwrap_or(0);
            let est = biggest as f64 * per as f64 * 30e-9 * 1.5;
            format_time((est.ceil() as u64).max(600))
        }
    };
    let dir = sh_path(&root);
    let mut common = String::new();
    if let Some(p) = &args.partition {
        common += &format!("#SBATCH --partition={p}\n");
    }
    for o in &args.sbatch {
        common += &format!("#SBATCH {o}\n");
    }
    let name = root
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy().into_owned())
        .replace(
            |c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '_',
            "_",
        );
    let select = if per == 1 {
        "--task \"$SLURM_ARRAY_TASK_ID\"".to_string()
    } else {
        format!("--shard \"$((SLURM_ARRAY_TASK_ID + 1))/{elements}\"")
    };
    let limit = args.array_limit.map_or(String::new(), |p| format!("%{p}"));
    let array = format!(
        "#!/bin/bash
# The tasks of a granlift sweep as a SLURM job array (written by `granlift sweep slurm`;
# docs/sweeps.md). {tasks} task(s) in {elements} element(s), {per} task(s) each.
#SBATCH --job-name=granlift-{name}
#SBATCH --array=0-{last}{limit}
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time={time}
#SBATCH --output={task_log}
#SBATCH --open-mode=append
{common}set -euo pipefail
exec {exe} sweep run {dir}/sweep.json --out {dir} {select} --jobs 1
",
        last = elements - 1,
        task_log = sbatch_path(&slurm.join("logs").join("task-%a.out"))?,
        exe = sh_path(&exe),
    );
    let merge = format!(
        "#!/bin/bash
# Runs once every array element has succeeded (written by `granlift sweep slurm`).
#SBATCH --job-name=granlift-{name}-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output={merge_log}
{common}set -euo pipefail
exec {exe} {last_cmd}
",
        merge_log = sbatch_path(&slurm.join("logs").join("merge.out"))?,
        exe = sh_path(&exe),
    );
    let submit = "#!/bin/bash
# Submits the job array, then the merge job to start when all of it has succeeded
# (written by `granlift sweep slurm`).
set -euo pipefail
cd \"$(dirname \"$0\")\"
array=$(sbatch --parsable array.sbatch)
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:\"$array\" --kill-on-invalid-dep=yes merge.sbatch)
merge=${merge%%;*}
echo \"array job $array, merge job $merge\"
"
    .to_string();
    for (file, text) in [
        ("array.sbatch", &array),
        ("merge.sbatch", &merge),
        ("submit.sh", &submit),
    ] {
        crate::files::write_atomic(&slurm.join(file), text.as_bytes())?;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(
            slurm.join("submit.sh"),
            std::fs::Permissions::from_mode(0o755),
        )?;
    }
    println!(
        "wrote {0}/array.sbatch ({tasks} task(s) in {elements} array element(s), --time={time}), {0}/merge.sbatch, {0}/submit.sh",
        slurm.display()
    );
    if args.submit {
        let a = sbatch(&[&slurm.join("array.sbatch").to_string_lossy()])?;
        let m = sbatch(&[
            &format!("--dependency=afterok:{a}"),
            "--kill-on-invalid-dep=yes",
            &slurm.join("merge.sbatch").to_string_lossy(),
        ])?;
        println!(
            "submitted: array job {a}, final job {m} (results in {})",
            result.display()
        );
    } else {
        println!("submit with: {}", slurm.join("submit.sh").display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_quoting() {
        for ok in ["00:10:00", "10:00", "1-00:00:00", "120:00:00"] {
            assert!(check_time(ok).is_ok(), "{ok}");
        }
        for bad in [
            "10",
            "aa:bb",
            "00:61:00",
            "1-2-3:00:00",
            "",
            "00:10:00\n#SBATCH",
        ] {
            assert!(check_time(bad).is_err(), "{bad}");
        }
        assert_eq!(format_time(600), "00:10:00");
        assert_eq!(format_time(90_061), "1-01:01:01");
        assert_eq!(sh("a'b"), "'a'\\''b'");
    }
}
