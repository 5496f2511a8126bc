//! `granlift sweep merge`: the ensemble table of one or several sweep directories
//! (docs/sweeps.md, "Merged table").
//!
//! The directories must hold the same sweep (`sweep.json`); each task's run is taken from the
//! first directory, in the order given, that has it, and must carry the task's configuration.
//! Runs are reduced per grid point in member order ([`granlift_sweep::ensemble`]), so the
//! table does not depend on how the tasks were split over machines or processes.

use super::layout::Layout;
use crate::csv::{cell, read_table, text_cell, write_table};
use anyhow::{bail, Context};
use clap::Args;
use granlift_engine::Summary;
use granlift_sweep::ensemble::{average_tables, Combine, Table};
use granlift_sweep::{PointStats, Quantity};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `granlift sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Sweep directories (shards run on different machines, or one).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output directory of the table (must not exist or be empty, unless --force).
    #[arg(long, value_name = "TABLE_DIR")]
    pub out: PathBuf,
    /// Merge what there is: points with missing or failed tasks get the runs they have
    /// (and empty cells where none), instead of an error.
    #[arg(long)]
    pub allow_missing: bool,
    /// Replace TABLE_DIR if it exists.
    #[arg(long)]
    pub force: bool,
}

/// The file by which `--force` recognises a table written by `granlift sweep merge`.
pub const MARKER: &str = ".granlift-merge";
const MARKER_TEXT: &str =
    "a table written by `granlift sweep merge`; `--force` replaces only directories holding this file\n";
/// What a merge writes at the top of its table directory: all `--force` may replace.
const TABLE_ENTRIES: [&str; 4] = [MARKER, "points.csv", "points.json", "points"];

/// Refuses `--force` where it would delete what `granlift sweep merge` did not write: `out`
/// may not exist, or be empty, or be an earlier table (its marker file and nothing but a
/// table's entries); it may never be, or hold, an input directory or the current directory.
fn check_replaceable(out: &std::path::Path, inputs: &[PathBuf]) -> anyhow::Result<()> {
    if !out.exists() {
        return Ok(());
    }
    let real = std::fs::canonicalize(out)
        .with_context(|| format!("cannot resolve output directory {}", out.display()))?;
    let here = std::env::current_dir()
        .and_then(std::fs::canonicalize)
        .context("cannot find the current directory")?;
    if here.starts_with(&real) {
        bail!(
            "--out {} is the current directory or holds it: --force never replaces it; give a new directory, e.g. --out {}",
            out.display(),
            out.join("table").display()
        );
    }
    for d in inputs {
        let d = std::fs::canonicalize(d).unwrap_or_else(|_| d.clone());
        if d.starts_with(&real) {
            bail!(
                "--out {} is or holds the sweep directory {} being merged: --force never replaces its input; give a new directory",
                out.display(),
                d.display()
            );
        }
    }
    if !crate::files::non_empty_dir(out) {
        return Ok(());
    }
    if !real.join(MARKER).is_file() {
        bail!(
            "--out {} is not a table of `granlift sweep merge` (it has no {MARKER}): --force replaces only those; give a new directory, or remove it yourself",
            out.display()
        );
    }
    for e in std::fs::read_dir(&real).with_context(|| format!("cannot read {}", out.display()))? {
        let name = e?.file_name();
        if !TABLE_ENTRIES.iter().any(|t| name == *t) {
            bail!(
                "--out {} holds {}, which `granlift sweep merge` did not write: --force would delete it; move it away, or give a new directory",
                out.display(),
                real.join(&name).display()
            );
        }
    }
    Ok(())
}

/// The directory to write the table into, checked before any work: a new path as given; an
/// existing directory resolved (a symbolic link is written through, to the directory it
/// names) and refused if it is a mount point or otherwise cannot be renamed over (the table
/// is built beside it and moved into place).
fn table_dir(out: &Path) -> anyhow::Result<PathBuf> {
    if !out.exists() {
        return Ok(out.to_path_buf());
    }
    if !out.is_dir() {
        bail!("--out {} exists and is not a directory", out.display());
    }
    if crate::files::mount_point(out) {
        bail!(
            "--out {} is a mount point: the table is built beside it and renamed into place, which a mount point refuses; give a new directory inside it, e.g. --out {}",
            out.display(),
            out.join("table").display()
        );
    }
    if crate::files::non_empty_dir(out) {
        // An earlier table, which `--force` replaces (check_replaceable has said so).
        return std::fs::canonicalize(out)
            .with_context(|| format!("cannot resolve output directory {}", out.display()));
    }
    crate::files::replaceable_dir(out, "table")
}

/// A config value as a CSV cell.
fn value_cell(v: &Value) -> String {
    match v {
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.to_string(),
            (_, Some(f)) => f.to_string(),
            _ => n.to_string(),
        },
        Value::String(s) => text_cell(s),
        other => text_cell(&other.to_string()),
    }
}

const QUANTITIES: [&str; 6] = [
    "lift",
    "drag",
    "lift_normal",
    "lift_tangential",
    "drag_normal",
    "drag_tangential",
];

/// The files of a run's snapshot, copied into each point's directory.
const SNAPSHOTS: [&str; 3] = ["snapshot.csv", "snapshot.vtp", "snapshot.xyz"];

fn header(grids: bool, axes: &[&str]) -> Vec<String> {
    let mut h: Vec<String> = grids.then(|| "grid".to_string()).into_iter().collect();
    h.extend(axes.iter().map(|s| s.to_string()));
    h.push("n_runs".into());
    h.push("n_invalid".into());
    for q in QUANTITIES {
        for s in ["mean", "sem", "sem_within"] {
            h.push(format!("{q}_{s}"));
        }
    }
    for c in [
        "nu",
        "nu_sem",
        "theory_lift",
        "theory_drag",
        "theory_drag_enlarged",
        "lift_ratio",
        "lift_ratio_sem",
        "drag_ratio",
        "drag_ratio_sem",
        "coulomb_fraction",
        "coulomb_fraction_sem",
        "coulomb_fraction_contacts",
        "coulomb_fraction_contacts_sem",
        "lift_ad_mean",
        "lift_ad_sem",
        "lift_ac_mean",
        "lift_ac_sem",
        "ad_ac_contacts",
        "ad_ac_mean_vx",
        "ad_ac_mean_vy",
        "point",
    ] {
        h.push(c.into());
    }
    h
}

fn row(grid: Option<&str>, values: &[Value], name: &str, s: &PointStats) -> Vec<String> {
    let mut r: Vec<String> = grid.map(text_cell).into_iter().collect();
    r.extend(values.iter().map(value_cell));
    r.push(s.n_runs.to_string());
    r.push(s.n_invalid.to_string());
    let qs: [&Quantity; 6] = [
        &s.lift,
        &s.drag,
        &s.lift_normal,
        &s.lift_tangential,
        &s.drag_normal,
        &s.drag_tangential,
    ];
    for q in qs {
        r.extend([cell(q.mean), cell(q.sem), cell(q.sem_within)]);
    }
    r.extend(
        [
            s.nu.mean,
            s.nu.sem,
            s.theory_lift,
            s.theory_drag,
            s.theory_drag_enlarged,
            s.lift_ratio,
            s.lift_ratio_sem,
            s.drag_ratio,
            s.drag_ratio_sem,
            s.coulomb_fraction,
            s.coulomb_fraction_sem,
            s.coulomb_fraction_contacts,
            s.coulomb_fraction_contacts_sem,
            s.lift_ad.mean,
            s.lift_ad.sem,
            s.lift_ac.mean,
            s.lift_ac.sem,
            s.ad_ac_contacts,
            s.ad_ac_mean_vx,
            s.ad_ac_mean_vy,
        ]
        .map(cell),
    );
    r.push(text_cell(name));
    r
}

/// How the columns of a run's fields.csv and profiles.csv combine over runs: bins are keys,
/// contact counts add up, mean velocities and forces are weighted by what they were taken over
/// (the grains in a bin for fields, the contacts in an α bin for profiles), the rest
/// (densities, per-step rates) is averaged over the runs.
fn combine(file: &str, column: &str) -> Combine {
    let weight = if file == "fields.csv" {
        "number_density"
    } else {
        "contacts"
    };
    match column {
        "ix" | "iy" | "x" | "y" | "bin" | "alpha_lo" | "alpha_hi" => Combine::Key,
        "contacts" => Combine::Sum,
        "mean_vx" | "mean_vy" | "mean_fn" | "mean_ft" => Combine::WeightedBy(weight.into()),
        _ => Combine::Mean,
    }
}

/// The per-point average of one of the runs' tables, if every run has it.
fn averaged(dirs: &[PathBuf], file: &str) -> anyhow::Result<Option<Table>> {
    let mut tables = Vec::with_capacity(dirs.len());
    for d in dirs {
        let p = d.join(file);
        if !p.exists() {
            return Ok(None);
        }
        tables.push(read_table(&p)?);
    }
    let t = average_tables(&tables, |c| combine(file, c))
        .with_context(|| format!("averaging {file}"))?;
    Ok(Some(t))
}

/// Runs the subcommand.
pub fn run(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    let layouts: Vec<Layout> = args.dirs.iter().map(|d| Layout::new(d)).collect();
    let file = layouts[0].read_sweep_file()?;
    for l in &layouts[1..] {
        if l.read_sweep_file()? != file {
            bail!(
                "{} holds another sweep than {} (compare their sweep.json)",
                l.root.display(),
                layouts[0].root.display()
            );
        }
    }
    if !args.force && crate::files::non_empty_dir(&args.out) {
        bail!(
            "output directory {} exists and is not empty (--force replaces an earlier table of `granlift sweep merge`)",
            args.out.display()
        );
    }
    if args.force {
        check_replaceable(&args.out, &args.dirs)?;
    }
    let out = table_dir(&args.out)?;
    let sweep = layouts[0].read_sweep()?;
    // Each task: (directory of its run, summary), or why there is none.
    let mut found: Vec<Option<(PathBuf, Summary)>> = Vec::with_capacity(sweep.tasks().len());
    let (mut missing, mut failed) = (Vec::new(), Vec::new());
    for t in sweep.tasks() {
        let (mut hit, mut damaged) = (None, None);
        for l in &layouts {
            // A summary that does not read is reported with the failed tasks (what to do
            // included), not a reason to stop the merge of the others — unless a later
            // directory has a good copy of the task, which is then taken.
            let v = match l.summary_json(&t.name) {
                Ok(Some(v)) => v,
                Ok(None) => continue,
                Err(e) => {
                    damaged.get_or_insert(format!("{e:#}"));
                    continue;
                }
            };
            if let Some(d) = Layout::config_difference(t, &v) {
                bail!(
                    "task {} {} in {} was run with another configuration: {d}",
                    t.id,
                    t.name,
                    l.root.display()
                );
            }
            match crate::rundir::summary_of(v) {
                Ok(s) => {
                    hit = Some((l.run_dir(&t.name), s));
                    break;
                }
                Err(e) => {
                    damaged.get_or_insert(format!(
                        "{} is not a granlift summary ({e:#}): remove the directory {} and the next `granlift sweep run` runs the task again",
                        l.run_dir(&t.name).join("summary.json").display(),
                        l.run_dir(&t.name).display()
                    ));
                }
            }
        }
        if hit.is_some() {
            // Taken from a directory with a good copy.
        } else if let Some(e) = damaged {
            failed.push(json!({"id": t.id, "name": t.name, "error": e}));
        } else {
            // A failure on record counts, even with the task's partial directory still there
            // (a refused checkpoint is kept in it).
            let fail = layouts
                .iter()
                .find_map(|l| l.failure_of(&t.name).map(|f| f.error));
            match fail {
                Some(e) => failed.push(json!({"id": t.id, "name": t.name, "error": e})),
                None => missing.push(json!({"id": t.id, "name": t.name})),
            }
        }
        found.push(hit);
    }
    if !(missing.is_empty() && failed.is_empty()) {
        for f in &failed {
            eprintln!(
                "failed: task {} {}: {}",
                f["id"],
                f["name"].as_str().unwrap_or(""),
                f["error"].as_str().unwrap_or("")
            );
        }
        for (k, m) in missing.iter().enumerate() {
            if k == 20 {
                eprintln!("missing: ... and {} more", missing.len() - 20);
                break;
            }
            eprintln!(
                "missing: task {} {}",
                m["id"],
                m["name"].as_str().unwrap_or("")
            );
        }
        if !args.allow_missing {
            eprintln!(
                "granlift sweep merge: {} missing and {} failed task(s) (see `granlift sweep status`); --allow-missing merges what there is",
                missing.len(),
                failed.len()
            );
            return Ok(ExitCode::from(1));
        }
    }
    let keys = sweep.varied_keys();
    let axes: Vec<&str> = keys.iter().map(String::as_str).collect();
    let grids = !sweep.file().grid.is_empty();
    let mut csv = header(grids, &axes).join(",") + "\n";
    let mut points = Vec::with_capacity(sweep.point_count());
    let mut files: Vec<(String, String)> = Vec::new();
    for (grid, point) in sweep.points() {
        let name = &point.name;
        let dir = match &grid.name {
            Some(g) => format!("points/{g}/{name}"),
            None => format!("points/{name}"),
        };
        let label = match &grid.name {
            Some(g) => format!("{g}/{name}"),
            None => name.clone(),
        };
        let runs: Vec<(u64, &(PathBuf, Summary))> = point
            .tasks
            .iter()
            .zip(&grid.members)
            .filter_map(|(&t, &m)| found[t].as_ref().map(|r| (m, r)))
            .collect();
        let summaries: Vec<&Summary> = runs.iter().map(|(_, (_, s))| s).collect();
        let stats = PointStats::from_runs(&label, &summaries)?;
        // The value at this point of every key that varies in the sweep (an axis, or a key a
        // grid's base sets), from the configuration itself, so that every row has them all.
        let config = serde_json::to_value(&sweep.tasks()[point.tasks[0]].config)?;
        let values: Vec<Value> = axes
            .iter()
            .map(|k| {
                let (s, f) = k.split_once('.').unwrap_or((k, ""));
                config[s][f].clone()
            })
            .collect();
        csv += &(row(grid.name.as_deref(), &values, &label, &stats).join(",") + "\n");
        let dirs: Vec<PathBuf> = runs.iter().map(|(_, (d, _))| d.clone()).collect();
        for f in ["fields.csv", "profiles.csv"] {
            if let Some(t) = averaged(&dirs, f)? {
                files.push((format!("{dir}/{f}"), write_table(&t)));
            }
        }
        // One snapshot per point: the first member's that has one.
        for f in SNAPSHOTS {
            if let Some(d) = dirs.iter().find(|d| d.join(f).exists()) {
                let text = std::fs::read_to_string(d.join(f))
                    .with_context(|| format!("cannot read {}", d.join(f).display()))?;
                files.push((format!("{dir}/{f}"), text));
            }
        }
        let mut v = serde_json::to_value(&stats)?;
        v["point"] = json!(point.index);
        v["grid"] = json!(grid.name);
        v["name"] = json!(name);
        v["params"] = Value::Object(point.params.iter().cloned().collect());
        v["members"] = json!(runs.iter().map(|(m, _)| m).collect::<Vec<_>>());
        // The point's configuration: a run's, without the seed that differs between them.
        let mut physics = config.clone();
        if let Some(s) = physics["system"].as_object_mut() {
            s.remove("seed");
        }
        files.push((
            format!("{dir}/point.json"),
            serde_json::to_string_pretty(&json!({
                "name": name, "grid": grid.name, "params": v["params"], "members": v["members"],
                "config": physics, "stats": stats,
            }))? + "\n",
        ));
        points.push(v);
    }
    let doc = json!({
        "axes": axes,
        "grids": sweep.grids().iter().map(|g| json!({
            "name": g.name, "axes": g.axis_keys(), "members": g.members, "points": g.points.len(),
        })).collect::<Vec<_>>(),
        "points": points,
        "missing": missing,
        "failed": failed,
        "sweep": serde_json::to_value(sweep.file())?,
    });
    files.insert(0, (MARKER.into(), MARKER_TEXT.into()));
    files.insert(0, ("points.csv".into(), csv));
    files.insert(
        1,
        (
            "points.json".into(),
            serde_json::to_string_pretty(&doc)? + "\n",
        ),
    );
    if args.force {
        crate::files::replace_dir(&out, &files)?;
    } else {
        crate::files::write_dir(&out, &files)?;
    }
    eprintln!(
        "granlift sweep merge: {} point(s) from {} run(s) written to {}",
        sweep.point_count(),
        found.iter().flatten().count(),
        args.out.display()
    );
    Ok(
        if missing.is_empty() && failed.is_empty() || args.allow_missing {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        },
    )
}
