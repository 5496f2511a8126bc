//! `granlift sweep status`: the state of every task of a sweep directory, per shard.
//!
//! The shards are those of `--shards N`, or else of the largest shard count recorded by the
//! processes that ran or are running tasks there (1 when none used `--shard`).

use super::layout::{Layout, State, TaskRecord};
use clap::Args;
use granlift_sweep::Shard;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `granlift sweep status`.
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The sweep directory.
    dir: PathBuf,
    /// Group the tasks into N shards [default: as recorded in DIR].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    shards: Option<u64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

const KINDS: [&str; 7] = [
    "done", "running", "stale", "failed", "missing", "conflict", "damaged",
];

fn kind(s: &State) -> usize {
    match s {
        State::Done => 0,
        State::Running(..) => 1,
        State::Stale(..) => 2,
        State::Failed(_) => 3,
        State::Missing => 4,
        State::Conflict(_) => 5,
        State::Damaged(_) => 6,
    }
}

/// The shard count recorded in a task's files (`task.json` or a partial's `owner.json`).
fn recorded_count(layout: &Layout, name: &str, state: &State) -> Option<u64> {
    let shard = match state {
        State::Done => std::fs::read_to_string(layout.run_dir(name).join("task.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<TaskRecord>(&t).ok())
            .and_then(|r| r.shard),
        State::Running(o, _) | State::Stale(Some(o), _) => o.shard.clone(),
        State::Failed(f) => f.shard.clone(),
        _ => None,
    };
    shard.and_then(|s| s.parse::<Shard>().ok()).map(|s| s.count)
}

/// Runs the subcommand.
pub fn run(args: &StatusArgs) -> anyhow::Result<ExitCode> {
    let layout = Layout::new(&args.dir);
    let sweep = layout.read_sweep()?;
    let mut states = Vec::with_capacity(sweep.tasks().len());
    for t in sweep.tasks() {
        states.push(layout.state(t)?);
    }
    if args.shards == Some(0) {
        anyhow::bail!("--shards must be >= 1");
    }
    // A table row per shard: more shards than tasks would only list empty ones (and a huge
    // count would not fit in memory).
    let tasks = sweep.tasks().len().max(1) as u64;
    if let Some(n) = args.shards.filter(|&n| n > tasks) {
        anyhow::bail!(
            "--shards {n} is more than the sweep's {tasks} task(s): give at most {tasks}"
        );
    }
    let count = args.shards.unwrap_or_else(|| {
        sweep
            .tasks()
            .iter()
            .zip(&states)
            .filter_map(|(t, s)| recorded_count(&layout, &t.name, s))
            .max()
            .unwrap_or(1)
            // A damaged record must not size the table.
            .min(tasks)
    });
    let mut table = vec![[0usize; 7]; count as usize];
    for (t, s) in sweep.tasks().iter().zip(&states) {
        table[(Shard::of(t.id, count).index - 1) as usize][kind(s)] += 1;
    }
    let mut totals = [0usize; 7];
    for row in &table {
        for (t, v) in totals.iter_mut().zip(row) {
            *t += v;
        }
    }
    let details: Vec<serde_json::Value> = sweep
        .tasks()
        .iter()
        .zip(&states)
        .filter(|(_, s)| !matches!(s, State::Done | State::Missing))
        .map(|(t, s)| {
            let mut v = json!({"id": t.id, "name": t.name, "state": KINDS[kind(s)]});
            match s {
                State::Running(o, age) | State::Stale(Some(o), age) => {
                    v["host"] = json!(o.host);
                    v["pid"] = json!(o.pid);
                    v["shard"] = json!(o.shard);
                    v["heartbeat_age_s"] = json!(age);
                }
                State::Stale(None, age) => v["heartbeat_age_s"] = json!(age),
                _ => {}
            }
            // A stale task may have failed last time (a refused checkpoint stays in its
            // partial directory): say why.
            if let (State::Stale(..), Some(f)) = (s, layout.failure_of(&t.name)) {
                v["error"] = json!(format!("its last recorded failure: {}", f.error));
            }
            match s {
                State::Failed(f) => {
                    v["error"] = json!(f.error);
                    v["host"] = json!(f.host);
                }
                State::Conflict(d) => v["error"] = json!(format!("config differs at {d}")),
                State::Damaged(why) => v["error"] = json!(why),
                _ => {}
            }
            v
        })
        .collect();
    if args.json {
        let row = |r: &[usize; 7]| -> serde_json::Value {
            KINDS
                .iter()
                .zip(r)
                .map(|(k, v)| (k.to_string(), json!(v)))
                .collect::<serde_json::Map<_, _>>()
                .into()
        };
        let v = json!({
            "tasks": sweep.tasks().len(),
            "shards": table.iter().enumerate().map(|(i, r)| {
                let mut v = row(r);
                v["shard"] = json!(format!("{}/{count}", i + 1));
                v
            }).collect::<Vec<_>>(),
            "total": row(&totals),
            "tasks_not_done": details,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    let mut out = format!(
        "sweep {}: {} task(s), {} point(s) in {} grid(s)\n",
        args.dir.display(),
        sweep.tasks().len(),
        sweep.point_count(),
        sweep.grids().len()
    );
    out += &format!("{:>8}", "shard");
    for k in KINDS {
        out += &format!(" {k:>9}");
    }
    out.push('\n');
    let line = |label: String, r: &[usize; 7]| {
        let mut s = format!("{label:>8}");
        for v in r {
            s += &format!(" {v:>9}");
        }
        s + "\n"
    };
    if count > 1 {
        for (i, r) in table.iter().enumerate() {
            out += &line(format!("{}/{count}", i + 1), r);
        }
    }
    out += &line("all".into(), &totals);
    for d in &details {
        out += &format!(
            "  task {} {}: {}",
            d["id"],
            d["name"].as_str().unwrap_or(""),
            d["state"].as_str().unwrap_or("")
        );
        if let Some(h) = d.get("host") {
            out += &format!(" on {}", h.as_str().unwrap_or("?"));
        }
        if let Some(p) = d.get("pid") {
            out += &format!(" pid {p}");
        }
        if let Some(a) = d.get("heartbeat_age_s") {
            out += &format!(", heartbeat {a} s ago");
        }
        if let Some(e) = d.get("error") {
            out += &format!(": {}", e.as_str().unwrap_or(""));
        }
        out.push('\n');
    }
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}
